"""The tiers ``./dev test TIER`` runs: every test file is in exactly one (tests/conftest.py's
table), each tier names only files that exist, and the marker is applied by file."""

import os
import re
import subprocess
import sys

from conftest import TIERS, tier_of

TESTS = os.path.dirname(os.path.abspath(__file__))


def test_every_test_file_is_in_exactly_one_tier():
    files = sorted(f for f in os.listdir(TESTS) if f.startswith("test_") and f.endswith(".py"))
    listed = [name for _, names in TIERS.values() for name in names.split()]
    twice = sorted({name for name in listed if listed.count(name) > 1})
    assert not twice, f"in more than one tier: {twice}"
    assert sorted(set(listed) - set(files)) == [], "listed, but no such file"
    assert [f for f in files if tier_of(f) is None] == [], "in no tier (tests/conftest.py)"
    assert set(TIERS) == {"pure", "blender", "renders", "opengl", "project"}


def test_a_tier_selects_its_files_alone():
    """``-m pure`` over a pure file and a project file collects the pure file's tests only."""
    r = subprocess.run([sys.executable, "-m", "pytest", "-c", os.path.join(TESTS, "pytest.ini"),
                        "--rootdir", TESTS, "--collect-only", "-q", "-m", "pure",
                        os.path.join(TESTS, "test_metrics.py"),
                        os.path.join(TESTS, "test_tiers.py")],
                       capture_output=True, text=True, cwd=os.path.dirname(TESTS))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    ids = [line for line in r.stdout.splitlines() if "::" in line]
    assert ids and all(line.startswith("test_metrics.py::") for line in ids), r.stdout
    assert re.search(r"\(\d+ deselected\)", r.stdout), r.stdout  # test_tiers.py's, by tier
