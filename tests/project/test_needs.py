"""CI=true: a test skipped for a missing tool fails, naming it and what installs it."""

import os
import subprocess
import sys

TEST = '''
import needs

pytestmark = needs.mark(False, needs.MESA, "EGL: no display")


def test_replay():
    pass
'''


def _run(tmp_path, ci):
    (tmp_path / "test_gl_missing.py").write_text(TEST)
    env = dict(os.environ, PYTHONPATH=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env.pop("CI", None)
    if ci:
        env["CI"] = "true"
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "needs", "-p",
                           "no:cacheprovider", "-q", "-rsf", str(tmp_path)], env=env,
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)


def test_outside_ci_a_missing_tool_skips_saying_what_to_install(tmp_path):
    r = _run(tmp_path, ci=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "1 skipped" in r.stdout, r.stdout
    assert "missing: Mesa's EGL and OpenGL" in r.stdout and "apt-get install libegl1" in r.stdout


def test_in_ci_a_missing_tool_fails_with_the_message(tmp_path):
    r = _run(tmp_path, ci=True)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "1 error" in r.stdout or "1 failed" in r.stdout, r.stdout  # a setup error
    assert "CI=true: a required tool is missing" in r.stdout, r.stdout
    assert "EGL: no display" in r.stdout and "apt-get install libegl1" in r.stdout, r.stdout
