"""Load the checkout as ``classic_shading`` (whatever the folder is called) and register it."""

import os
import sys

import pytest

TESTS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TESTS)
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, TESTS)

from harness import classic_loader  # noqa: E402
from needs import pytest_runtest_makereport  # noqa: E402,F401  (CI: a missing tool fails)

classic_loader.load()


# The tiers ``./dev test TIER`` runs: a test file's tier is the folder it lies in
# (tests/TIER/test_*.py), its marker applied by that path (tests/project/test_tiers.py: every
# test file lies in one). A file that renders goes to ``renders``, one that needs a tool of
# tests/needs.py for its subject to ``opengl``. The helpers they share lie here, at the top of
# tests/, beside this file (on sys.path above); no test module imports another.
TIERS = {
    "pure": "the pure core against independent references, without bpy",
    "blender": "bpy without a render: trees, the modifier, operators, files, the interface",
    "renders": "Cycles and EEVEE renders and bakes against the float64 reference",
    "opengl": "real OpenGL (Mesa), WebGL in Chromium, glTF software: the tools of needs.py",
    "project": "the repository: docs, locks, packaging, the scripts and the benchmarks' "
               "instruments as users run them, the tests' own rules",
}


def tier_of(path) -> str | None:
    """The tier of the test file at ``path``: its folder under tests/ (None: in no tier's
    folder, which tests/project/test_tiers.py fails)."""
    path = os.path.abspath(str(path))
    folder = os.path.basename(os.path.dirname(path))
    inside = os.path.dirname(os.path.dirname(path)) == TESTS
    return folder if inside and folder in TIERS else None


def pytest_configure(config):
    # a bake guard that fires anywhere in the suite fails the test it fires in
    # (tests/pure/test_nonfinite.py); added here, once classic_shading can be imported
    config.addinivalue_line(
        "filterwarnings", "error::classic_shading.addon.lighting.nonfinite.NonFiniteWarning")
    for tier, what in TIERS.items():
        config.addinivalue_line("markers", f"{tier}: tier: {what}")


def pytest_collection_modifyitems(config, items):
    for item in items:
        tier = tier_of(item.path)
        if tier is not None:
            item.add_marker(getattr(pytest.mark, tier))


@pytest.fixture(scope="session")
def registered():
    """bpy with the extension registered (once per session)."""
    classic_loader.ensure_registered()
    import bpy

    return bpy


@pytest.fixture
def bpy_clean(registered, tmp_path):
    """An empty scene, the extension registered."""
    from scenes import builders as scenes

    scenes.clear()
    yield registered
    scenes.clear()


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    """The zip built from the checkout into a temporary folder (never into the repo), once
    per test module (tests/packages.py)."""
    from packages import build_package

    return build_package(tmp_path_factory.mktemp("dist"))


_status = {"code": 0}


def pytest_sessionfinish(session, exitstatus):
    _status["code"] = int(exitstatus)


def pytest_unconfigure(config):
    """After pytest's summary: leave without bpy 4.2's crashing teardown (see
    classic_loader.exit_now), keeping pytest's exit status, 5 for "no tests" included."""
    if "bpy" in sys.modules:
        classic_loader.exit_now(_status["code"])
