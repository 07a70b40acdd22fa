"""The Gouraud error recomputed without the estimator: dense float64 grids over a triangle
and the error at one point from tests/core_reference.py (gl_spec), for
tests/pure/test_gouraud_error.py and tests/renders/test_gouraud_error_blender.py."""

import numpy as np

import core_reference
from classic_shading.addon.lighting import gouraud_error as ge
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.equation import Surface, finish, shade

# A measured floor (tests/renders/test_gouraud_error_blender.py: the float32 attribute of a sphere's
# six worst faces against the dense maximum; measured min 1.000000, bpy 4.2.23).
RATIO = 0.999


def two_sided_color(state, mat, P, n, back):
    """The rendered colour at points P with unit normals n (the float64 model, straight)."""
    B = NumpyBackend(state, np.float64)
    v = unit_rows(np.asarray(state.camera.location) - P)
    primary, secondary = shade(B, state, mat, Surface(P=P, n=n, v=v, backfacing=back))
    c = finish(B, primary, secondary, state.light_model.clamp)
    return np.broadcast_to(np.asarray(c, float), P.shape)


def unit_rows(v):
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def dense_error(state, mat, P3, N3, b):
    """Error at barycentric points ``b`` (K, 3) of one triangle, written without the module:
    per-pixel at the interpolated point and normal against the corners' colours
    interpolated."""
    ng = np.cross(P3[1] - P3[0], P3[2] - P3[0])
    back = float(ng @ (P3[0] - np.asarray(state.camera.location)) > 0)
    lm = state.light_model
    sep = lm.color_control == "SEPARATE_SPECULAR_COLOR"
    B = NumpyBackend(state, np.float64)
    n_c = N3 * (-1.0 if (lm.two_side and back) else 1.0)
    v_c = unit_rows(np.asarray(state.camera.location) - P3)
    pri, sec = shade(B, state, mat, Surface(P=P3, n=n_c, v=v_c))
    pri = np.broadcast_to(np.asarray(pri, float), (3, 3))
    clip = (lambda c: np.clip(c, 0, 1)) if lm.clamp else (lambda c: c)
    corner = clip(pri)
    if sep:
        corner_s = clip(np.broadcast_to(np.asarray(sec, float), (3, 3)))
        g = b @ corner + b @ corner_s
        g = clip(g)
    else:
        g = b @ corner
    pix = two_sided_color(state, mat, b @ P3, unit_rows(b @ N3), np.full(len(b), back))
    return np.abs(pix - g).max(axis=1)


def dense_max(state, mat, P3, N3, m=600, fine=60000):
    """The largest error on the triangle: a 1/m grid, then a 1/fine grid around its best."""
    b = ge.barycentric_grid(m)
    e = dense_error(state, mat, P3, N3, b)
    best = b[e.argmax()]
    r = int(2 * fine / m)
    i, j = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1), indexing="ij")
    local = best[None, :] + (i.reshape(-1, 1) * np.array([-1, 1, 0])
                             + j.reshape(-1, 1) * np.array([-1, 0, 1])) / fine
    local = local[(local >= 0).all(axis=1)]
    return max(float(e.max()), float(dense_error(state, mat, P3, N3, local).max()))


def spec_error(state, mat, P3, N3, b):
    """The error at one barycentric point from tests/core_reference.py (gl_spec) alone."""
    ng = np.cross(P3[1] - P3[0], P3[2] - P3[0])
    back = bool(ng @ (P3[0] - np.asarray(state.camera.location)) > 0)
    P = b @ P3
    n = unit(b @ N3)
    pix = core_reference.color(state, mat, P, n, back)
    lm = state.light_model
    clamp = (lambda c: np.clip(c, 0, 1)) if lm.clamp else (lambda c: c)
    front, spec = [], []
    for k in range(3):
        nk = -N3[k] if (lm.two_side and back) else N3[k]
        pri, sec = core_reference.parts(state, mat, P3[k], nk)
        front.append(clamp(np.array(pri)))
        spec.append(clamp(np.array(sec)) if sec is not None else np.zeros(3))
    g = b @ np.array(front) + b @ np.array(spec)
    if sec is not None:
        g = clamp(g)
    return float(np.abs(np.array(pix) - g).max())


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)
