"""The lint is configured, locked and wired in: ruff's rules in pyproject.toml (and nothing
else there), its version pinned exactly in requirements-lint.txt, the file ./dev installs it
from, ./dev test linting first, and the pre-commit hook running the same ./dev lint.

A pin that dev did not install, or a hook with a version of its own, would let the lint of
a commit and the lint of CI disagree; these tests read the files, they do not run ruff
(./dev test does, first).
"""

import os
import re
import tomllib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def read(name):
    with open(os.path.join(ROOT, name), encoding="utf-8") as f:
        return f.read()


def pyproject():
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as f:
        return tomllib.load(f)


def dev_case(name):
    """The body of ``name)`` in dev's command ``case``."""
    match = re.search(rf"^  {name}\)\n(.*?)^    ;;$", read("dev"), re.M | re.S)
    assert match, f"dev has no '{name})' command"
    return match[1]


def test_pyproject_holds_the_lint_only():
    """Nothing in it changes how the extension is built or installed (the manifest does)."""
    data = pyproject()
    assert set(data) == {"tool"} and set(data["tool"]) == {"ruff"}, data.keys()


def test_the_rules_a_reviewer_asks_for():
    ruff = pyproject()["tool"]["ruff"]
    assert ruff["line-length"] == 100
    assert ruff["target-version"] == "py311"  # Blender 4.2 LTS's Python
    select = set(ruff["lint"]["select"])
    assert {"E", "W", "F", "I", "B", "UP"} <= select, select
    ignored = set(ruff["lint"].get("ignore", []))
    assert not ignored & {"E", "W", "F", "I", "B", "UP", "F401", "F841", "F821"}, ignored


def test_every_ignored_rule_says_why():
    """Each code of the ignore list has a comment line just above it."""
    text = read("pyproject.toml")
    block = re.search(r"^ignore = \[\n(.*?)^\]", text, re.M | re.S)
    assert block, "pyproject.toml: no ignore list"
    lines = block[1].splitlines()
    for k, line in enumerate(lines):
        if line.strip().startswith('"'):
            assert k > 0 and lines[k - 1].strip().startswith("#"), \
                f"pyproject.toml: {line.strip()} is ignored without a reason above it"
    per_file = pyproject()["tool"]["ruff"]["lint"].get("per-file-ignores", {})
    for path in per_file:
        assert re.search(rf"^#.*\n\"?{re.escape(path)}", text, re.M), \
            f"pyproject.toml: per-file ignores of {path} without a comment above them"


def test_ruff_is_pinned_exactly_and_alone():
    pins = [line.strip() for line in read("requirements-lint.txt").splitlines()
            if line.strip() and not line.startswith("#")]
    assert len(pins) == 1 and re.fullmatch(r"ruff==\d+\.\d+\.\d+", pins[0]), pins


def test_dev_installs_the_pin_and_lints_first():
    dev = read("dev")
    venv = re.search(r"^lint_venv\(\) \{.*?^\}", dev, re.M | re.S)
    assert venv, "dev has no lint_venv"
    assert "--no-deps" in venv[0] and "-r requirements-lint.txt" in venv[0], venv[0]
    assert "sha256sum requirements-lint.txt" in venv[0]  # a changed pin re-installs
    assert re.fullmatch(r'\s*exec "\$\(lint_venv\)" check "\$@"\s*', dev_case("lint"))
    body = dev_case("test").lstrip().splitlines()
    assert body[0].startswith("if ") and "LINT" in body[0], \
        "./dev test does not begin with the lint"
    assert any('check || die' in line for line in body[:5]), body[:5]


def test_the_pre_commit_hook_is_dev_lint():
    config = read(".pre-commit-config.yaml")
    assert re.search(r"^\s+entry: \./dev lint$", config, re.M), config
    # a ruff-pre-commit repository would carry a second pin: the same version, if ever
    version = read("requirements-lint.txt").split("ruff==")[1].split()[0]
    for rev in re.findall(r"ruff-pre-commit\s*\n\s*rev:\s*v?(\S+)", config):
        assert rev == version, (rev, version)
