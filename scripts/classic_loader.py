"""Load this checkout as the package ``classic_shading``, whatever its folder is called.

The repository root is the extension root (``blender_manifest.toml`` + ``__init__.py``), and
its name may hold a dash; scripts and tests import it under the fixed name instead.
"""

import importlib.util
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NAME = "classic_shading"


def load():
    """The extension package (imported once), registered with Blender if it is not yet."""
    module = sys.modules.get(NAME)
    if module is None:
        spec = importlib.util.spec_from_file_location(
            NAME, os.path.join(ROOT, "__init__.py"), submodule_search_locations=[ROOT])
        module = importlib.util.module_from_spec(spec)
        sys.modules[NAME] = module
        spec.loader.exec_module(module)
    return module


def ensure_registered():
    """Register the extension unless Blender already has it (installed and enabled)."""
    import bpy

    module = load()
    if not hasattr(bpy.types.Scene, "classic_shading"):
        module.register()
    return module


def script_args(argv=None):
    """The script's own arguments, under ``blender ... --python X.py -- args`` or ``python X.py``."""
    argv = sys.argv if argv is None else argv
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if os.path.basename(sys.executable).startswith("blender") or "--python" in argv:
        return []
    return argv[1:]
