"""Load the checkout as ``classic_shading`` (whatever the folder is called) and register it."""

import os
import sys

import pytest

TESTS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TESTS)
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, TESTS)

import _classic_loader as classic_loader  # noqa: E402

classic_loader.load()


@pytest.fixture(scope="session")
def registered():
    """bpy with the extension registered (once per session)."""
    classic_loader.ensure_registered()
    import bpy

    return bpy


@pytest.fixture
def bpy_clean(registered, tmp_path):
    """An empty scene, the extension registered."""
    import _scenes as scenes

    scenes.clear()
    yield registered
    scenes.clear()


_status = {"code": 0}


def pytest_sessionfinish(session, exitstatus):
    _status["code"] = int(exitstatus)


def pytest_unconfigure(config):
    """After pytest's summary: leave without bpy 4.2's crashing teardown (see
    classic_loader.exit_now), keeping pytest's exit status, 5 for "no tests" included."""
    if "bpy" in sys.modules:
        classic_loader.exit_now(_status["code"])
