"""The per-face Gouraud error (addon/lighting/gouraud_error.py) against a dense float64
evaluation written here, on triangles whose highlight peak lies inside, on an edge and at a
vertex, and on whole spheres.

The dense evaluation is this file's own: a barycentric grid of 1/600 (180,901 points a
triangle) and then a 1/60,000 grid around its best point, each point lit by the float64
numpy model straight through (``equation.shade``, no blocks, no search) and Gouraud's
colour interpolated here from corners lit the same way. The estimate must come within
``SEARCH_SHORTFALL`` of that maximum on every face (``SPHERE_RATIO`` of it on a sphere's),
and never above it by more than the dense grid's own shortfall; at the point the estimate
names, the error is recomputed from tests/core_reference.py (gl_spec, no extension code)
and must agree to 1e-9: the estimate is the error at a point of the face, so it cannot
overstate the face's maximum.
"""

import math

import numpy as np
import pytest

from classic_shading.addon.lighting import gouraud_error as ge
from classic_shading.addon.lighting.state import Camera, Light, LightingState, LightModel, Material
from gouraud_error_reference import dense_max, spec_error, unit, unit_rows

# The estimate's own shortfall at a smooth maximum (the 12 peak cases): its last cells are
# 2^-LEVELS of the edges, sampled every 1/CELL of that, so a kept cell holding the maximum
# leaves it at most (curvature / 2) x (2^-16 / 3)^2 = 1.3e-8 above the best sample, for
# curvatures below 1e3 (as GRID_SHORTFALL's); measured: ratio 1.0000000 in all 12.
SEARCH_SHORTFALL = 0.5 * 1e3 * (2.0 ** -ge.LEVELS / ge.CELL) ** 2
# On the sphere's faces, some of whose maxima lie on a clamp's ridge (a kink, where the search
# falls short linearly, not quadratically): a measured floor, min 0.99961, median 1.000000.
SPHERE_RATIO = 0.998
# The dense maximum is a grid's, itself a lower bound: at a smooth maximum it falls short by
# at most (curvature / 2) x (grid spacing)^2, about 1e-10 for spacings of 1/60,000 and
# curvatures below 1e3, so the estimate may pass it by that much and no more. That the
# estimate never overstates the true maximum is shown by recomputing it with gl_spec at the
# point it names, a point of the face.
GRID_SHORTFALL = 1e-8


def camera_at(eye):
    """A camera at ``eye`` looking at the origin (+Z of the world up where possible)."""
    eye = np.asarray(eye, float)
    back = eye / np.linalg.norm(eye)  # camera +Z
    up = np.array([0.0, 0.0, 1.0]) if abs(back[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(up, back)
    x /= np.linalg.norm(x)
    y = np.cross(back, x)
    M = tuple(tuple(float(c) for c in row) for row in
              ((x[0], y[0], back[0], eye[0]), (x[1], y[1], back[1], eye[1]),
               (x[2], y[2], back[2], eye[2]), (0.0, 0.0, 0.0, 1.0)))
    return Camera("Camera", M, (-0.4, 0.4, -0.4, 0.4))


def sphere_triangle(spread=0.35):
    """A triangle with its corners on the unit sphere around +Z, normals = positions."""
    a = [unit((math.sin(spread) * math.cos(t), math.sin(spread) * math.sin(t),
               math.cos(spread))) for t in (0.3, 0.3 + 2 * math.pi / 3, 0.3 + 4 * math.pi / 3)]
    P = np.array(a)
    return P[None], P[None].copy()


def peak_state(normals, b_peak, shininess=60.0, local=False, clamp=True):
    """A sun whose Blinn-Phong half vector is the interpolated normal at ``b_peak``: the
    highlight's peak sits there (inside, on an edge, at a vertex)."""
    cam = camera_at((0.3, -0.4, 6.0))
    v = unit(cam.axis_z)
    h = unit(np.asarray(b_peak) @ normals)
    l = unit(2 * (v @ h) * h - v)
    sun = Light("Sun", "DIRECTIONAL", direction=tuple(l), diffuse=(0.5, 0.4, 0.3, 1),
                specular=(1.0, 0.9, 0.8, 1))
    mat = Material("Shiny", diffuse=(0.6, 0.3, 0.2, 1), specular=(0.9, 0.9, 0.9, 1),
                   shininess=shininess, mode="GOURAUD")
    return LightingState([sun], [mat], LightModel(local_viewer=local, clamp=clamp), cam), mat


CASES = {
    "peak inside": (1 / 3, 1 / 3, 1 / 3),
    "peak inside, off centre": (0.6, 0.25, 0.15),
    "peak on an edge": (0.5, 0.5, 0.0),
    "peak at a vertex": (1.0, 0.0, 0.0),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("shininess, local, clamp", [(60.0, False, True), (20.0, True, False),
                                                     (128.0, False, True)])
def test_estimate_against_dense_float64(case, shininess, local, clamp):
    P, N = sphere_triangle()
    state, mat = peak_state(N[0], CASES[case], shininess, local, clamp)
    r = ge.triangle_errors(state, mat, P, N)
    est, b = float(r.error[0]), r.bary[0]
    true = dense_max(state, mat, P[0], N[0])
    at = spec_error(state, mat, P[0], N[0], b)
    print(f"\n{case}, shininess {shininess}, local viewer {local}, clamp {clamp}: estimate "
          f"{est:.9g}, dense {true:.9g}, ratio {est / true:.7f}, at b={np.round(b, 4)}; "
          f"gl_spec there {at:.9g}")
    assert true > 0.05  # a highlight Gouraud gets wrong
    assert (b >= 0).all() and abs(b.sum() - 1) < 1e-12
    assert abs(at - est) <= 1e-9  # the value is the error at a real point of the face
    assert est <= true + GRID_SHORTFALL
    assert est >= true - SEARCH_SHORTFALL


def sphere_mesh(segments, rings):
    """A UV sphere as triangles (corners counter-clockwise from outside), normals =
    positions, each quad split along one diagonal."""
    tris = []
    def p(i, j):
        th, ph = math.pi * j / rings, 2 * math.pi * i / segments
        return (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th))
    for j in range(rings):
        for i in range(segments):
            a, b, c, d = p(i, j), p(i, j + 1), p(i + 1, j + 1), p(i + 1, j)
            if j > 0:
                tris.append((a, b, d))
            if j < rings - 1:
                tris.append((b, c, d))
    P = np.array(tris, float)
    return P, P.copy()


def _sphere_state():
    """A sun and a point light with specular, a shiny material, local viewer."""
    cam = camera_at((1.0, -5.0, 2.0))
    lights = [Light("Sun", "DIRECTIONAL", direction=tuple(unit((0.5, -0.8, 0.6))),
                    specular=(1, 1, 1, 1)),
              Light("Point", "POINT", position=(2.0, -2.5, 1.5), diffuse=(0.6, 0.6, 0.5, 1),
                    specular=(0.8, 0.8, 0.8, 1), linear_attenuation=0.05)]
    mat = Material("Shiny", diffuse=(0.7, 0.3, 0.2, 1), specular=(0.9, 0.9, 0.9, 1),
                   shininess=40.0)
    return LightingState(lights, [mat], LightModel(local_viewer=True), cam), mat


def test_sphere_every_face_against_dense():
    """A coarse sphere under a point light and a sun, local viewer: per triangle, the
    estimate against the dense maximum (a 1/200 grid here, 80 triangles)."""
    P, N = sphere_mesh(10, 5)
    state, mat = _sphere_state()
    r = ge.triangle_errors(state, mat, P, N)
    ratios, excess = [], []
    for t in range(len(P)):
        true = dense_max(state, mat, P[t], N[t], m=200, fine=20000)
        # the estimate is the error at a point of the face (gl_spec agrees): never an
        # overstatement; where it passes the dense value, the 1/200 grid missed a peak
        assert abs(spec_error(state, mat, P[t], N[t], r.bary[t]) - r.error[t]) <= 1e-9, t
        excess.append(r.error[t] - true)
        if true > 1e-3:
            ratios.append(r.error[t] / true)
    ratios, excess = np.array(ratios), np.array(excess)
    print(f"\nsphere 10x5, {len(P)} triangles, {len(ratios)} with an error above 1e-3: ratio "
          f"to the dense maximum min {ratios.min():.6f}, median {np.median(ratios):.6f}, max "
          f"{ratios.max():.6f}; the estimate above the dense grid's on {(excess > 0).sum()} "
          f"triangles, by at most {excess.max():.3g}; worst error {r.error.max():.4g}")
    assert ratios.min() >= SPHERE_RATIO
    assert np.median(ratios) >= 0.9999


def test_two_sided_separate_specular_and_back_faces():
    """Back faces seen by the camera under two-sided lighting, separate specular colour:
    the module's value at its point is gl_spec's."""
    P, N = sphere_mesh(8, 4)
    cam = camera_at((0.0, -0.3, 0.2))  # inside the sphere: it sees the backs
    sun = Light("Sun", "DIRECTIONAL", direction=(0.0, 1.0, 0.2), specular=(1, 1, 1, 1))
    mat = Material("M", specular=(0.8, 0.8, 0.8, 1), shininess=30.0)
    state = LightingState([sun], [mat], LightModel(two_side=True, local_viewer=True,
                                                   color_control="SEPARATE_SPECULAR_COLOR"),
                          cam)
    r = ge.triangle_errors(state, mat, P, N)
    assert ge.backfacing(state, P).all()
    for t in np.argsort(-r.error)[:6]:
        assert abs(spec_error(state, mat, P[t], N[t], r.bary[t]) - r.error[t]) <= 1e-9


def test_flat_triangle_with_equal_normals_has_no_error():
    """Diffuse light from a sun on a flat triangle: both shadings are the same constant."""
    P = np.array([[[0, 0, 0], [1, 0, 0], [0, 1, 0]]], float)
    N = np.tile([0.0, 0.0, 1.0], (1, 3, 1))
    sun = Light("Sun", "DIRECTIONAL", direction=(0.2, 0.1, 1.0))
    mat = Material("M")
    state = LightingState([sun], [mat], LightModel(), camera_at((0.2, 0.3, 5.0)))
    assert ge.triangle_errors(state, mat, P, N).error[0] <= 1e-15


def test_face_errors_take_the_worst_triangle():
    assert ge.face_errors([0.1, 0.3, 0.2], [0, 0, 1], 3).tolist() == [0.3, 0.2, 0.0]


def test_split_keeps_the_surface_per_pixel_shading_sees():
    """A split piece's corners lie on its triangle, their normals the normalized
    interpolation of the triangle's: per-pixel shading of the pieces is the triangle's."""
    from classic_shading.addon.lighting.gouraud_advice import split

    P, N = sphere_triangle()
    Q, M, parent = split(P, N, 2)
    assert Q.shape == (16, 3, 3) and (parent == 0).all()
    corners = Q.reshape(-1, 3)
    # barycentric coordinates of each piece corner on the parent, then its normal
    b = np.linalg.solve(P[0].T, corners.T).T
    assert np.allclose(b.sum(axis=1), 1.0, rtol=0, atol=1e-12) and (b >= -1e-12).all()
    assert np.allclose(M.reshape(-1, 3), unit_rows(b @ N[0]), atol=1e-12, rtol=0)


def bumpy_sphere_mesh(segments, rings):
    """``sphere_mesh`` with a radius varying by 4 % (the normals stay the sphere's: a mesh
    whose normals are not its facets', as an imported or smoothed one)."""
    P, N = sphere_mesh(segments, rings)
    x, y, z = P[..., 0], P[..., 1], P[..., 2]
    r = 1.0 + 0.04 * np.sin(5 * x + 1) * np.sin(7 * y + 2) * np.sin(6 * z + 3)
    return P * r[..., None], N


def test_bumpy_sphere_under_a_spot_hdr_against_dense():
    """Another mesh and state for the chunked search: a bumpy sphere under a spot light's
    cone and a sun, HDR (nothing clamped), infinite viewer; per triangle against the dense
    maximum (1/200 grid), and gl_spec at the point named."""
    P, N = bumpy_sphere_mesh(10, 5)
    cam = camera_at((1.0, -5.0, 2.0))
    spot = Light("Spot", "SPOT", position=(1.5, -3.0, 2.0),
                 spot_direction=tuple(unit((-1.5, 3.0, -2.0))), spot_cutoff=35.0,
                 spot_exponent=10.0, diffuse=(0.9, 0.8, 0.7, 1), specular=(1, 1, 1, 1),
                 quadratic_attenuation=0.02)
    sun = Light("Sun", "DIRECTIONAL", direction=tuple(unit((0.5, -0.8, 0.6))),
                specular=(1, 1, 1, 1))
    mat = Material("Hot", diffuse=(1.5, 0.6, 0.3, 1), specular=(2.0, 2.0, 2.0, 1),
                   shininess=80.0)
    state = LightingState([spot, sun], [mat], LightModel(clamp=False), cam)
    r = ge.triangle_errors(state, mat, P, N)
    ratios = []
    for t in range(len(P)):
        assert abs(spec_error(state, mat, P[t], N[t], r.bary[t]) - r.error[t]) <= 1e-9, t
        true = dense_max(state, mat, P[t], N[t], m=200, fine=20000)
        if true > 1e-3:
            ratios.append(r.error[t] / true)
    ratios = np.array(ratios)
    print(f"\nbumpy sphere 10x5 under a spot and a sun, HDR: {len(P)} triangles, "
          f"{len(ratios)} with an error above 1e-3: ratio to the dense maximum min "
          f"{ratios.min():.6f}, median {np.median(ratios):.6f}; worst error {r.error.max():.4g}")
    assert len(ratios) > 40 and r.error.max() > 0.5
    assert ratios.min() >= SPHERE_RATIO
    assert np.median(ratios) >= 0.9999


def test_chunks_and_threads_change_nothing():
    """Each triangle's search is its own: one triangle at a time on one thread gives the
    same values and points, to the bit, as chunks over threads."""
    P, N = sphere_mesh(24, 12)
    state, mat = _sphere_state()
    one = ge.triangle_errors(state, mat, P, N, chunk=1, threads=1)
    many = ge.triangle_errors(state, mat, P, N, chunk=50, threads=3)
    assert (one.error == many.error).all() and (one.bary == many.bary).all()
    assert one.error.max() > 0.2


def test_steps_report_progress_and_return_the_result():
    from classic_shading.addon.lighting import steps

    P, N = sphere_mesh(24, 12)
    state, mat = _sphere_state()
    gen = ge.triangle_error_steps(state, mat, P, N, chunk=100, threads=2, stage="tris")
    seen = []
    while True:
        try:
            seen.append(next(gen))
        except StopIteration as stop:
            result = stop.value
            break
    # chunks of 100 of the lit triangles, then of the unlit ones (``unlit``), two a round
    dark = int(ge.unlit(state, mat, P, N).sum())
    sizes = [min(100, n - i) for n in (528 - dark, dark) for i in range(0, n, 100)]
    assert 0 < dark < 528 and sizes[-1] < 100
    assert [p.done for p in seen] == [sum(sizes[:i + 2]) for i in range(0, len(sizes), 2)]
    assert {(p.stage, p.total) for p in seen} == {("tris", 528)}
    whole = ge.triangle_errors(state, mat, P, N)
    assert (result.error == whole.error).all()
    assert (steps.run(ge.triangle_error_steps(state, mat, P[:0], N[:0])).error.shape == (0,))


def test_the_search_spends_the_evaluations_it_counts(monkeypatch):
    """``evaluations`` (the figure the docstring and the benchmark quote) is what the search
    evaluates: counted at ``_Triangles.error``, for the face's search and the advice's."""
    from classic_shading.addon.lighting.gouraud_advice import piece_search

    P, N = sphere_mesh(8, 4)
    state, mat = _sphere_state()
    counted = []
    real = ge._Triangles.error

    def counting(self, sl, cells, grid):
        counted.append((sl.stop - sl.start) * (1 if cells is None else cells.shape[1])
                       * len(grid))
        return real(self, sl, cells, grid)

    monkeypatch.setattr(ge._Triangles, "error", counting)
    dark = int(ge.unlit(state, mat, P, N).sum())  # sampled on the first grid only
    assert 0 < dark < len(P)
    for search in ({}, piece_search(1), piece_search(4)):
        counted.clear()
        ge.triangle_errors(state, mat, P, N, **search)
        assert sum(counted) == ((len(P) - dark) * ge.evaluations(**search)
                                + dark * ge.evaluations(**{**search, "levels": 0})), search
    assert ge.evaluations() == 66 + 28 + 4 * 18 + 14 * 6 * 18


def test_advice_first_samples_change_no_decision(monkeypatch):
    """The advice samples each piece's first grid before searching it whole, and stops at a
    face with a sample over the budget: every decision (the level each face needs, the
    uniform level, the error predicted there) is the one of the whole search, and the value
    kept for a face that stays over is over the budget and no more than the whole search's."""
    from types import SimpleNamespace

    from classic_shading.addon.lighting import gouraud_advice

    P, N = sphere_mesh(8, 4)
    cam = camera_at((0.0, -6.0, 0.0))
    light = Light("Light", "POINT", position=(-3.0, -5.0, 3.0), diffuse=(0.9, 0.9, 0.9, 1),
                  specular=(1, 1, 1, 1))
    mat = Material("Shiny", ambient=(0.2, 0.2, 0.2, 1), diffuse=(0.7, 0.25, 0.15, 1),
                   specular=(0.9, 0.9, 0.9, 1), shininess=40.0)
    state = LightingState([light], [mat], LightModel(local_viewer=True), cam)
    mesh = SimpleNamespace(corners=P, normals=N, material=np.zeros(len(P), int),
                           material_names=["Shiny"])
    faces, tri_poly = len(P) // 2, np.arange(len(P)) // 2  # two triangles a face
    fast = gouraud_advice.advise(state, mesh, tri_poly, faces, 0.07)
    # corners only: the error there is 0, no face is decided early: every piece searched whole
    monkeypatch.setattr(gouraud_advice, "FIRST_SAMPLES", dict(grid=1, levels=0))
    whole = gouraud_advice.advise(state, mesh, tri_poly, faces, 0.07)
    assert (fast.face_level == whole.face_level).all()
    assert (fast.level, fast.predicted) == (whole.level, whole.predicted)
    assert 2 <= fast.level <= gouraud_advice.MAX_LEVEL and len(fast.over) > 4
    decided = 0
    for f_err, w_err in zip(fast.errors, whole.errors):
        under = w_err <= 0.07
        assert (f_err[under] == w_err[under]).all()
        assert (f_err[~under] > 0.07).all() and (f_err[~under] <= w_err[~under]).all()
        decided += int((f_err[~under] < w_err[~under]).sum())
    assert decided > 0  # the first samples did decide faces


def _advice_sphere(light):
    """An 8x4 sphere (two triangles a face) under ``light``, a shiny material, local viewer:
    (state, mesh, tri_poly, faces)."""
    from types import SimpleNamespace

    P, N = sphere_mesh(8, 4)
    cam = camera_at((0.0, -6.0, 0.0))
    mat = Material("Shiny", ambient=(0.2, 0.2, 0.2, 1), diffuse=(0.7, 0.25, 0.15, 1),
                   specular=(0.9, 0.9, 0.9, 1), shininess=40.0)
    state = LightingState([light], [mat], LightModel(local_viewer=True), cam)
    mesh = SimpleNamespace(corners=P, normals=N, material=np.zeros(len(P), int),
                           material_names=["Shiny"])
    return state, mesh, np.arange(len(P)) // 2, len(P) // 2


@pytest.mark.parametrize("cone", [180.0, 6.0])
def test_operator_advice_has_the_level_of_the_whole_advice(cone):
    """The operator's advice (``uniform_level_steps``) against the whole advice: where a level
    brings every face under (no spot cone) it is the whole advice, every figure the same;
    where a spot cone's edge crosses faces (a step no subdivision resolves) it stops at the
    first faces shown beyond level 4, each of which the whole advice also finds beyond, with
    the same uniform level and a predicted error over the budget and no more than the whole
    advice's."""
    from classic_shading.addon.lighting import gouraud_advice, steps

    light = Light("Light", "SPOT" if cone < 180 else "POINT", position=(-3.0, -5.0, 3.0),
                  diffuse=(0.9, 0.9, 0.9, 1), specular=(1, 1, 1, 1),
                  spot_direction=tuple(unit((3.0, 5.0, -3.0))), spot_cutoff=cone)
    state, mesh, tri_poly, faces = _advice_sphere(light)
    budget = 0.07
    level0 = ge.mesh_triangle_errors(state, mesh).error
    whole = gouraud_advice.advise(state, mesh, tri_poly, faces, budget, level0=level0)
    line = steps.run(gouraud_advice.uniform_level_steps(state, mesh, tri_poly, faces, budget,
                                                        level0=level0))
    beyond = line.face_level > gouraud_advice.MAX_LEVEL
    print(f"\ncone {cone}: whole advice level {whole.level}, predicted {whole.predicted:.6g}, "
          f"{(whole.face_level > gouraud_advice.MAX_LEVEL).sum()} faces beyond; the line's: "
          f"level {line.level}, predicted {line.predicted:.6g}, complete {line.complete}, "
          f"{beyond.sum()} faces shown beyond")
    assert line.level == whole.level and len(whole.over) > 4
    if cone == 180.0:
        assert line.complete and 2 <= line.level <= gouraud_advice.MAX_LEVEL
        assert line.predicted == whole.predicted
        assert (line.face_level == whole.face_level).all()
        assert all((a == b).all() for a, b in zip(line.errors, whole.errors))
    else:
        assert not line.complete and line.level == gouraud_advice.MAX_LEVEL + 1
        assert beyond.any() and (whole.face_level[beyond] == line.level).all()
        assert (line.face_level[~beyond] == -1).all()
        assert budget < line.predicted <= whole.predicted


def test_triangles_no_light_reaches_are_proven_and_have_no_error():
    """``unlit`` claims a triangle only where every light's n.l is below 0 on all of it: on
    the sphere under a sun and a point light, the claimed ones (the side turned away from
    both) have no error in the dense float64 evaluation (rounding only), and the search
    (first grid only there) says so; the triangles beside them, which a light reaches, are
    not claimed and keep the whole search. A light whose ambient part varies (attenuated),
    or two-sided lighting, claims nothing."""
    import dataclasses

    P, N = sphere_mesh(10, 5)
    state, mat = _sphere_state()
    dark = ge.unlit(state, mat, P, N)
    r = ge.triangle_errors(state, mat, P, N)
    dense = np.array([dense_max(state, mat, P[t], N[t], m=60, fine=600)
                      for t in range(len(P))])
    print(f"\nsphere 10x5: {dark.sum()} of {len(P)} triangles unlit; dense maximum there "
          f"{dense[dark].max():.3g}, estimate {r.error[dark].max():.3g}; elsewhere the "
          f"smallest dense maximum {dense[~dark].min():.3g}")
    assert 10 <= dark.sum() <= len(P) - 10
    assert dense[dark].max() <= 1e-15 and r.error[dark].max() <= 1e-15
    assert (r.error[~dark] == ge.triangle_errors(state, mat, P[~dark], N[~dark]).error).all()
    ambient = dataclasses.replace(state.lights[1], ambient=(0.1, 0.1, 0.1, 1.0))
    varying = dataclasses.replace(state, lights=[state.lights[0], ambient])
    assert not ge.unlit(varying, mat, P, N).any()
    two_sided = dataclasses.replace(state, light_model=LightModel(local_viewer=True,
                                                                   two_side=True))
    assert not ge.unlit(two_sided, mat, P, N).any()


def test_threads_follow_the_idle_cores(monkeypatch):
    """``steps.workers``: the cores the load average leaves idle (at least 1, at most 4);
    a number given is kept; no load average (Windows): every core up to 4."""
    from classic_shading.addon.lighting import steps

    monkeypatch.setattr(steps.os, "cpu_count", lambda: 2)
    for load, want in ((0.2, 2), (0.6, 1), (3.9, 1)):
        monkeypatch.setattr(steps.os, "getloadavg", lambda load=load: (load, load, load))
        assert steps.workers() == want, load
    assert steps.workers(3) == 3
    monkeypatch.setattr(steps.os, "cpu_count", lambda: 16)
    assert steps.workers() == 4  # load 3.9: 12 idle, at most 4

    def no_load():
        raise OSError("no load average")

    monkeypatch.setattr(steps.os, "getloadavg", no_load)
    assert steps.workers() == 4
