"""The suite's own Python files, for the tests of its rules (tests/project/): where the test
modules lie (tests/TIER/) and where the helpers they share lie (the top of tests/)."""

import os

TESTS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TESTS)
NOT_SUITE = {"__pycache__", "web", "fixtures"}  # npm's packages; scripts that made fixtures


def python_files():
    """Every .py of the suite, as paths relative to tests/ (the test modules in their tier
    folders, the helpers and conftest.py at the top)."""
    found = []
    for base, dirs, files in os.walk(TESTS):
        dirs[:] = sorted(d for d in dirs if d not in NOT_SUITE and not d.startswith("."))
        found += [os.path.relpath(os.path.join(base, f), TESTS) for f in files
                  if f.endswith(".py")]
    return sorted(found)


def test_files():
    """The test modules (test_*.py), relative to tests/, wherever they lie."""
    return [f for f in python_files() if os.path.basename(f).startswith("test_")]


def helper_modules():
    """The names the test modules import their shared helpers by: the top's modules."""
    return sorted(f[:-3] for f in python_files() if os.sep not in f)
