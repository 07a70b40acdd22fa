"""The tiers ``./dev test TIER`` runs: every test file lies in a tier's folder (tests/TIER/),
the marker is applied by that folder, a tier selects its files alone, and no test module
imports another (what they share lies in the helpers at the top of tests/)."""

import ast
import os
import re
import subprocess
import sys

import suite_files
from conftest import TIERS, tier_of

TESTS = suite_files.TESTS


def test_every_test_file_lies_in_a_tier_folder():
    assert set(TIERS) == {"pure", "blender", "renders", "opengl", "project"}
    files = suite_files.test_files()
    assert len(files) > 80, files  # the walk found the suite
    outside = [f for f in files if tier_of(os.path.join(TESTS, f)) is None]
    assert outside == [], f"not in a tier folder tests/TIER/ ({sorted(TIERS)}): {outside}"
    names = [os.path.basename(f) for f in files]
    assert len(set(names)) == len(names), "two test files of one name (pytest imports by name)"


def test_the_tier_is_the_folder():
    assert tier_of(os.path.join(TESTS, "pure", "test_x.py")) == "pure"
    assert tier_of(os.path.join(TESTS, "project", "test_x.py")) == "project"
    assert tier_of(os.path.join(TESTS, "test_x.py")) is None
    assert tier_of(os.path.join(TESTS, "fixtures", "test_x.py")) is None
    assert tier_of(os.path.join(TESTS, "pure", "inner", "test_x.py")) is None


def test_a_tier_selects_its_files_alone():
    """``-m pure`` over a pure file and a project file collects the pure file's tests only."""
    r = subprocess.run([sys.executable, "-m", "pytest", "-c", os.path.join(TESTS, "pytest.ini"),
                        "--rootdir", TESTS, "--collect-only", "-q", "-m", "pure",
                        os.path.join(TESTS, "pure", "test_metrics.py"),
                        os.path.join(TESTS, "project", "test_tiers.py")],
                       capture_output=True, text=True, cwd=os.path.dirname(TESTS))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    ids = [line for line in r.stdout.splitlines() if "::" in line]
    assert ids and all(line.startswith("pure/test_metrics.py::") for line in ids), r.stdout
    assert re.search(r"\(\d+ deselected\)", r.stdout), r.stdout  # test_tiers.py's, by tier


def imported_test_modules(source, filename="<test>"):
    """[(module, line)] of each import of a test module (test_*) in ``source``."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        found += [(name, node.lineno) for name in names
                  if name.rpartition(".")[2].startswith("test_")]
    return found


def test_the_import_check_sees_each_form():
    source = ("import os\nimport test_a\nfrom test_b import x\nimport numpy, test_c as c\n"
              "def f():\n    from test_d import y\n    from helpers import test_like\n")
    assert imported_test_modules(source) == [("test_a", 2), ("test_b", 3), ("test_c", 4),
                                             ("test_d", 6)]


def test_no_test_module_imports_another():
    """Shared code lies in a helper module at the top of tests/ (a fixture in conftest.py):
    a test module imported by another runs its module code twice under two names and ties
    one tier's file to another's."""
    found = {}
    for path in suite_files.python_files():
        with open(os.path.join(TESTS, path), encoding="utf-8") as f:
            imports = imported_test_modules(f.read(), path)
        if imports:
            found[path] = imports
    assert found == {}, f"test modules imported (move what is shared into a helper): {found}"
