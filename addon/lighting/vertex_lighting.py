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

BLOCK = 16384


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
    if B.soa:  # back to (N, 3) rows
        primary = np.broadcast_to(np.asarray(primary, dtype=B.dtype), shape).T
        secondary = None if secondary is None else \
            np.broadcast_to(np.asarray(secondary, dtype=B.dtype), shape).T
        shape = shape[::-1]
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


def light_points(state, material, P, n, dtype=np.float32, block=BLOCK,
                 threads=None, matrix=None, front=None) -> PointColors:
    """Light points ``P`` (N, 3) with unit normals ``n`` (world space) by ``material``.

    The points go in blocks of ``block`` (their temporaries stay in cache), laid out by
    component, over ``threads`` threads (numpy lets go of the GIL in its loops; default: the
    machine's cores, one for small inputs). With ``matrix``, ``P`` and ``n`` are in object
    space and each block is brought to world space on its own (no world-space copy of the
    mesh); ``front`` may be given to receive the colours (an (N, 3) view of the bake's RGBA
    array, say)."""
    import concurrent.futures
    import os

    N = len(P)
    if matrix is not None:
        M = np.asarray(matrix, dtype=np.float64)
        R, t, normal_matrix = M[:3, :3], M[:3, 3], np.linalg.inv(M[:3, :3])
        sample = np.asarray(P[:1], dtype=np.float64) @ R.T + t
        origin = origin_of(state, sample)
    else:
        origin = origin_of(state, P)
    lm = state.light_model
    separate = lm.color_control == "SEPARATE_SPECULAR_COLOR"
    front = np.empty((N, 3), dtype=dtype) if front is None else front
    spec = np.empty((N, 3), dtype=dtype) if separate else None
    back = np.empty((N, 3), dtype=dtype) if lm.two_side else None
    back_spec = np.empty((N, 3), dtype=dtype) if lm.two_side and separate else None

    def run(start):
        B = NumpyBackend(state, dtype, origin=origin, soa=True)
        sl = slice(start, min(start + block, N))
        p64 = np.asarray(P[sl], dtype=np.float64)
        nb = np.asarray(n[sl])
        if matrix is not None:  # component rows straight away (einsum: no slow BLAS path)
            p = (np.einsum("ij,nj->in", R, p64) + (t - origin)[:, None]).astype(dtype)
            nn = np.einsum("ji,nj->in", normal_matrix, nb).astype(dtype)
            length = np.sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2])
            np.divide(nn, length, out=nn, where=length > 0)
            p64 = np.einsum("ij,nj->ni", R, p64) + t if lm.local_viewer else p64
        else:
            p = np.ascontiguousarray((p64 - origin).T, dtype=dtype)
            nn = np.ascontiguousarray(nb.T, dtype=dtype)
        v = np.ascontiguousarray(view_vectors(state, p64).T, dtype=dtype) \
            if lm.local_viewer else None  # the infinite viewer's v is a constant
        front[sl], s = _light_block(B, state, material, p, nn, v, lm.clamp)
        if separate:
            spec[sl] = s
        if lm.two_side:
            back[sl], s = _light_block(B, state, material, p, -nn, v, lm.clamp)
            if separate:
                back_spec[sl] = s

    starts = range(0, N, block)
    workers = threads or min(os.cpu_count() or 1, 4)
    if workers <= 1 or len(starts) <= 1:
        for start in starts:
            run(start)
    else:
        with concurrent.futures.ThreadPoolExecutor(workers) as pool:
            for _ in pool.map(run, starts):
                pass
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
