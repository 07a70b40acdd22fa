"""What ``blender_manifest.toml`` says (the one place the version is
written), read once: the version goes into every tree's key and every exported file."""

import os
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PATH = os.path.join(ROOT, "blender_manifest.toml")
_read = {}


def read(path=None):
    """The manifest at ``path`` (default: the extension's) as a dict; {} without one."""
    path = path or PATH
    if path not in _read:
        try:
            with open(path, "rb") as f:
                _read[path] = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError):
            _read[path] = {}
    return _read[path]


def version():
    """The extension's version, as the manifest gives it."""
    return str(read()["version"])
