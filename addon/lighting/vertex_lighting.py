"""Lighting many points at once in numpy: the Gouraud bake and the reference's vertex colours.

The equation is the one in ``equation.py``, evaluated by the numpy backend in blocks so that
the temporaries stay in cache. float32 for the bake (what a renderer interpolates), float64
for the reference.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .backend import NumpyBackend
from .equation import CONST_LIMIT, Surface, shade

BLOCK = 65536


@dataclass
class PointColors:
    """Lit colours (N, 3): ``front``; ``back`` (lit with -n) under two-sided lighting;
    ``specular`` (the secondary colour) under SEPARATE_SPECULAR_COLOR, with ``front`` then
    the primary colour. Clamped to [0, 1] when the light model clamps."""

    front: np.ndarray
    back: np.ndarray | None = None
    specular: np.ndarray | None = None
    back_specular: np.ndarray | None = None


def view_vectors(state, P):
    """Unit vectors from the points towards the camera (the local viewer's v)."""
    cam = np.asarray(state.camera.location, dtype=np.float64)
    v = cam - P
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / np.where(n > 0, n, 1.0), 0.0)


def _light_block(B, state, material, P, n, v, clamp):
    primary, secondary = shade(B, state, material, Surface(P=P, n=n, v=v))
    shape = P.shape
    primary = np.broadcast_to(np.asarray(primary, dtype=B.dtype), shape)
    if secondary is not None:
        secondary = np.broadcast_to(np.asarray(secondary, dtype=B.dtype), shape)
    if clamp:
        primary = np.clip(primary, 0, 1)
        if secondary is not None:
            secondary = np.clip(secondary, 0, 1)
    else:  # HDR: kept inside float32, as equation.finish does
        primary = np.clip(primary, -CONST_LIMIT, CONST_LIMIT)
        if secondary is not None:
            secondary = np.clip(secondary, -CONST_LIMIT, CONST_LIMIT)
    return primary, secondary


def origin_of(state, P):
    """Where the bake's coordinates start: the camera (else the points' centre). Positions
    are subtracted from it in float64 before anything is rounded to float32, so that a scene
    1e6 units from the world's origin keeps every digit float32 has near the camera."""
    if state.camera is not None:
        return np.asarray(state.camera.location, dtype=np.float64)
    P = np.asarray(P, dtype=np.float64)
    return P.mean(axis=0) if len(P) else np.zeros(3)


def light_points(state, material, P, n, dtype=np.float32, block=BLOCK) -> PointColors:
    """Light points ``P`` (N, 3) with unit normals ``n`` (world space) by ``material``."""
    origin = origin_of(state, P)
    B = NumpyBackend(state, dtype, origin=origin)
    lm = state.light_model
    separate = lm.color_control == "SEPARATE_SPECULAR_COLOR"
    N = len(P)
    front = np.empty((N, 3), dtype=dtype)
    spec = np.empty((N, 3), dtype=dtype) if separate else None
    back = np.empty((N, 3), dtype=dtype) if lm.two_side else None
    back_spec = np.empty((N, 3), dtype=dtype) if lm.two_side and separate else None
    for start in range(0, N, block):
        sl = slice(start, min(start + block, N))
        p = (np.asarray(P[sl], dtype=np.float64) - origin).astype(dtype)
        nn = np.asarray(n[sl], dtype=dtype)
        v = view_vectors(state, np.asarray(P[sl], dtype=np.float64)).astype(dtype)
        front[sl], s = _light_block(B, state, material, p, nn, v, lm.clamp)
        if separate:
            spec[sl] = s
        if lm.two_side:
            back[sl], s = _light_block(B, state, material, p, -nn, v, lm.clamp)
            if separate:
                back_spec[sl] = s
    return PointColors(front, back, spec, back_spec)


def combine(colors: PointColors, backfacing=None, clamp=True):
    """The colour a fragment ends with: front or back, plus the secondary colour."""
    front, spec = colors.front, colors.specular
    if colors.back is not None and backfacing is not None:
        bf = np.asarray(backfacing, dtype=bool)[..., None]
        front = np.where(bf, colors.back, front)
        if spec is not None:
            spec = np.where(bf, colors.back_specular, spec)
    out = front if spec is None else front + spec
    return np.clip(out, 0, 1) if clamp and spec is not None else out
