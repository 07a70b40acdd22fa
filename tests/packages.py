"""The extension zip built by Blender's own tool from the checkout, and a fresh Python that
installs it (tests/project/test_packaging.py, tests/renders/test_presets.py; the ``package``
fixture of tests/conftest.py)."""

import glob
import importlib.util
import json
import os
import subprocess
import sys

import needs
from suite_files import ROOT


def blender_ext_tool():
    """The bpy build tool ``bl_pkg/cli/blender_ext.py``, found without importing bpy."""
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        needs.check(False, needs.BPY)
    found = []
    for location in spec.submodule_search_locations:
        found += glob.glob(os.path.join(
            location, "[0-9]*.[0-9]*", "scripts", "addons_core", "bl_pkg", "cli", "blender_ext.py"))
    assert len(found) == 1, f"expected one blender_ext.py under bpy, found {found}"
    return found[0]


def run_captured(args, **kwargs):
    """Run a command; its output is in the assertion message when it fails."""
    proc = subprocess.run(args, capture_output=True, text=True, timeout=120, **kwargs)
    output = f"$ {' '.join(map(str, args))}\n--- stdout\n{proc.stdout}--- stderr\n{proc.stderr}"
    return proc, output


def build_package(out):
    """The zip that Blender's extension tool builds from the checkout into ``out``."""
    proc, output = run_captured([sys.executable, blender_ext_tool(), "build",
                         "--source-dir", ROOT, "--output-dir", str(out)])
    assert proc.returncode == 0, output
    zips = sorted(out.glob("*.zip"))
    assert len(zips) == 1, f"expected one zip in {out}, found {zips}\n{output}"
    return zips[0]


def installed_facts(script_text, package, tmp_path, resources):
    """Run ``script_text`` (it installs ``package``, then prints one ``FACTS=`` JSON line) in
    a fresh Python whose Blender user folder is ``resources``: the facts, and the run's
    output for the assertions' messages."""
    resources.mkdir()
    script = tmp_path / "install_check.py"
    script.write_text(script_text)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONSTARTUP")}
    env["BLENDER_USER_RESOURCES"] = str(resources)
    proc, output = run_captured([sys.executable, str(script), str(package), str(resources)],
                        cwd=tmp_path, env=env)
    assert proc.returncode == 0, output
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("FACTS=")]
    assert len(lines) == 1, output
    return json.loads(lines[0][len("FACTS="):]), output
