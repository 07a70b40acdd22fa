"""gl_offscreen with the PyOpenGL releases it supports (3.1 and 4.0) and against the others.

PyOpenGL 4.0.0 made every Linux platform one class that asks EGL and GLX at run time; code
that read the platform's class name broke on it. Each case runs in a fresh interpreter,
since PyOpenGL picks its platform once per process, when ``OpenGL`` is first imported.
"""

import os
import subprocess
import sys
import textwrap

import gl_offscreen  # first: it picks PyOpenGL's platform

import needs

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails
SCRIPTS = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts")


def run(code, **env):
    """Run ``code`` in a fresh Python with scripts/ on the path; (exit code, stdout + stderr)."""
    environ = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    environ.update(env)
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=SCRIPTS,
                          env=environ, capture_output=True, text=True, timeout=120)
    return proc.returncode, proc.stdout + proc.stderr


def pyopengl_version():
    import OpenGL

    return tuple(int(p) for p in OpenGL.__version__.split(".")[:2])


def test_installed_pyopengl_is_supported_and_draws():
    """The locked PyOpenGL gives a working context (the lock pins 4.0 or 3.1)."""
    code, out = run("""
        import gl_offscreen
        ok, why = gl_offscreen.available()
        print(ok, why)
        raise SystemExit(0 if ok else 1)
    """)
    assert code == 0, out
    assert pyopengl_version() in ((3, 1), (4, 0))
    import OpenGL

    assert f"PyOpenGL {OpenGL.__version__}" in out


def test_opengl_imported_first_with_another_platform():
    """OpenGL imported before gl_offscreen on the GLX platform: PyOpenGL 4.0 still sees the
    EGL context (it asks both at run time); 3.1 cannot, and the message says what to do."""
    code, out = run("""
        import OpenGL.GL  # first, on the 'glx' platform
        import gl_offscreen
        ok, why = gl_offscreen.available()
        print(ok, why)
    """, PYOPENGL_PLATFORM="glx")
    assert code == 0, out
    if pyopengl_version() >= (4, 0):
        assert out.startswith("True"), out
    else:
        assert out.startswith("False"), out
        assert "does not see the EGL context" in out and "import gl_offscreen first" in out
        assert "Traceback" not in out


def test_unsupported_version_is_refused_with_the_range():
    code, out = run("""
        import OpenGL
        OpenGL.__version__ = "4.1.0"
        import gl_offscreen
        ok, why = gl_offscreen.available()
        print(ok, why)
    """)
    assert code == 0, out
    assert out.startswith("False"), out
    assert "PyOpenGL 4.1.0 is not supported" in out and "3.1 and 4.0" in out


def test_command_line_says_what_it_found():
    proc = subprocess.run([sys.executable, os.path.join(SCRIPTS, "gl_offscreen.py")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("OpenGL: egl: ")
    help_ = subprocess.run([sys.executable, os.path.join(SCRIPTS, "gl_offscreen.py"), "--help"],
                           capture_output=True, text=True, timeout=60)
    assert help_.returncode == 0 and help_.stdout.startswith("usage: gl_offscreen.py")
