"""Where Gouraud misses: the largest difference between per-pixel and Gouraud shading on a face.

For a triangle with corners P_k and unit corner normals N_k, at barycentric b:

- per-pixel (Phong shading) lights the point sum b_k P_k with the normal
  normalize(sum b_k N_k), as the reference renderer and the material tree do;
- Gouraud interpolates the corners' lit colours sum b_k c_k (each clamped like OpenGL unless
  the scene is HDR; the back colour where the camera sees the back under two-sided lighting;
  the separate specular colour added after);

and the error is max over RGB of |per-pixel - Gouraud| as rendered (``equation.finish``: the
clamp or the HDR limit, primary and secondary summed). Both colours come from ``shade`` of
``equation.py`` (one source of truth) through the float64 numpy backend.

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
``tests/test_gouraud_error.py`` (at least 0.998 of it on every face there). Cost: 66 +
16 x 24 x 10 = 3906 evaluations a triangle.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import nonfinite
from .backend import NumpyBackend
from .equation import CONST_LIMIT, Surface, finish, shade
from .vertex_lighting import PointColors, combine, light_points

GRID = 10  # intervals per edge of the first grid: 66 points a triangle
KEEP = 6  # cells kept per level
LEVELS = 16  # halvings of the cells: 2^-16 = 1.5e-5 of the triangle's edges at the end
CELL = 3  # intervals per edge of the grid sampled in each cell: 10 points
CHUNK = 256  # triangles searched together: 256 x 24 cells x 10 points a level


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


class _Triangles:
    """One material's triangles, lit at their corners once; ``error`` evaluates anywhere."""

    def __init__(self, state, material, corners, normals):
        self.state, self.material = state, material
        self.corners = np.asarray(corners, dtype=np.float64)
        self.normals = np.asarray(normals, dtype=np.float64)
        self.backfacing = backfacing(state, self.corners)
        self.clamp = state.light_model.clamp
        with np.errstate(all="ignore"):
            lit = light_points(state, material, self.corners.reshape(-1, 3),
                               self.normals.reshape(-1, 3), dtype=np.float64,
                               label=f"{material.name} (Gouraud error)")
        self.corner_colors = lit
        self.found = lit.nonfinite
        self.B = NumpyBackend(state, np.float64)

    def _gouraud(self, t, b):
        def interp(a):
            return None if a is None else np.einsum("pk,pki->pi", b, a.reshape(-1, 3, 3)[t])

        c = self.corner_colors
        lit = PointColors(interp(c.front), interp(c.back), interp(c.specular),
                          interp(c.back_specular))
        return combine(lit, self.backfacing[t], self.clamp)

    def _pixel(self, t, b):
        P = np.einsum("pk,pki->pi", b, self.corners[t])
        n = np.einsum("pk,pki->pi", b, self.normals[t])
        length = np.linalg.norm(n, axis=1, keepdims=True)
        n = np.where(length > 0, n / np.where(length > 0, length, 1.0), 0.0)
        cam = self.state.camera
        if cam is None:
            v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), P.shape)
        elif cam.ortho:
            v = np.broadcast_to(np.asarray(cam.axis_z, dtype=np.float64), P.shape)
        else:
            d = np.asarray(cam.location, dtype=np.float64) - P
            dn = np.linalg.norm(d, axis=1, keepdims=True)
            v = np.where(dn > 0, d / np.where(dn > 0, dn, 1.0), 0.0)
        surface = Surface(P=P, n=n, v=v, backfacing=self.backfacing[t])
        primary, secondary = shade(self.B, self.state, self.material, surface)
        c = finish(self.B, primary, secondary, self.clamp)
        return np.broadcast_to(np.asarray(c, dtype=np.float64), P.shape)

    def error(self, t, b):
        """max over RGB of |per-pixel - Gouraud| at triangles ``t`` (K,), barycentric ``b``
        (K, 3); a NaN is counted (``found``) and taken as 0, an infinity as the limit."""
        with np.errstate(all="ignore"):
            d = np.abs(self._pixel(t, b) - self._gouraud(t, b)).max(axis=1)
        self.found = self.found + nonfinite.count(d)
        return np.nan_to_num(d, nan=0.0, posinf=CONST_LIMIT)


def triangle_errors(state, material, corners, normals, grid=GRID, keep=KEEP,
                    levels=LEVELS, chunk=CHUNK) -> TriangleErrors:
    """The largest |per-pixel - Gouraud| (max over RGB) on each triangle of ``material``:
    ``corners`` and ``normals`` (T, 3, 3) in world space, normals unit, counter-clockwise
    seen from the front. See the module's docstring for the search; ``chunk`` triangles are
    searched at a time (about 0.6 MB of points each)."""
    corners, normals = np.asarray(corners), np.asarray(normals)
    parts = [_search(state, material, corners[i:i + chunk], normals[i:i + chunk], grid, keep,
                     levels) for i in range(0, max(len(corners), 1), chunk)]
    found = sum((p.nonfinite for p in parts), nonfinite.NonFinite())
    nonfinite.report(found, f"{material.name} (Gouraud error)",
                     "taken as 0 (NaN) or the colour's limit (infinity)")
    return TriangleErrors(np.concatenate([p.error for p in parts]),
                          np.concatenate([p.bary for p in parts]), found)


def _search(state, material, corners, normals, grid, keep, levels) -> TriangleErrors:
    tris = _Triangles(state, material, corners, normals)
    T = len(tris.corners)
    if T == 0:
        return TriangleErrors(np.zeros(0), np.zeros((0, 3)), tris.found)
    pts = barycentric_grid(grid)
    t = np.repeat(np.arange(T), len(pts))
    e = tris.error(t, np.tile(pts, (T, 1))).reshape(T, -1)
    j = e.argmax(axis=1)
    val, b = e[np.arange(T), j], pts[j]
    cells = np.broadcast_to(np.eye(3), (T, 1, 3, 3))  # (T, kept, 3 corners, 3 barycentric)
    for _ in range(levels):
        children = _split(cells)  # (T, 4 x kept, 3, 3)
        C = children.shape[1]
        p = np.einsum("sk,tckj->tcsj", CELL_POINTS, children)  # (T, C, S, 3)
        ce = tris.error(np.repeat(np.arange(T), C * len(CELL_POINTS)),
                        p.reshape(-1, 3)).reshape(T, C, -1)
        cell_best = ce.max(axis=2)
        top = np.argsort(-cell_best, axis=1, kind="stable")[:, :keep]
        cells = np.take_along_axis(children, top[:, :, None, None], axis=1)
        flat = ce.reshape(T, -1)
        j = flat.argmax(axis=1)
        better = flat[np.arange(T), j] > val
        b = np.where(better[:, None], p.reshape(T, -1, 3)[np.arange(T), j], b)
        val = np.where(better, flat[np.arange(T), j], val)
    return TriangleErrors(val, b, tris.found)


def _split(cells):
    """Each cell (T, K, 3 corners, 3 barycentric) into its 4 midpoint children."""
    a, b, c = cells[:, :, 0], cells[:, :, 1], cells[:, :, 2]
    ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
    kids = np.stack([np.stack([a, ab, ca], 2), np.stack([ab, b, bc], 2),
                     np.stack([ca, bc, c], 2), np.stack([bc, ca, ab], 2)], 2)
    return kids.reshape(cells.shape[0], -1, 3, 3)


def mesh_triangle_errors(state, mesh, **search) -> TriangleErrors:
    """Per triangle of a reference ``MeshData`` (world space, each triangle's material's
    normals): the error of its classic material; 0 where it has none."""
    T = len(mesh.corners)
    error, bary = np.zeros(T), np.full((T, 3), 1.0 / 3.0)
    found = nonfinite.NonFinite()
    by_name = {m.name: m for m in state.materials}
    for index, name in enumerate(mesh.material_names):
        sel = np.nonzero(mesh.material == index)[0]
        if name not in by_name or len(sel) == 0:
            continue
        r = triangle_errors(state, by_name[name], mesh.corners[sel], mesh.normals[sel],
                            **search)
        error[sel], bary[sel] = r.error, r.bary
        found = found + r.nonfinite
    return TriangleErrors(error, bary, found)


def face_errors(triangle_error, tri_poly, faces: int) -> np.ndarray:
    """(faces,) the largest of each polygon's triangles' errors (0 for a face without one)."""
    out = np.zeros(faces)
    if len(tri_poly):
        np.maximum.at(out, np.asarray(tri_poly), np.asarray(triangle_error, dtype=np.float64))
    return out
