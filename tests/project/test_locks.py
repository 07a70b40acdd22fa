"""The lock files: every package exact, made from the current requirements.in, one per bpy
version that ./dev tests, and the running environment is the lock.

A fresh machine resolves every unpinned package to the newest release (PyOpenGL 4.0.0 broke
a clone that passed two days before); ./dev installs each venv from its lock with
``pip --no-deps`` and refuses a lock whose recorded hash of requirements.in is stale. This
test fails on a stale lock too, so a changed requirements.in cannot land without ``./dev lock``.
"""

import hashlib
import importlib.metadata
import os
import re

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LOCKS = os.path.join(ROOT, "locks")
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([A-Za-z0-9.+!-]+)$")


def input_hash():
    with open(os.path.join(ROOT, "requirements.in"), "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()[:16]


def requirements_in():
    with open(os.path.join(ROOT, "requirements.in")) as f:
        lines = [line.split("#")[0].strip() for line in f]
    return [Requirement(line) for line in lines if line]


def read_lock(path):
    """({canonical name: version}, header comment lines); fails on any unpinned line."""
    pins, header = {}, []
    with open(path) as f:
        for number, raw in enumerate(f, 1):
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#"):
                header.append(line)
                continue
            match = PIN.match(line)
            assert match, f"{os.path.basename(path)}:{number}: {line!r} is not pinned exactly (==)"
            pins[canonicalize_name(match[1])] = match[2]
    return pins, header


def dev_versions():
    """The bpy versions ./dev tests by default (BPY_VERSIONS and BPY_SMOKE_VERSIONS)."""
    with open(os.path.join(ROOT, "dev")) as f:
        text = f.read()
    found = re.findall(r'^BPY(?:_SMOKE)?_VERSIONS=\$\{BPY(?:_SMOKE)?_VERSIONS:?-"([^"]*)"\}',
                       text, re.M)
    assert len(found) == 2, "dev's BPY_VERSIONS / BPY_SMOKE_VERSIONS defaults not found"
    return " ".join(found).split()


def lock_paths():
    return sorted(os.path.join(LOCKS, n) for n in os.listdir(LOCKS) if n.endswith(".lock"))


def test_every_tested_version_has_a_lock():
    versions = dev_versions()
    assert versions, "no bpy version to test"
    for ver in versions:
        path = os.path.join(LOCKS, f"bpy-{ver}.lock")
        assert os.path.isfile(path), f"no lock for bpy {ver}: run ./dev lock {ver}"
        pins, _ = read_lock(path)
        assert pins.get("bpy") == ver, f"{path} pins bpy {pins.get('bpy')}, not {ver}"


@pytest.mark.parametrize("path", lock_paths(), ids=os.path.basename)
def test_lock_is_exact_current_and_complete(path):
    pins, header = read_lock(path)
    stale = f"{os.path.basename(path)} is out of date with requirements.in: run ./dev lock"
    assert f"# requirements.in sha256: {input_hash()}" in header, stale
    for req in requirements_in():
        name = canonicalize_name(req.name)
        assert name in pins, f"{os.path.basename(path)} lacks {req.name} (requirements.in)"
        assert req.specifier.contains(pins[name], prereleases=True), \
            f"{os.path.basename(path)}: {req.name}=={pins[name]} is outside {req.specifier}"


def test_both_supported_pyopengl_releases_are_tested():
    """gl_offscreen supports PyOpenGL 3.1 and 4.0: some tested version locks each."""
    series = set()
    for ver in dev_versions():
        pins, _ = read_lock(os.path.join(LOCKS, f"bpy-{ver}.lock"))
        series.add(".".join(pins["pyopengl"].split(".")[:2]))
    assert series == {"3.1", "4.0"}, series


def test_this_environment_is_its_lock():
    """The interpreter running the tests has exactly its lock's versions (./dev made it)."""
    import bpy

    ver = bpy.app.version_string.split()[0]
    path = os.path.join(LOCKS, f"bpy-{ver}.lock")
    if not os.path.isfile(path):
        pytest.skip(f"bpy {ver} has no lock (not a version ./dev tests)")
    pins, _ = read_lock(path)
    wrong = {}
    for name, version in pins.items():
        try:
            installed = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            installed = None
        if installed != version:
            wrong[name] = (version, installed)
    assert not wrong, f"installed packages differ from {os.path.basename(path)} " \
                      f"(lock, installed): {wrong}; ./dev recreates the venv from the lock"
