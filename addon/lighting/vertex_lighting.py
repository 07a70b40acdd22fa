"""Lighting many points at once in numpy: the Gouraud bake and the reference's vertex colours.

The equation is the one in ``equation.py``, recorded once as a program of the numpy backend's
operations (``block_backend.py``) and replayed on blocks of points over a few threads.
float32 for the bake (what a renderer interpolates), float64 for the reference.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import nonfinite
from .block_backend import Recorder
from .equation import CONST_LIMIT, Surface, color_material_targets, shade
from .nonfinite import NonFinite
from .state import SEPARATE_SPECULAR_COLOR

BLOCK = 32768


@dataclass
class PointColors:
    """Lit colours (N, 3): ``front``; ``back`` (lit with -n) under two-sided lighting;
    ``specular`` (the secondary colour) under SEPARATE_SPECULAR_COLOR, with ``front`` then
    the primary colour. Clamped to [0, 1] when the light model clamps."""

    front: np.ndarray
    back: np.ndarray | None = None
    specular: np.ndarray | None = None
    back_specular: np.ndarray | None = None
    nonfinite: NonFinite = field(default_factory=NonFinite)  # counted before ``_store``


def view_vectors(state, P):
    """Unit vectors from the points towards the camera (the local viewer's v)."""
    cam = np.asarray(state.camera.location, dtype=np.float64)
    v = cam - P
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(n > 0, v / np.where(n > 0, n, 1.0), 0.0)


def evaluate(B, state, material, P, n, v, clamp, color=None, lights=None):
    """The equation evaluated straight through on (N, 3) arrays by backend ``B`` (no blocks,
    no recording): the float64 reference of the stability suite and the benchmark's
    straightforward numpy version. (primary, secondary or None), clamped or kept inside
    float32 as ``light_points`` stores them."""
    primary, secondary = shade(B, state, material, Surface(P=P, n=n, v=v, color=color),
                               lights=lights)
    out = []
    for c in (primary, secondary):
        if c is not None:
            c = np.broadcast_to(np.asarray(c, dtype=B.dtype), np.shape(P))
            c = np.clip(c, 0, 1) if clamp else np.clip(c, -CONST_LIMIT, CONST_LIMIT)
        out.append(c)
    return out[0], out[1]


def _rows(value, N, dtype):
    """A program's output as (3, N) rows: an array, or the constant colour it folded to."""
    value = np.asarray(value, dtype=dtype)
    return np.broadcast_to(value[:, None] if value.ndim == 1 else value, (3, N))


def _store(out, rows, clamp) -> NonFinite:
    """Rows (3, N) into ``out`` (N, 3): clamped to [0, 1], or kept inside float32 (HDR, as
    equation.finish does); a NaN stored as 0 and an infinity as the bound, so that none can
    reach a colour attribute. Returns what this guard met (counted before it), for
    ``light_points`` to report."""
    found = nonfinite.count(rows)
    if clamp:  # fmax/fmin: a NaN operand gives the other one, 0
        np.fmin(np.fmax(rows.T, 0, out=out), 1, out=out)
    else:
        np.clip(rows.T, -CONST_LIMIT, CONST_LIMIT, out=out)
        np.nan_to_num(out, copy=False, nan=0.0)
    return found


def origin_of(state, P):
    """Where the bake's coordinates start: the camera (else the points' centre). Positions
    are subtracted from it in float64 before anything is rounded to float32, so that a scene
    1e6 units from the world's origin keeps every digit float32 has near the camera."""
    if state.camera is not None:
        return np.asarray(state.camera.location, dtype=np.float64)
    P = np.asarray(P, dtype=np.float64)
    return P.mean(axis=0) if len(P) else np.zeros(3)


def light_points(state, material, P, n, dtype=np.float32, block=BLOCK,
                 threads=None, matrix=None, front=None, label=None, color=None,
                 lights=None) -> PointColors:
    """Light points ``P`` (N, 3) with unit normals ``n`` (world space) by ``material``.

    ``color`` (N, 3): the points' vertex colours, for a material with colour material;
    ``lights``: the lights that reach the object (light linking), default all.

    The points go in blocks of ``block``, laid out by component, over ``threads`` threads
    (numpy lets go of the GIL in its loops; default: the machine's cores, at most 4; one for
    a single block). Blocks of 32k points: smaller ones make the threads queue for the GIL
    between operations (2 threads on 16k blocks were slower than one), bigger ones cost
    memory (about 90 B per point of a block, per thread). With ``matrix``, ``P`` and ``n``
    are in object space and each block is brought to world space on its own (no world-space
    copy of the mesh); ``front`` may be given to receive the colours (an (N, 3) view of the
    bake's RGBA array, say).

    NaN and infinities are counted before they are stored as finite values
    (``PointColors.nonfinite``); any is reported in a ``nonfinite.NonFiniteWarning`` naming
    ``label`` (default: the material)."""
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
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR
    front = np.empty((N, 3), dtype=dtype) if front is None else front
    spec = np.empty((N, 3), dtype=dtype) if separate else None
    back = np.empty((N, 3), dtype=dtype) if lm.two_side else None
    back_spec = np.empty((N, 3), dtype=dtype) if lm.two_side and separate else None

    # the equation, recorded once; every block replays it (block_backend.py)
    rec = Recorder(state, dtype, origin=origin)
    inputs = [rec.input(), rec.input()] + ([rec.input()] if lm.local_viewer else [])
    colored = color is not None and bool(color_material_targets(material))
    vc = rec.input() if colored else None
    surface = Surface(P=inputs[0], n=inputs[1], v=inputs[2] if lm.local_viewer else None,
                      color=vc)
    program = rec.program(*shade(rec, state, material, surface, lights=lights))

    found = []  # one NonFinite per stored block (list.append is atomic across threads)

    def run(start):
        sl = slice(start, min(start + block, N))
        # positions relative to ``origin`` in float64 (one (3, n) temporary), then rounded
        if matrix is not None:  # to world space on component rows (einsum: no BLAS threads;
            # on rows, not on the (n, 3) slice: 4x faster)
            rel = np.einsum("ij,jn->in", R, np.ascontiguousarray(P[sl].T, dtype=np.float64))
            rel += (t - origin)[:, None]
            nn = np.einsum("ji,jn->in", normal_matrix,
                           np.ascontiguousarray(n[sl].T, dtype=np.float64)).astype(dtype)
            length = np.sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2])
            np.divide(nn, length, out=nn, where=length > 0)
        else:
            rel = np.subtract(P[sl].T, origin[:, None], dtype=np.float64)
            nn = np.ascontiguousarray(n[sl].T, dtype=dtype)
        p = rel.astype(dtype, order="C")  # rows contiguous: every operation runs on rows
        v = []  # the infinite viewer's v is a constant
        if lm.local_viewer:
            rel += origin[:, None]  # world positions, for the view vectors
            v = [np.ascontiguousarray(view_vectors(state, rel.T).T, dtype=dtype)]
        del rel  # float64: 24 B per point, not kept while the block is lit
        if colored:
            v.append(np.ascontiguousarray(np.asarray(color[sl]).T, dtype=dtype))
        sides = [(nn, front, spec)]
        if lm.two_side:
            sides.append((-nn, back, back_spec))
        for normal, out, out_spec in sides:
            primary, secondary = program.run(p, normal, *v)
            count = sl.stop - sl.start
            found.append(_store(out[sl], _rows(primary, count, dtype), lm.clamp))
            if separate:
                found.append(_store(out_spec[sl], _rows(secondary, count, dtype), lm.clamp))

    starts = range(0, N, block)
    workers = threads or min(os.cpu_count() or 1, 4)
    if workers <= 1 or len(starts) <= 1:
        for start in starts:
            run(start)
    else:
        with concurrent.futures.ThreadPoolExecutor(workers) as pool:
            for _ in pool.map(run, starts):
                pass
    total = sum(found, NonFinite())
    nonfinite.report(total, label or material.name,
                     "stored as 0 (NaN) or the colour's bound (infinity) by the bake")
    return PointColors(front, back, spec, back_spec, total)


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
