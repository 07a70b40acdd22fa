"""The speed limit of the Gouraud bake, as a ruler for scripts/bench.py: the same equation
(attenuated point lights, Blinn-Phong, infinite viewer, single colour, clamped; float32) as a
compiled loop (``limit_loop.c``), vectorized and on all cores, over the very position and
normal arrays the bake lights. Never shipped; it needs a C compiler (``cc``).

The loop is built here at run time with ``cc -O3 -march=native`` (it runs on the machine it
is built on) and OpenMP where the compiler has it (else on one core; ``Limit.threads`` says
which), into a cache keyed by the source and the flags. No ``-ffast-math`` (no reordering,
no reciprocal approximations): ``-fno-math-errno`` and ``-fno-trapping-math`` change no value
(errno and floating point exceptions are not looked at); ``-ffp-contract=fast`` lets a
multiply and an add round once (fused), which only takes roundings away (the loop's worst
difference from float64 went from 6.8e-7 to 5.9e-7) and made it 1.3 to 1.6 times faster.
tests/project/test_limit_loop.py holds it to the float64 reference.
"""

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile

import numpy as np

SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "limit_loop.c")
BASE_FLAGS = ("-std=c11", "-O3", "-march=native", "-fno-math-errno", "-fno-trapping-math",
              "-ffp-contract=fast", "-shared", "-fPIC")
OPENMP = ("-fopenmp",)
LIGHT_FLOATS = 15  # limit_loop.c: position, k_c, k_l, k_q, k_a I_a, k_d I_d, k_s I_s


class LimitError(RuntimeError):
    """The loop cannot be built (no compiler, or it failed), or the scene is not one it
    computes."""


def compiler():
    return shutil.which("cc")


def _build(flags, folder):
    with open(SOURCE, "rb") as fh:
        source = fh.read()
    key = hashlib.sha256(source + " ".join(flags).encode()).hexdigest()[:16]
    path = os.path.join(folder, f"limit_loop-{key}.so")
    if os.path.exists(path):
        return path, None
    os.makedirs(folder, exist_ok=True)
    fd, partial = tempfile.mkstemp(suffix=".so", dir=folder)
    os.close(fd)
    try:
        r = subprocess.run([compiler(), *flags, SOURCE, "-o", partial, "-lm"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            return None, r.stderr.strip() or f"cc exited with {r.returncode}"
        os.replace(partial, path)
        return path, None
    finally:
        if os.path.exists(partial):
            os.remove(partial)


class Limit:
    """The built loop. ``flags``: what it was compiled with; ``threads``: how many threads
    it runs on by default (OpenMP's default, else 1)."""

    def __init__(self, folder=None):
        if compiler() is None:
            raise LimitError("no C compiler (cc) on the PATH; install: apt-get install gcc")
        folder = folder or os.path.join(tempfile.gettempdir(), "classic-shading-limit")
        path, error = _build(BASE_FLAGS + OPENMP, folder)
        self.openmp = path is not None
        if path is None:  # a compiler without OpenMP: one core
            path, error = _build(BASE_FLAGS, folder)
        if path is None:
            raise LimitError(f"cc could not build {SOURCE}: {error.splitlines()[-1]}")
        self.flags = " ".join(BASE_FLAGS[:-2] + (OPENMP if self.openmp else ()))
        self.threads = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                        else os.cpu_count()) if self.openmp else 1
        lib = ctypes.CDLL(path)
        f = ctypes.POINTER(ctypes.c_float)
        lib.limit_light.argtypes = (ctypes.c_int64, f, f, f, ctypes.c_int, f, f, f,
                                    ctypes.c_float, ctypes.c_int)
        lib.limit_light.restype = None
        self._fn = lib.limit_light

    def light(self, P, n, params, threads=0, out=None):
        """The clamped colours (N, 3) float32 of points ``P`` with unit normals ``n`` (both
        (N, 3) float32, C order: numpy's arrays as they are, nothing copied) under
        ``params`` (``parameters``). ``threads`` 0: every core."""
        lights, base, eye, shininess = params
        for name, a in (("positions", P), ("normals", n)):
            if a.dtype != np.float32 or a.ndim != 2 or a.shape[1] != 3 or \
                    not a.flags.c_contiguous:
                raise LimitError(f"the {name} must be a C-ordered (N, 3) float32 array, not "
                                 f"{a.dtype} {a.shape}")
        if n.shape != P.shape:
            raise LimitError(f"{len(P)} positions but {len(n)} normals")
        out = np.empty(P.shape, np.float32) if out is None else out
        f = ctypes.POINTER(ctypes.c_float)
        self._fn(len(P), P.ctypes.data_as(f), n.ctypes.data_as(f), out.ctypes.data_as(f),
                 len(lights), lights.ctypes.data_as(f), base.ctypes.data_as(f),
                 eye.ctypes.data_as(f), shininess, threads)
        return out


def parameters(state, material):
    """(lights (L, 15), base (3,), eye (3,), shininess) float32 for the loop, the products of
    colours folded in float64 as the equation folds them; LimitError naming what the loop
    does not compute (it is the bench's scene's equation, not the whole model)."""
    lm = state.light_model
    checks = [
        (lm.local_viewer, "a local viewer"), (lm.two_side, "two-sided lighting"),
        (lm.color_control != "SINGLE_COLOR", f"colour control {lm.color_control}"),
        (not lm.clamp, "an unclamped (HDR) light model"),
        (material.specular_model != "BLINN_PHONG", f"the {material.specular_model} lobe"),
        (not 0.0 < material.shininess <= 128.0, f"shininess {material.shininess}"),
        (material.color_material is not None, "colour material"),
    ]
    for light in state.lights:
        checks += [(light.type != "POINT", f"light {light.name!r} of type {light.type}"),
                   (light.fixed_to != "world", f"light {light.name!r} fixed to the camera")]
    for bad, what in checks:
        if bad:
            raise LimitError(f"the limit loop computes point lights, Blinn-Phong, an "
                             f"infinite viewer, single colour, clamped: not {what} "
                             f"(material {material.name!r})")

    def rgb(c):
        return np.asarray(c[:3], np.float64)

    rows = [np.concatenate([rgb(light.position),
                            (light.constant_attenuation, light.linear_attenuation,
                             light.quadratic_attenuation),
                            rgb(material.ambient) * rgb(light.ambient),
                            rgb(material.diffuse) * rgb(light.diffuse),
                            rgb(material.specular) * rgb(light.specular)])
            for light in state.lights]
    lights = np.array(rows, np.float32).reshape(-1, LIGHT_FLOATS)
    base = (rgb(material.emission) + rgb(material.ambient) * rgb(lm.ambient)).astype(np.float32)
    axis = (0.0, 0.0, 1.0) if state.camera is None else state.camera.axis_z
    eye = np.asarray(axis, np.float64)
    eye = (eye / np.linalg.norm(eye)).astype(np.float32)
    return lights, base, eye, float(material.shininess)
