"""Where Gouraud misses: the largest difference between per-pixel and Gouraud shading on a face.

For a triangle with corners P_k and unit corner normals N_k, at barycentric b:

- per-pixel (Phong shading) lights the point sum b_k P_k with the normal
  normalize(sum b_k N_k), as the reference renderer and the material tree do;
- Gouraud interpolates the corners' lit colours sum b_k c_k (each clamped like OpenGL unless
  the scene is HDR; the back colour where the camera sees the back under two-sided lighting;
  the separate specular colour added after);

and the error is max over RGB of |per-pixel - Gouraud| as rendered (``equation.finish``: the
clamp or the HDR limit, primary and secondary summed). Both colours come from ``shade`` of
``equation.py`` (one source of truth) in float64: the corners through ``light_points``, the
points inside through the same equation recorded once as a program of the numpy backend's
operations (``block_backend.py``) and replayed on every batch of points.

The largest error on a face can sit strictly inside it (a highlight between the vertices),
on an edge or next to a vertex, so it is estimated by sampling, concentrated where the error
is largest: first a barycentric grid of ``grid`` intervals per edge, then ``levels`` rounds
that split every kept cell (a sub-triangle; at first the whole triangle) into its 4 midpoint
children, sample each child at the 10 points of a 3-interval grid and keep the ``keep``
children with the largest samples. A search that follows a gradient stalls on the ridges
the error has where a clamp or the max over RGB switches (it reached only 0.95 of the
maximum on a sphere's face); keeping whole cells does not. Every value is the error at a
real point of the face, so the estimate never exceeds the true maximum (beyond float64
rounding); how close it comes is measured against a dense float64 evaluation in
``tests/pure/test_gouraud_error.py`` (at least 0.998 of it on every face there).

Cost: the 4 children's grids of a cell are its own 6-interval grid (28 points), 10 of which
are its own 3-interval grid, sampled at the level before: 18 new points a kept cell, so 66 +
28 + 4 x 18 + 14 x 6 x 18 = 1678 evaluations a triangle (``evaluations``; 3906 if each
child's grid were sampled whole); a triangle no light reaches (``unlit``: the error is 0 up
to rounding there, proven from its corners) is sampled on the first grid only. Triangles are
searched together, ``chunk`` at a time, the chunks over threads, and the search is stepped
(``triangle_error_steps``, ``steps.py``) so that an operator can show its progress and stop
it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import nonfinite, steps
from .block_backend import Recorder
from .equation import CONST_LIMIT, Surface, color_material_targets, finish, is_zero, rgb, shade
from .state import DIRECTIONAL, POINT
from .vertex_lighting import light_points

GRID = 10  # intervals per edge of the first grid: 66 points a triangle
KEEP = 6  # cells kept per level
LEVELS = 16  # halvings of the cells: 2^-16 = 1.5e-5 of the triangle's edges at the end
CELL = 3  # intervals per edge of the grid sampled in each cell: 10 points
CHUNK = 256  # triangles searched together: 256 x 6 cells x 18 points a level


@dataclass
class TriangleErrors:
    """Per triangle: the largest error found and the barycentric point where it is."""

    error: np.ndarray  # (T,)
    bary: np.ndarray  # (T, 3)
    nonfinite: nonfinite.NonFinite


def barycentric_grid(m: int) -> np.ndarray:
    """The ((m + 1)(m + 2) / 2, 3) points (i, j, k) / m with i + j + k = m."""
    i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
    keep = i + j <= m
    i, j = i[keep], j[keep]
    return np.stack([m - i - j, i, j], axis=-1).astype(np.float64) / m


CELL_POINTS = barycentric_grid(CELL)


def _split(cells):
    """Each cell (T, K, 3 corners, 3 barycentric) into its 4 midpoint children."""
    a, b, c = cells[:, :, 0], cells[:, :, 1], cells[:, :, 2]
    ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
    kids = np.stack([np.stack([a, ab, ca], 2), np.stack([ab, b, bc], 2),
                     np.stack([ca, bc, c], 2), np.stack([bc, ca, ab], 2)], 2)
    return kids.reshape(cells.shape[0], -1, 3, 3)


def _split_grid():
    """A cell's 6-interval grid (28 points, in the cell's barycentric coordinates), the
    (4, 10) indices into it of each child's 3-interval grid (children in ``_split``'s
    order), and the indices of the cell's own 3-interval grid (in ``CELL_POINTS``' order)
    and of the other 18 points."""
    grid = barycentric_grid(2 * CELL)
    where = {tuple(k): i for i, k in enumerate(np.rint(grid * 2 * CELL).astype(int))}

    def index(points):
        return [where[tuple(k)] for k in np.rint(points * 2 * CELL).astype(int)]

    kids = _split(np.eye(3)[None, None])[0]  # (4, 3 corners, 3 barycentric)
    children = np.array([index(CELL_POINTS @ kid) for kid in kids])
    own = np.array(index(CELL_POINTS))
    new = np.array([i for i in range(len(grid)) if i not in set(own)])
    return grid, children, own, new


SPLIT_GRID, CHILD_POINTS, OWN_POINTS, NEW_POINTS = _split_grid()


def evaluations(grid=GRID, keep=KEEP, levels=LEVELS) -> int:
    """Point evaluations the search spends on one triangle: the first grid, all 28 points of
    the first level's cell (the whole triangle; none when the first grid is that cell's
    6-interval grid, as the advice's pieces have it), then 18 a kept cell."""
    total, cells = (grid + 1) * (grid + 2) // 2, 1
    for level in range(levels):
        if level == 0:  # no new point where the first grid is the split grid (grid 6)
            total += 0 if grid == 2 * CELL else len(SPLIT_GRID)
        else:
            total += cells * len(NEW_POINTS)
        cells = min(keep, 4 * cells)
    return total


def backfacing(state, corners: np.ndarray) -> np.ndarray:
    """(T,) 1.0 where the camera sees the triangle's back (counter-clockwise is the front);
    a flat triangle shows one side to a pinhole or an orthographic camera. 0 without one."""
    T = len(corners)
    cam = state.camera
    if cam is None:
        return np.zeros(T)
    ng = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    if cam.ortho:
        axis = np.asarray(cam.axis_z, dtype=np.float64)
        return (ng @ -axis > 0).astype(np.float64)
    eye = np.asarray(cam.location, dtype=np.float64)
    return (np.einsum("ti,ti->t", ng, corners[:, 0] - eye) > 0).astype(np.float64)


def _unit_rows(a, sign=1.0, out=None):
    """Rows (3, N) normalized (one reciprocal, three products), times ``sign``, into ``out``
    (``a`` itself may be given: it is read first); a zero vector stays 0. The sums of
    squares in place: the search spends a tenth of its time here."""
    length = np.multiply(a[0], a[0])
    square = np.multiply(a[1], a[1])
    length += square
    np.multiply(a[2], a[2], out=square)
    length += square
    np.sqrt(length, out=length)
    inv = np.zeros_like(length)
    np.divide(sign, length, out=inv, where=length > 0)
    return np.multiply(a, inv, out=out)


# How far below 0 every light's n.l must be proven, relative to |N| |l|, for ``unlit``: far
# above float64 rounding, so that no evaluation's n.l can round to above 0 (the gate's side)
UNLIT_MARGIN = 1e-9


def unlit(state, material, corners, normals) -> np.ndarray:
    """(T,) True where no light reaches any point of the triangle, proven: per-pixel's colour
    is then the same constant everywhere on it (emission and ambient), Gouraud's too, and the
    error is 0 up to rounding, so the search needs no refinement there (a scan's side turned
    away from every light: 42 % of the bunny's triangles).

    Each light's diffuse and specular terms are gated by n.l > 0 (``equation.py``); n.l <= 0
    at every point is proven from the corners: n is normalize(sum b_k N_k), so for a
    directional light l n.l has the sign of sum b_k N_k.l, at most max_k N_k.l; for a
    positional one l is along L - sum b_j P_j, and (sum b_k N_k).(L - sum b_j P_j) = sum_kj
    b_k b_j N_k.(L - P_j) is at most the largest of the 9 products (the weights b_k b_j sum
    to 1). Required below -UNLIT_MARGIN |N| |L - P|; the light's ambient part must be
    constant too (nothing, or a light neither attenuated nor a spot). Not claimed under
    two-sided lighting (the back's n is -n) or colour material (per-vertex colours)."""
    corners = np.asarray(corners, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    dark = np.ones(len(corners), bool)
    if state.light_model.two_side or color_material_targets(material):
        return dark & False
    for light in state.lights:
        ambient = np.multiply(rgb(material.ambient), rgb(light.ambient))
        if not (is_zero(tuple(ambient)) or light.type == DIRECTIONAL
                or (light.type == POINT and not light.attenuated)):
            return dark & False
        size = np.linalg.norm(normals, axis=2)  # (T, 3): |N_k|
        with np.errstate(all="ignore"):  # a NaN (a zero direction, a bad corner) claims nothing
            if light.type == DIRECTIONAL:
                d = np.asarray(light.direction, dtype=np.float64)
                d = d / np.linalg.norm(d)
                bound = np.einsum("tki,i->tk", normals, d) + UNLIT_MARGIN * size
            else:
                to_light = np.asarray(light.position, dtype=np.float64) - corners  # (T, 3 j, 3)
                far = np.linalg.norm(to_light, axis=2)  # (T, 3 j)
                bound = (np.einsum("tki,tji->tkj", normals, to_light)
                         + UNLIT_MARGIN * size[:, :, None] * far[:, None, :])
            dark &= (bound.reshape(len(corners), -1) <= 0).all(axis=1)
    return dark


class _Triangles:
    """One material's triangles, lit at their corners once; ``error`` evaluates anywhere on
    a slice of them. Shared by the threads of a search (nothing in it changes)."""

    def __init__(self, state, material, corners, normals):
        self.state, self.material = state, material
        cam = state.camera
        origin = np.zeros(3) if cam is None else np.asarray(cam.location, np.float64)
        corners = np.asarray(corners, dtype=np.float64)
        normals = np.asarray(normals, dtype=np.float64)
        back = backfacing(state, corners).astype(bool)
        self.backfacing = back.astype(np.float64)
        lm = state.light_model
        self.clamp = lm.clamp
        with np.errstate(all="ignore"):
            lit = light_points(state, material, corners.reshape(-1, 3),
                               normals.reshape(-1, 3), dtype=np.float64,
                               label=f"{material.name} (Gouraud error)")
        self.found = lit.nonfinite

        def side(front, back_colors):  # per triangle, the side the camera sees: (T, 3, 3)
            if front is None:
                return None
            front = front.reshape(-1, 3, 3)
            if back_colors is None:
                return front
            return np.where(back[:, None, None], back_colors.reshape(-1, 3, 3), front)

        secondary = side(lit.specular, lit.back_specular)
        self.separate = secondary is not None
        # what is interpolated, per triangle (T, rows, 3 corners): the position (relative
        # to the eye), the normal, Gouraud's primary and secondary colours
        parts = [corners - origin, normals, side(lit.front, lit.back)]
        self.corner_rows = np.ascontiguousarray(np.concatenate(
            parts + ([secondary] if self.separate else []), axis=2).transpose(0, 2, 1))
        # per-pixel's colour: the equation and the finish, recorded once (block_backend.py)
        rec = Recorder(state, np.float64, origin=origin)
        P, n = rec.input(), rec.input()
        self.local = lm.local_viewer
        v = rec.input() if self.local else None
        self.two_side = lm.two_side
        bf = rec.input(rows=False) if self.two_side else None
        primary, secondary = shade(rec, state, material, Surface(P=P, n=n, v=v, backfacing=bf))
        self.program = rec.program(finish(rec, primary, secondary, lm.clamp))

    def _view(self, P):
        """The unit vectors towards the eye (rows), from positions relative to it."""
        cam = self.state.camera
        if cam is None:
            return np.array([[0.0], [0.0], [1.0]])
        if cam.ortho:
            return np.asarray(cam.axis_z, dtype=np.float64)[:, None]
        return _unit_rows(P, -1.0)

    def error(self, sl, cells, grid):
        """max over RGB of |per-pixel - Gouraud| (T, K, S) at the points ``grid`` (S, 3) of
        each cell (T, K, 3 corners, 3 barycentric; None: the whole triangle) of the
        triangles ``sl`` (a slice of T), and the NaN and infinities met: a NaN is taken as 0,
        an infinity as the colour's limit."""
        X = self.corner_rows[sl]  # (T, rows, 3)
        T, C = X.shape[:2]
        with np.errstate(all="ignore"):
            # the rows at each cell's corners, then at its points, rows first: (C, T * K * S)
            at = X[:, None] if cells is None else np.matmul(X[:, None],
                                                            cells.transpose(0, 1, 3, 2))
            K = at.shape[1]
            at = np.ascontiguousarray(at.transpose(2, 0, 1, 3)).reshape(C, T * K, 3)
            rows = np.matmul(at, grid.T).reshape(C, -1)
            P = rows[0:3]
            inputs = [P, _unit_rows(rows[3:6], out=rows[3:6])]
            if self.local:
                inputs.append(np.broadcast_to(self._view(P), P.shape))
            if self.two_side:
                inputs.append(np.repeat(self.backfacing[sl], K * len(grid)))
            (pixel,) = self.program.run(*inputs)
            pixel = np.asarray(pixel, dtype=np.float64)
            if pixel.ndim == 1:  # the colour folded to a constant
                pixel = pixel[:, None]
            g = rows[6:9]
            if self.separate:
                g += rows[9:12]
                if self.clamp:
                    np.clip(g, 0.0, 1.0, out=g)
            diff = pixel - g
            d = np.abs(diff, out=diff).max(axis=0).reshape(T, K, -1)
        found = nonfinite.count(d)
        if found.total:
            d = np.nan_to_num(d, nan=0.0, posinf=CONST_LIMIT)
        return d, found


# each child of a cell (``_split``'s order) as barycentric combinations of the cell's corners
CHILDREN = _split(np.eye(3)[None, None])[0]  # (4, 3 child corners, 3 cell corners)
BY_POINT = CHILD_POINTS.T.ravel()  # the children's points, point by point: 10 x 4 children


def _search(tris, sl, grid, keep, levels) -> TriangleErrors:
    """The search of the module's docstring on the triangles ``sl`` of ``tris``, together."""
    T = sl.stop - sl.start
    pts = barycentric_grid(grid)
    e, found = tris.error(sl, None, pts)
    e = e[:, 0]
    rows = np.arange(T)
    j = e.argmax(axis=1)
    val, b = e[rows, j], pts[j]
    cells = np.broadcast_to(np.eye(3), (T, 1, 3, 3))  # (T, kept, 3 corners, 3 barycentric)
    own = None  # (T, kept, 10): the errors at the kept cells' 3-interval grids
    for _ in range(levels):
        K = cells.shape[1]
        if own is None and grid == 2 * CELL:  # the first grid is the triangle's split grid
            ce = e[:, None]
        else:
            new = SPLIT_GRID if own is None else SPLIT_GRID[NEW_POINTS]  # first: all new
            e, f = tris.error(sl, cells, new)  # (T, K, 28 or 18)
            found = found + f
            if own is None:
                ce = e
            else:
                ce = np.empty((T, K, len(SPLIT_GRID)))
                ce[:, :, OWN_POINTS] = own
                ce[:, :, NEW_POINTS] = e
            # the best point of the new ones (the carried values were seen before)
            flat = e.reshape(T, -1)
            j = flat.argmax(axis=1)
            better = flat[rows, j] > val
            k, s = np.divmod(j, len(new))
            b = np.where(better[:, None], np.einsum("tj,tji->ti", new[s], cells[rows, k]), b)
            val = np.where(better, flat[rows, j], val)
        # keep the children whose 10 points hold the largest errors (in children's order:
        # cell k's child c is 4 k + c, the first of equal ones first)
        child = np.take(ce, BY_POINT, axis=2).reshape(T, K, len(CELL_POINTS), 4)
        best = child[:, :, 0].copy()  # (T, K, 4): each child's largest; maximum of slices,
        for p in range(1, len(CELL_POINTS)):  # faster than a reduction over 10
            np.maximum(best, child[:, :, p], out=best)
        top = np.argsort(-best.reshape(T, 4 * K), axis=1, kind="stable")[:, :keep]
        parent, which = np.divmod(top, 4)
        own = child[rows[:, None], parent, :, which]  # (T, keep, 10)
        cells = np.matmul(CHILDREN[which], cells[rows[:, None], parent])
    return TriangleErrors(val, b, found)


def _allocator_headroom():
    """Let the C allocator keep the search's temporaries between steps. glibc's malloc hands
    freed memory above a trim threshold back to the system at once and faults it in again,
    page by page, on the next allocation; the threshold follows the largest block freed
    (mallopt(3): M_MMAP_THRESHOLD's dynamic adjustment), so that after the first small
    blocks every step of the search paid for its few MB of temporaries anew: measured 1.6 to
    2 times slower. A 30 MB block allocated and freed (never touched) raises it, as any large
    array freed in Blender does; elsewhere this costs nothing."""
    np.empty(30 * 2 ** 20 // 8)


def triangle_error_steps(state, material, corners, normals, grid=GRID, keep=KEEP,
                         levels=LEVELS, chunk=CHUNK, threads=None, stage="triangles"):
    """``triangle_errors`` stepped (``steps.py``): yields ``Progress(stage, triangles done,
    triangles)`` after each round of chunks (one a thread) and returns the TriangleErrors."""
    corners, normals = np.asarray(corners), np.asarray(normals)
    T = len(corners)
    if T == 0:
        return TriangleErrors(np.zeros(0), np.zeros((0, 3)), nonfinite.NonFinite())
    _allocator_headroom()
    # the triangles no light reaches last, sampled on the first grid only (``unlit``)
    dark = unlit(state, material, corners, normals)
    order = np.argsort(dark, kind="stable")
    tris = _Triangles(state, material, corners[order], normals[order])
    lit = T - int(dark.sum())
    work = [(slice(i, min(i + chunk, lit)), levels) for i in range(0, lit, chunk)]
    work += [(slice(i, min(i + chunk, T)), 0) for i in range(lit, T, chunk)]
    parts, done = [], 0
    for results in steps.rounds(lambda w: _search(tris, w[0], grid, keep, w[1]), work,
                                threads):
        parts += results
        done += sum(len(r.error) for r in results)
        yield steps.Progress(stage, done, T)
    found = sum((p.nonfinite for p in parts), tris.found)
    nonfinite.report(found, f"{material.name} (Gouraud error)",
                     "taken as 0 (NaN) or the colour's limit (infinity)")
    error, bary = np.empty(T), np.empty((T, 3))
    error[order] = np.concatenate([p.error for p in parts])
    bary[order] = np.concatenate([p.bary for p in parts])
    return TriangleErrors(error, bary, found)


def triangle_errors(state, material, corners, normals, grid=GRID, keep=KEEP,
                    levels=LEVELS, chunk=CHUNK, threads=None) -> TriangleErrors:
    """The largest |per-pixel - Gouraud| (max over RGB) on each triangle of ``material``:
    ``corners`` and ``normals`` (T, 3, 3) in world space, normals unit, counter-clockwise
    seen from the front. See the module's docstring for the search; ``chunk`` triangles are
    searched at a time (about 3 MB of temporaries each), on ``threads`` threads (default: the
    idle cores, ``steps.workers``)."""
    return steps.run(triangle_error_steps(state, material, corners, normals, grid, keep,
                                          levels, chunk, threads))


def mesh_triangle_error_steps(state, mesh, stage="triangles", **search):
    """``mesh_triangle_errors`` stepped: yields ``Progress(stage, done, triangles with a
    classic material)``."""
    T = len(mesh.corners)
    error, bary = np.zeros(T), np.full((T, 3), 1.0 / 3.0)
    found = nonfinite.NonFinite()
    by_name = {m.name: m for m in state.materials}
    parts = [(by_name[name], np.nonzero(mesh.material == index)[0])
             for index, name in enumerate(mesh.material_names) if name in by_name]
    parts = [(m, sel) for m, sel in parts if len(sel)]
    total, base = sum(len(sel) for _, sel in parts), 0
    for mat, sel in parts:
        r = yield from steps.relabel(
            triangle_error_steps(state, mat, mesh.corners[sel], mesh.normals[sel], **search),
            stage, base, total)
        error[sel], bary[sel] = r.error, r.bary
        found = found + r.nonfinite
        base += len(sel)
    return TriangleErrors(error, bary, found)


def mesh_triangle_errors(state, mesh, **search) -> TriangleErrors:
    """Per triangle of a reference ``MeshData`` (world space, each triangle's material's
    normals): the error of its classic material; 0 where it has none."""
    return steps.run(mesh_triangle_error_steps(state, mesh, **search))


def face_errors(triangle_error, tri_poly, faces: int) -> np.ndarray:
    """(faces,) the largest of each polygon's triangles' errors (0 for a face without one)."""
    out = np.zeros(faces)
    if len(tri_poly):
        np.maximum.at(out, np.asarray(tri_poly), np.asarray(triangle_error, dtype=np.float64))
    return out
