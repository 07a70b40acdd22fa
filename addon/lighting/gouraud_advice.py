"""Where to subdivide: for an error budget, the faces Gouraud gets wrong and the subdivision
that brings the worst under it (no bpy).

A face is predicted after ``level`` subdivisions by splitting each of its triangles ``level``
times into 4 at the edges' midpoints, positions on the flat triangle and normals the
normalized interpolation of its corner normals (the surface per-pixel shading already sees),
and estimating the Gouraud error of the pieces (``gouraud_error.triangle_errors``). Blender's
Subdivision modifier (Catmull-Clark) also moves the vertices towards a smooth surface and
recomputes the normals, so the prediction is a model: ``scripts/gouraud_error.py`` measures
it against the subdivided mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import steps
from .gouraud_error import LEVELS, face_errors, triangle_error_steps

MAX_LEVEL = 4  # 256 pieces a triangle; Blender's modifier offers up to 6 in the viewport


def split(corners, normals, level: int):
    """Each triangle (T, 3, 3) split ``level`` times into 4: (T * 4^level, 3, 3) corners and
    unit normals, and each piece's triangle (T * 4^level,). A piece corner at barycentric b
    of its triangle is at b.P with the normal normalize(b.N): the surface and normals
    per-pixel shading sees on the triangle."""
    P = np.asarray(corners, dtype=np.float64)
    N = np.asarray(normals, dtype=np.float64)
    cells = np.eye(3)[None]  # (pieces, 3 corners, 3 barycentric) of one triangle
    for _ in range(level):
        a, b, c = cells[:, 0], cells[:, 1], cells[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        cells = np.stack([np.stack(t, 1) for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c),
                                                  (ab, bc, ca))], 1).reshape(-1, 3, 3)
    pieces = len(cells)
    Q = np.einsum("qkj,tji->tqki", cells, P).reshape(-1, 3, 3)
    M = _unit(np.einsum("qkj,tji->tqki", cells, N)).reshape(-1, 3, 3)
    return Q, M, np.repeat(np.arange(len(P)), pieces)


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(n > 0, v / np.where(n > 0, n, 1.0), 0.0)


def piece_search(level: int) -> dict:
    """The search for pieces of ``level`` subdivisions: the whole face's at level 0; for
    pieces 2^-level of it, a smaller grid, fewer cells and fewer halvings (their cells
    end as small, relative to the face, as level 0's), so that 4^level pieces cost less."""
    if level == 0:
        return {}
    return dict(grid=6, keep=3, levels=max(LEVELS - level - 2, 4))


@dataclass
class Advice:
    """``errors[L]`` (F,): each face's predicted worst error after L subdivisions (NaN-free;
    -1 where not predicted: the face was already under the budget at a lower level; for a
    face still over the budget after L, a value above the budget that may fall short of its
    worst: the search stops at the first samples over it, see ``advise_steps``);
    ``face_level`` (F,): the fewest subdivisions that bring each face under ``budget``
    (MAX_LEVEL + 1 where none up to MAX_LEVEL does); ``level``: the uniform level for the
    whole mesh (its worst face's); ``predicted``: the worst face's error at ``level`` (at
    least that, when no level up to MAX_LEVEL brings every face under).

    An advice that is not ``complete`` (``uniform_level_steps`` stopped once a face was shown
    to need more than MAX_LEVEL) decides ``level`` (MAX_LEVEL + 1) and nothing per face:
    ``errors`` holds level 0's only, ``face_level`` is -1 but for the faces shown beyond, and
    ``predicted`` is the largest first sample of those at MAX_LEVEL (the error there is at
    least that)."""

    budget: float
    errors: list
    face_level: np.ndarray
    level: int
    predicted: float
    complete: bool = True  # False: only ``level`` decided (``uniform_level_steps``)

    @property
    def over(self) -> np.ndarray:
        """Indices of the faces over the budget as they are."""
        return np.nonzero(self.errors[0] > self.budget)[0]


# A piece's first samples (its search's first grid): a face one of whose pieces has one above
# the budget is over it, whatever the rest of the search would find.
FIRST_SAMPLES = dict(grid=6, levels=0)


def _worst_pieces(state, mesh, by_name, tri, level, search, stage):
    """Stepped: per triangle of ``tri`` (indices into ``mesh``), the largest error of its
    pieces after ``level`` splits, each piece searched with ``search``."""
    per_tri = np.zeros(len(tri))
    parts = [(by_name[name], np.nonzero(mesh.material[tri] == index)[0])
             for index, name in enumerate(mesh.material_names) if name in by_name]
    parts = [(m, sel) for m, sel in parts if len(sel)]
    total, base = sum(len(sel) for _, sel in parts) * 4 ** level, 0
    for mat, sel in parts:
        P, N, parent = split(mesh.corners[tri[sel]], mesh.normals[tri[sel]], level)
        r = yield from steps.relabel(triangle_error_steps(state, mat, P, N, **search), stage,
                                     base, total)
        np.maximum.at(per_tri, sel[parent], r.error)
        base += len(P)
    return per_tri


def advise_steps(state, mesh, tri_poly, faces: int, budget: float,
                 max_level: int = MAX_LEVEL, level0=None, stage="advice", **search):
    """``advise`` stepped (``steps.py``): yields ``Progress`` per level ("<stage>, level L,
    first samples", then "<stage>, level L": pieces searched of the level's pieces) and
    returns the Advice.

    At each level every piece of the faces still over the budget is first sampled on its
    search's first grid (``FIRST_SAMPLES``: 28 points); a face with a sample above the budget
    stays over it (each sample is the error at a point of the piece, so the whole search
    could only find more), and only the other faces' pieces are searched whole. The advice
    (which faces go under at which level, the error predicted there, the uniform level) is
    the same as if every piece were searched whole; a face that stays over learns only that
    it is over, not by how much (a scanned mesh's faces across the specular gate, which no
    subdivision cures, cost the whole search at every level otherwise)."""
    if not budget > 0:
        raise ValueError(f"the error budget must be positive, not {budget!r}")
    tri_poly = np.asarray(tri_poly)
    by_name = {m.name: m for m in state.materials}
    errors = []
    todo = np.ones(faces, bool)
    level_of = np.full(faces, max_level + 1)
    for level in range(max_level + 1):
        tri = np.nonzero(todo[tri_poly])[0]
        err = np.full(faces, -1.0)
        if level == 0 and level0 is not None:
            err = face_errors(level0, tri_poly, faces)
        elif len(tri):
            first = yield from _worst_pieces(state, mesh, by_name, tri, level, FIRST_SAMPLES,
                                             f"{stage}, level {level}, first samples")
            first = face_errors(first, tri_poly[tri], faces)
            err[todo] = first[todo]
            rest = tri[first[tri_poly[tri]] <= budget]
            if len(rest):
                whole = yield from _worst_pieces(state, mesh, by_name, rest, level,
                                                 search or piece_search(level),
                                                 f"{stage}, level {level}")
                searched = np.zeros(faces, bool)
                searched[tri_poly[rest]] = True
                err[searched] = face_errors(whole, tri_poly[rest], faces)[searched]
        errors.append(err)
        done = todo & (err <= budget)
        level_of[done] = level
        todo &= ~done
        if not todo.any():
            break
    level = int(level_of.max()) if faces else 0
    predicted = 0.0
    if faces and level <= max_level:
        # the worst face at the uniform level: each face at its own level is under the
        # budget; the faces that reach it earlier are taken at the level they reached it
        predicted = float(max(errors[min(int(l), len(errors) - 1)][f]
                              for f, l in enumerate(level_of)))
    elif faces:
        predicted = float(errors[-1].max())
    return Advice(budget, errors, level_of, level, predicted)


AHEAD_FIRST = 64  # faces sampled ahead first (the worst), before all the others over the budget


def _beyond_steps(state, mesh, by_name, tri_poly, faces, budget, max_level, over, stage):
    """Stepped: the faces among ``over`` (a face mask) whose pieces' first samples exceed the
    budget at every level from 1 to ``max_level`` (at each level only the faces still in
    question are sampled), and their largest first sample at ``max_level``."""
    tri_poly = np.asarray(tri_poly)
    left, first = over.copy(), np.zeros(faces)
    for level in range(1, max_level + 1):
        tri = np.nonzero(left[tri_poly])[0]
        if not len(tri):
            break
        worst = yield from _worst_pieces(state, mesh, by_name, tri, level, FIRST_SAMPLES,
                                         f"{stage}, level {level}")
        first = face_errors(worst, tri_poly[tri], faces)
        left &= first > budget
    return left, np.where(left, first, -1.0)


def uniform_level_steps(state, mesh, tri_poly, faces: int, budget: float,
                        max_level: int = MAX_LEVEL, level0=None, stage="advice", **search):
    """The advice as far as the uniform level and the error predicted there decide it (the
    operator's line): the same ``level`` and ``predicted`` as ``advise_steps``, at less cost
    where no level brings every face under. Stepped (``steps.py``).

    With ``level0``, the faces over the budget are first sampled ahead, on their pieces'
    first samples only, level after level (``_beyond_steps``; the ``AHEAD_FIRST`` worst
    faces, then the others). A face with a first sample over the budget at every level up
    to ``max_level`` is over at every level in ``advise_steps`` too (there that sample
    decides it), so it needs more than ``max_level`` and so does the uniform level: the
    advice stops there (not ``complete``). Otherwise (no face shown beyond, or no
    ``level0``) the whole ``advise_steps`` runs and its Advice is returned."""
    if not budget > 0:
        raise ValueError(f"the error budget must be positive, not {budget!r}")
    if level0 is not None and faces:
        errors0 = face_errors(level0, tri_poly, faces)
        by_name = {m.name: m for m in state.materials}
        over = errors0 > budget
        worst = np.zeros(faces, bool)  # first the worst faces: the likeliest to be beyond
        worst[np.argsort(-errors0, kind="stable")[:AHEAD_FIRST]] = True
        for ahead, which in ((over & worst, "worst"), (over & ~worst, "other")):
            if not ahead.any():
                continue
            beyond, first = yield from _beyond_steps(
                state, mesh, by_name, tri_poly, faces, budget, max_level, ahead,
                f"{stage}, ahead for the {which} faces")
            if beyond.any():
                face_level = np.where(beyond, max_level + 1, -1)
                return Advice(budget, [errors0], face_level, max_level + 1,
                              float(first.max()), complete=False)
    return (yield from advise_steps(state, mesh, tri_poly, faces, budget, max_level, level0,
                                    stage, **search))


def advise(state, mesh, tri_poly, faces: int, budget: float, max_level: int = MAX_LEVEL,
           level0=None, **search) -> Advice:
    """The advice for a reference ``MeshData`` whose triangle ``i`` belongs to polygon
    ``tri_poly[i]`` of ``faces``: each face is split further only while it is over
    ``budget`` (a face under it stays as it is, so the cost follows the faces that need
    it). ``level0``: the triangles' errors as they are, when already known."""
    return steps.run(advise_steps(state, mesh, tri_poly, faces, budget, max_level, level0,
                                  **search))
