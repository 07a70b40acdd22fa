"""The pure core over its whole domain, against references it shares no code with.

Written to kill the mutants that ``scripts/mutation.py`` (mutmut) makes of addon/lighting/:
every backend the core has (numpy arrays by points and by components, the folded constants,
the bake's recorded program in float64 and float32, ``evaluate``) is compared with
tests/core_reference.py (OpenGL 2.1 from tests/gl_spec.py) on random states that reach every
light type with every flag, exponents up to 1e7, cutoff-180 and cutoff-90 spots,
unattenuated positional lights, negative and over-bright colours, clamped and HDR; the
limits OpenGL leaves undefined and the validator's messages against values derived by hand.

Tolerances: float64 against float64, a rounding of 1e-16 relative per operation, times an
exponent s for a power of a cosine (s up to 1e7: 2e-9 relative), over colours of at most
``magnitude`` (the sum of |every coefficient| times the largest attenuation); a lobe above
128 is the series of equation.sharp_lobe, off by at most 67 / s^4 of the lobe (its
docstring's bound, checked directly below). float32 (the bake): 6e-8 relative per
operation times the exponent (<= 128) and a few dozen operations: 2e-5 relative.
"""

import functools
import math
import random
import warnings

import numpy as np
import pytest

import core_reference as ref
from classic_shading.addon.lighting import (
    backend,
    equation,
    mesh_geometry as mg,
    vertex_lighting as vl,
)
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import (
    Camera,
    Light,
    LightingState,
    LightModel,
    Material,
    StateError,
)

EXPONENTS = (0.0, 1.0, 2.5, 64.0, 128.0, 128.5, 200.0, 1e3, 1e5, 1e7)


def _rotation(rng):
    """A random proper rotation (3x3), from Gram-Schmidt on random vectors."""
    a = np.array([rng.gauss(0, 1) for _ in range(3)])
    a /= np.linalg.norm(a)
    b = np.array([rng.gauss(0, 1) for _ in range(3)])
    b -= a * (a @ b)
    b /= np.linalg.norm(b)
    return np.stack([a, b, np.cross(a, b)], axis=1)


def random_camera(rng):
    R = _rotation(rng)
    eye = [rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-6, 6)]
    M = tuple(tuple(float(x) for x in R[i]) + (eye[i],) for i in range(3)) + ((0, 0, 0, 1),)
    return Camera("Camera", M, (-0.4, 0.4, -0.3, 0.3))


def _color(rng, top=1.0, negative=False):
    kind = rng.random()
    if kind < 0.15:
        return (0.0, 0.0, 0.0, 1.0)
    c = [rng.uniform(0, top) for _ in range(3)]
    if negative and rng.random() < 0.3:
        c[rng.randrange(3)] = -rng.uniform(0, 0.5)
    return tuple(c) + (1.0,)


def random_light(rng, i):
    kind = rng.choice(["DIRECTIONAL", "POINT", "SPOT", "SPOT"])
    r3 = lambda lo, hi: tuple(rng.uniform(lo, hi) for _ in range(3))  # noqa: E731
    top = rng.choice([1.0, 2.0])
    light = Light(f"L{i}", kind, ambient=_color(rng, top, True), diffuse=_color(rng, top, True),
                  specular=_color(rng, top, True), position=r3(-4, 4),
                  direction=r3(-1, 1), spot_direction=r3(-1, 1))
    if kind != "DIRECTIONAL":
        light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation = \
            rng.choice([(1.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                        (rng.uniform(0.25, 2), rng.uniform(0, 1), rng.uniform(0, 1)),
                        (1.0, rng.uniform(0, 1), 0.0), (1.0, 0.0, rng.uniform(0, 1)),
                        (rng.uniform(0.25, 2), 0.0, 0.0)])
    if kind == "SPOT":
        light.spot_cutoff = rng.choice([180.0, 90.0, rng.uniform(5, 89), rng.uniform(30, 89)])
        light.spot_exponent = rng.choice(EXPONENTS)
    return light


def random_case(rng, max_lights=6):
    lights = [random_light(rng, i) for i in range(rng.randint(1, max_lights))]
    mat = Material("M", emission=_color(rng, 0.3, True), ambient=_color(rng),
                   diffuse=_color(rng), specular=_color(rng),
                   shininess=rng.choice(EXPONENTS),
                   specular_model=rng.choice(["PHONG", "BLINN_PHONG"]))
    lm = LightModel(ambient=_color(rng, 0.5), local_viewer=rng.random() < 0.5,
                    two_side=rng.random() < 0.5,
                    color_control=rng.choice(["SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"]),
                    clamp=rng.random() < 0.6)
    return LightingState(lights, [mat], lm, random_camera(rng)).validate(), mat


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _turn(axis, angle, rng):
    """``axis`` (unit) turned by ``angle`` about a random perpendicular."""
    p = np.cross(axis, _unit([rng.gauss(0, 1) for _ in range(3)]))
    p = _unit(p)
    return math.cos(angle) * axis + math.sin(angle) * p


def points_for(state, mat, rng, count=20):
    """Random points and normals, plus points inside every sharp lobe (a lobe of exponent s
    is 1e-9 beyond an angle of sqrt(40 / s): random points never see it)."""
    P = [np.array([rng.uniform(-2, 2) for _ in range(3)]) for _ in range(count)]
    n = [_unit([rng.gauss(0, 1) for _ in range(3)]) for _ in range(count)]
    eye = np.asarray(state.camera.location)
    for L in state.lights:
        for _ in range(6):
            if L.type == "SPOT" and L.spot_exponent > 0 and L.spot_cutoff != 180.0:
                s = _unit(L.spot_direction)
                a = rng.uniform(0, math.sqrt(30 / L.spot_exponent))
                a = min(a, math.radians(L.spot_cutoff) * 1.02)
                p = np.asarray(L.position) + rng.uniform(0.5, 3) * _turn(s, a, rng)
            else:
                p = np.array([rng.uniform(-2, 2) for _ in range(3)])
            l = _unit(L.direction) if L.type == "DIRECTIONAL" else _unit(np.asarray(L.position) - p)
            v = _unit(eye - p) if state.light_model.local_viewer else \
                _unit(state.camera.axis_z)
            h = _unit(l + v) if np.linalg.norm(l + v) > 1e-6 else l
            shininess = max(mat.shininess, 1.0)
            P.append(p)
            n.append(_turn(h, rng.uniform(0, math.sqrt(30 / shininess)), rng))
    return np.array(P), np.array(n)


def magnitude(state, mat):
    """Sum of |every coefficient product| times the largest attenuation: a bound of any
    channel of either sum, independent of the code under test."""
    total = sum(abs(x) for x in mat.emission[:3]) + sum(
        abs(a * b) for a, b in zip(mat.ambient[:3], state.light_model.ambient[:3]))
    for L in state.lights:
        att = 1.0 if L.type == "DIRECTIONAL" else 1.0 / L.constant_attenuation
        for k, I in ((mat.ambient, L.ambient), (mat.diffuse, L.diffuse),
                     (mat.specular, L.specular)):
            total += att * sum(abs(a * b) for a, b in zip(k[:3], I[:3]))
    return total


def tolerance(state, mat):
    """The float64 bound of the module docstring: rounding times the largest exponent, and
    67 / s^4 (with 10 % room for the series' later terms) for each lobe above 128."""
    big = max([mat.shininess] + [L.spot_exponent for L in state.lights] + [1.0])
    lobe = 0.0
    for s in [mat.shininess] + [L.spot_exponent for L in state.lights if L.type == "SPOT"]:
        if s > equation.SHARP_EXPONENT:
            lobe += 74.0 / s ** 4
    return magnitude(state, mat) * (1e-12 + 4e-16 * big + lobe) + 1e-12


def _want(state, mat, P, n, backfacing):
    return np.array([ref.color(state, mat, p, q, b) for p, q, b in zip(P, n, backfacing)])


def _view(state, P):
    v = np.asarray(state.camera.location) - P
    return v / np.linalg.norm(v, axis=1, keepdims=True)


CASES = 100
PARTS = {}  # case index: (primary, secondary) per point, unclamped


@functools.cache
def _cases():
    """The random cases and their reference colours, made once per process (gl_spec is
    plain Python: a few seconds; mutmut's workers, forked after a first run, inherit it)."""
    rng = random.Random(19)
    out = []
    for k in range(CASES):
        state, mat = random_case(rng)
        # every light model and every kind of material, whatever the draws
        lm = state.light_model
        lm.local_viewer, lm.two_side, lm.clamp = bool(k & 1), bool(k & 2), bool(k & 8)
        lm.color_control = "SEPARATE_SPECULAR_COLOR" if k & 4 else "SINGLE_COLOR"
        mat.specular_model = ("PHONG", "BLINN_PHONG")[(k // 16) % 2]
        mat.shininess = EXPONENTS[k % len(EXPONENTS)]
        P, n = points_for(state, mat, rng)
        backfacing = np.array([rng.random() < 0.4 for _ in range(len(P))])
        out.append((state, mat, P, n, backfacing, _want(state, mat, P, n, backfacing)))
        PARTS[len(out) - 1] = [ref.parts(state, mat, p, q) for p, q in zip(P, n)]
    return tuple(out)


@pytest.fixture
def cases():
    return _cases()


def _domain_seen(cases):
    """What the random states reached: every light type with every flag."""
    seen = set()
    for state, mat, *_ in cases:
        lm = state.light_model
        for L in state.lights:
            seen.add((L.type, L.attenuated, L.has_cone, L.spot_exponent > 128))
        seen.add(("material", mat.specular_model, mat.shininess > 128, mat.shininess == 0))
        seen.add(("model", lm.local_viewer, lm.two_side, lm.color_control, lm.clamp))
    return seen


def test_the_random_states_reach_the_whole_domain(cases):
    seen = _domain_seen(cases)
    for t in ("POINT", "SPOT"):
        for att in (False, True):
            assert (t, att, False, False) in seen
    for att in (False, True):
        for sharp in (False, True):
            assert ("SPOT", att, True, sharp) in seen
    assert ("DIRECTIONAL", False, False, False) in seen
    for model in ("PHONG", "BLINN_PHONG"):
        for sharp, zero in ((False, False), (True, False), (False, True)):
            assert ("material", model, sharp, zero) in seen
    for lv in (False, True):
        for ts in (False, True):
            for cc in ("SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"):
                for clamp in (False, True):
                    assert ("model", lv, ts, cc, clamp) in seen, (lv, ts, cc, clamp)
    # and the colours: some above 1, some below 0 (the clamps matter)
    every = np.concatenate([c[-1] for c in cases if not c[0].light_model.clamp])
    assert every.max() > 1.0 and every.min() < 0.0


def _check(got, want, tol, what):
    got = np.asarray(got, float)
    assert got.shape == want.shape, (what, got.shape, want.shape)
    err = np.abs(got - want)
    assert np.isfinite(got).all() and (err <= tol).all(), (what, err.max(), tol)


@pytest.mark.parametrize("full", [False, True])
def test_lit_color_by_points_against_the_specification(cases, full):
    for state, mat, P, n, bf, want in cases:
        B = NumpyBackend(state, np.float64)
        surface = equation.Surface(P=P, n=n, v=lambda P=P, s=state: _view(s, P),
                                   backfacing=bf.astype(float))
        got = equation.lit_color(B, state, mat, surface, full=full)
        _check(np.broadcast_to(got, P.shape), want, tolerance(state, mat), "lit_color")


def test_lit_color_by_components_against_the_specification(cases):
    for state, mat, P, n, bf, want in cases:
        B = NumpyBackend(state, np.float64, soa=True)
        surface = equation.Surface(P=P.T.copy(), n=n.T.copy(), v=_view(state, P).T.copy(),
                                   backfacing=bf.astype(float))
        got = equation.lit_color(B, state, mat, surface)
        got = np.broadcast_to(np.asarray(got)[:, None] if np.ndim(got) == 1 else got, P.T.shape)
        _check(got.T, want, tolerance(state, mat), "soa")


def test_folded_constants_against_the_specification(cases):
    """One point given as constants: the whole equation folds at build time (the node
    backend's constant path), to a 3-tuple."""
    for state, mat, P, n, bf, want in cases[:60]:
        B = NumpyBackend(state, np.float64)
        for i in range(0, len(P), 5):
            v = tuple(float(x) for x in _view(state, P[i:i + 1])[0])
            surface = equation.Surface(P=tuple(map(float, P[i])), n=tuple(map(float, n[i])),
                                       v=v, backfacing=float(bf[i]))
            got = equation.lit_color(B, state, mat, surface)
            assert isinstance(got, tuple)
            _check(np.array([got]), want[i:i + 1], tolerance(state, mat), "folded")


def test_bake_program_against_the_specification(cases):
    """light_points (blocks of 5 over 2 threads, and one block) and combine, float64."""
    for k, (state, mat, P, n, bf, want) in enumerate(cases):
        block, threads = (5, 2) if k % 5 == 0 else (7, 1) if k % 5 == 1 else (vl.BLOCK, None)
        lit = vl.light_points(state, mat, P, n, dtype=np.float64, block=block, threads=threads)
        lm = state.light_model
        assert (lit.back is not None) == lm.two_side
        assert (lit.specular is not None) == (lm.color_control == "SEPARATE_SPECULAR_COLOR")
        got = vl.combine(lit, backfacing=bf, clamp=lm.clamp)
        _check(got, want, tolerance(state, mat), "light_points")


def test_bake_in_float32_with_the_objects_matrix(cases):
    """The bake's own call: float32, object-space input through a matrix, exponents up to
    128 (above, float32 is the stability suite's subject)."""
    M = np.array([[0.0, -2.0, 0.0, 0.3], [2.0, 0.0, 0.0, -0.2], [0.0, 0.0, 2.0, 0.1],
                  [0.0, 0.0, 0.0, 1.0]])
    inv = np.linalg.inv(M)
    checked = 0
    for state, mat, P, n, bf, want in cases:
        exps = [mat.shininess] + [L.spot_exponent for L in state.lights]
        if max(exps) > 128:
            continue
        local_P = P @ inv[:3, :3].T + inv[:3, 3]
        local_n = n @ M[:3, :3]  # the inverse of the normal matrix
        lit = vl.light_points(state, mat, local_P.astype(np.float32),
                              local_n.astype(np.float32), dtype=np.float32, block=7,
                              threads=2, matrix=M)
        got = vl.combine(lit, backfacing=bf, clamp=state.light_model.clamp)
        assert got.dtype == np.float32
        _check(got, want, 2e-5 * (1 + magnitude(state, mat)), "float32")
        checked += 1
    assert checked > 15


def test_evaluate_against_the_specification(cases):
    for k, (state, mat, P, n, _bf, _want) in enumerate(cases[:80]):
        B = NumpyBackend(state, np.float64)
        clamp = state.light_model.clamp
        pri, sec = vl.evaluate(B, state, mat, P, n, _view(state, P), clamp)
        parts = PARTS[k]
        want_p = np.array([p for p, _ in parts])
        want_p = np.clip(want_p, 0, 1) if clamp else want_p
        _check(pri, want_p, tolerance(state, mat), "evaluate primary")
        if state.light_model.color_control == "SEPARATE_SPECULAR_COLOR":
            want_s = np.array([s for _, s in parts])
            _check(sec, np.clip(want_s, 0, 1) if clamp else want_s, tolerance(state, mat),
                   "evaluate secondary")
        else:
            assert sec is None


# --- the sharp lobe's own bound ----------------------------------------------------------

@pytest.mark.parametrize("s", [128.5, 200.0, 1e3, 1e5, 1e7])
def test_sharp_lobe_is_the_power_of_the_cosine_within_its_bound(s):
    B = NumpyBackend(None, np.float64)
    angles = np.linspace(0, math.sqrt(60 / s), 400)
    a = np.array([[0.0, 0.0, 1.0]] * len(angles))
    b = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    got = equation.sharp_lobe(B, a, b, s)
    want = np.cos(angles) ** s
    assert np.abs(got - want).max() <= 67 / s ** 4 * 1.1 + 4e-16 * s
    assert want.max() == 1.0 and want.min() < 1e-12  # the whole lobe was seen


# --- OpenGL's undefined points, defined (equation.py's docstring), by hand -----------------

def _plain(kind="POINT", **kw):
    light = Light("L", kind, ambient=(0.25, 0.25, 0.25, 1), diffuse=(0.5, 0.5, 0.5, 1),
                  specular=(1, 1, 1, 1), **kw)
    mat = Material("M", emission=(0.01, 0.02, 0.03, 1), ambient=(1, 1, 1, 1),
                   diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1), shininess=10.0)
    cam = Camera("C", ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 5), (0, 0, 0, 1)), (-1, 1, -1, 1))
    state = LightingState([light], [mat], LightModel(ambient=(0, 0, 0, 1), clamp=False), cam)
    return state.validate(), mat


def _at(state, mat, P, n, float32=True):
    """The colour at one point by every numpy path (by points, by components, the bake's
    program in float64 and float32), which must agree; the float64 one. ``float32=False``
    where the point is closer to a boundary than float32 resolves (6e-8 relative to the
    camera's distance, the bake's origin)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no 0 / 0 reaches numpy, so none warns either
        return _every_path(state, mat, P, n, float32)


def _every_path(state, mat, P, n, float32):
    P, n = np.array([P], float), np.array([n], float)
    v = _view(state, P)
    by_points = np.broadcast_to(equation.lit_color(
        NumpyBackend(state, np.float64), state, mat, equation.Surface(P, n, v)), (1, 3))[0]
    soa = equation.lit_color(NumpyBackend(state, np.float64, soa=True), state, mat,
                             equation.Surface(P.T.copy(), n.T.copy(), v.T.copy()))
    soa = np.broadcast_to(np.asarray(soa).reshape(3, -1), (3, 1))[:, 0]
    bake = vl.light_points(state, mat, P, n, dtype=np.float64).front[0]
    bake32 = vl.light_points(state, mat, P.astype(np.float32), n.astype(np.float32)).front[0]
    scale = 1 + np.abs(by_points)
    for other, tol in ((soa, 1e-15), (bake, 1e-15)) + (((bake32, 1e-6),) if float32 else ()):
        assert np.isfinite(other).all() and (np.abs(other - by_points) <= tol * scale).all(), \
            (by_points, other)
    return by_points


def test_a_point_at_the_light_gets_emission_and_ambient_only():
    # l = 0 (d / max(|d|, LENGTH_FLOOR)): no diffuse, and the gate n.l > 0 shuts the highlight
    state, mat = _plain(position=(0.0, 0.0, 0.0))
    assert np.allclose(_at(state, mat, (0, 0, 0), (0, 0, 1)), [0.26, 0.27, 0.28], atol=1e-15,
                       rtol=0)
    # 1e-12 away, straight above along n: l = n exactly, diffuse 0.5, n.h = (1 + 1) / |.|
    near = _at(state, mat, (0, 0, -1e-12), (0, 0, 1), float32=False)
    assert np.allclose(near, [1.76, 1.77, 1.78], atol=1e-12, rtol=0)


def test_a_zero_attenuation_is_floored_and_the_color_kept_inside_the_limit():
    # k = (0, 0, 0): 1 / max(0, 1e-30) = 1e30; the ambient 0.25e30 and more stay finite, and
    # the HDR limit holds the sum at 1e37 at the most
    state, mat = _plain(constant_attenuation=0.0, position=(0.0, 0.0, 1.0))
    c = _at(state, mat, (0, 0, 0), (1, 0, 0))  # n.l = 0: the ambient only
    assert np.allclose(c, 0.25e30 + np.array([0.01, 0.02, 0.03]), rtol=1e-12)
    state.lights[0].ambient = (2e7, -2e7, 2e7, 1)
    assert np.allclose(_at(state, mat, (0, 0, 0), (1, 0, 0)), [1e37, -1e37, 1e37], rtol=1e-12)
    P, n = np.zeros((1, 3)), np.array([[1.0, 0.0, 0.0]])
    for dtype in (np.float64, np.float32):
        pri, sec = vl.evaluate(NumpyBackend(state, dtype), state, mat, P, n, _view(state, P),
                               False)
        assert sec is None and pri.dtype == dtype
        assert np.allclose(pri, [[1e37, -1e37, 1e37]], rtol=1e-6)
        pri, _ = vl.evaluate(NumpyBackend(state, dtype), state, mat, P, n, _view(state, P),
                             True)
        assert pri.tolist() == [[1.0, 0.0, 1.0]]
    # a colour that folds to a constant (no light reaches the material) keeps the dtype
    state.lights = []
    pri, _ = vl.evaluate(NumpyBackend(state, np.float32), state, mat, P, n, _view(state, P),
                         False)
    assert pri.dtype == np.float32 and pri.shape == (1, 3)


def test_huge_coefficients_are_folded_inside_the_limit():
    # 1e30 * 1e30 would be 1e60 (an infinity in float32): folded to CONST_LIMIT = 1e37
    assert equation.factors((1e30, 0.5, 1.0), (1e30, 2.0, 1.0)) == ((1e37, 1.0, 1.0),
                                                                    (1.0, 1.0, 1.0))
    assert equation.factors((-1e30, 0.5, 1.0), (1e30, 2.0, 1.0))[0] == (-1e37, 1.0, 1.0)
    assert equation.factors((1e29, 0.5, 1.0), (1e7, 2.0, 1.0)) == ((1e29, 0.5, 1.0),
                                                                   (1e7, 2.0, 1.0))
    assert equation.factors((1e37, 1, 1), (1, 1, 1)) == ((1e37, 1, 1), (1, 1, 1))
    assert backend.limited(3e38) == 1e37 and backend.limited(-3e38) == -1e37
    assert backend.limited((2e37, -2e37, 5.0)) == (1e37, -1e37, 5.0)


def test_shininess_zero_is_the_front_facing_gate():
    state, mat = _plain("DIRECTIONAL", direction=(0.0, 1.0, 1.0))
    mat.shininess = 0.0
    # n.l = cos 45 > 0: 0.25 + 0.5 cos 45 + 1 (x ** 0 = 1, no power)
    want = 0.25 + 0.5 * math.sqrt(0.5) + 1.0 + np.array([0.01, 0.02, 0.03])
    assert np.allclose(_at(state, mat, (0, 0, 0), (0, 0, 1)), want, atol=1e-15, rtol=0)
    # n.l = 0 exactly: no diffuse, and the gate is shut
    assert np.allclose(_at(state, mat, (0, 0, 0), (0, 1, -1)), 0.25 + np.array([0.01, 0.02, 0.03]),
                       atol=1e-15, rtol=0)


def test_a_zero_normal_is_lit_by_the_ambient_only():
    state, mat = _plain("DIRECTIONAL", direction=(0.0, 0.0, 1.0))
    assert np.allclose(_at(state, mat, (0, 0, 0), (0, 0, 0)), [0.26, 0.27, 0.28], atol=1e-15,
                       rtol=0)


def test_a_light_opposite_the_viewer_has_no_half_vector():
    # l = (0, 0, -1), the infinite viewer v = (0, 0, 1): h = normalize(0) = 0, n.h = 0, no
    # highlight although n.l = cos 45 > 0 (Blinn-Phong); Phong: r = 2 (n.l) n - l = (0, 1, 0)
    # with this n, v.r = 0: none either
    state, mat = _plain("DIRECTIONAL", direction=(0.0, 0.0, -1.0))
    s = math.sqrt(0.5)
    want = 0.25 + 0.5 * s + np.array([0.01, 0.02, 0.03])
    for model in ("BLINN_PHONG", "PHONG"):
        mat.specular_model = model
        assert np.allclose(_at(state, mat, (0, 0, 0), (0, s, -s)), want, atol=1e-15, rtol=0)


def test_a_point_light_opposite_the_local_viewer_has_no_half_vector():
    # the same in every path, with l and v fields (not folded): the bake's normalize of 0
    state, mat = _plain("POINT", position=(0.0, 0.0, -5.0))
    state.light_model.local_viewer = True
    s = math.sqrt(0.5)
    want = 0.25 + 0.5 * s + np.array([0.01, 0.02, 0.03])
    for model in ("BLINN_PHONG", "PHONG"):
        mat.specular_model = model
        assert np.allclose(_at(state, mat, (0, 0, 0), (0, s, -s)), want, atol=1e-15, rtol=0)
    mat.shininess = 500.0  # the sharp lobes' gates
    for model in ("BLINN_PHONG", "PHONG"):
        mat.specular_model = model
        assert np.allclose(_at(state, mat, (0, 0, 0), (0, s, -s)), want, atol=1e-15, rtol=0)


def test_cutoff_ninety_is_a_half_space_and_cos_cutoff_exact_there():
    assert equation.cos_cutoff(90.0) == 0.0
    assert equation.cos_cutoff(60.0) == pytest.approx(0.5, abs=1e-15, rel=0)
    assert equation.cos_cutoff(0.0) == 1.0
    state, mat = _plain("SPOT", position=(0.0, 0.0, 0.0), spot_direction=(0.0, 0.0, -1.0),
                        spot_cutoff=90.0)
    mat.diffuse, mat.specular = (0, 0, 0, 1), (0, 0, 0, 1)
    # a point level with the light (-l.s = 0 >= cos 90 = 0): inside, spot 0 ** 0 = 1
    assert np.allclose(_at(state, mat, (1, 0, 0), (0, 0, 1)), [0.26, 0.27, 0.28], atol=1e-15,
                       rtol=0)
    # just above it: outside, the light's ambient is gone
    assert np.allclose(_at(state, mat, (1, 0, 1e-9), (0, 0, 1), False), [0.01, 0.02, 0.03],
                       atol=1e-15, rtol=0)
    state.lights[0].spot_exponent = 2.0  # inside, level: 0 ** 2 = 0
    assert np.allclose(_at(state, mat, (1, 0, 0), (0, 0, 1)), [0.01, 0.02, 0.03], atol=1e-15,
                       rtol=0)
    state.lights[0].spot_exponent = 300.0  # the sharp form, on the axis: 1
    assert np.allclose(_at(state, mat, (0, 0, -2), (0, 0, 1)), [0.26, 0.27, 0.28], atol=1e-15,
                       rtol=0)
    # and off the axis by 60 degrees (inside the cone): 0.5 ** 300 = 4.9e-91, nothing
    assert np.allclose(_at(state, mat, (math.sqrt(3), 0, -1), (0, 0, 1)), [0.01, 0.02, 0.03],
                       atol=1e-15, rtol=0)


def test_the_folding_backend_by_hand():
    B = NumpyBackend(None, np.float64)
    assert B.power(0.0, 2.0) == 0.0 and B.power(0.0, 0.0) == 1.0 and B.power(2.0, 3.0) == 8.0
    assert B.power(1.0, 2.0) == 1.0 and B.power(0.5, 0.5) == math.sqrt(0.5)
    assert B.power(np.array([0.0, 4.0]), 0.5).tolist() == [0.0, 2.0]
    a = np.array([0.0, 0.0, 2.0])
    assert B.power(a, 1.0) is a  # x ** 1 is x
    assert B.power(np.array([0.0, 0.0, 2.0]), np.array([0.0, 2.0, 0.5])).tolist() == \
        [1.0, 0.0, 2.0 ** 0.5]
    assert B.normalize((0.0, 0.0, 0.0)) == (0.0, 0.0, 0.0)
    assert B.normalize((3.0, 0.0, 4.0)) == (0.6, 0.0, 0.8)
    assert B.normalize(np.array([[0.0, 0.0, 0.0], [0.0, 3.0, 4.0]])).tolist() == \
        [[0.0, 0.0, 0.0], [0.0, 0.6, 0.8]]
    assert B.cross((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)) == (-3.0, 6.0, -3.0)
    assert B.cross(np.array([[1.0, 2.0, 3.0]]), (4.0, 5.0, 6.0)).tolist() == [[-3.0, 6.0, -3.0]]
    assert B.dot((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)) == 32.0
    assert B.length((3.0, 4.0, 12.0)) == 13.0
    assert B.length(np.array([[3.0, 4.0, 12.0]])).tolist() == [13.0]
    assert B.mul_add(2.0, 3.0, 4.0) == 10.0
    assert B.mul_add(np.array([2.0]), 3.0, 4.0).tolist() == [10.0]
    assert B.mul_add(np.array([2.0]), 3.0, 0.0).tolist() == [6.0]
    assert B.mul_add(2.0, 3.0, np.array([4.0])).tolist() == [10.0]
    assert B.greater(2.0, 1.0) == 1.0 and B.greater(1.0, 1.0) == 0.0
    assert B.not_less(1.0, 1.0) == 1.0 and B.not_less(0.5, 1.0) == 0.0
    assert B.greater(np.array([1.0, 2.0]), 1.0).tolist() == [0.0, 1.0]
    assert B.not_less(np.array([1.0, 0.5]), 1.0).tolist() == [1.0, 0.0]
    assert B.clamp01((-1.0, 0.5, 2.0)) == (0.0, 0.5, 1.0)
    assert B.clamp01(np.array([-1.0, 0.5, 2.0])).tolist() == [0.0, 0.5, 1.0]
    assert B.maximum((1.0, -2.0, 3.0), 0.0) == (1.0, 0.0, 3.0)
    assert B.minimum((1.0, -2.0, 3.0), 0.0) == (0.0, -2.0, 0.0)
    assert B.minimum(np.array([1.0, -2.0]), 0.0).tolist() == [0.0, -2.0]
    assert B.neg((1.0, -2.0, 0.0)) == (-1.0, 2.0, -0.0) and B.neg(2.0) == -2.0
    assert B.neg(np.array([1.0])).tolist() == [-1.0]
    assert B.sub((1.0, 2.0, 3.0), 1.0) == (0.0, 1.0, 2.0)
    assert B.sub(np.array([1.0]), 1.0).tolist() == [0.0]
    assert B.div(1.0, 4.0) == 0.25 and B.div(np.array([1.0]), 4.0).tolist() == [0.25]
    assert B.exp(0.0) == 1.0 and B.exp(1000.0) == math.exp(700.0)
    assert B.exp(np.array([0.0])).tolist() == [1.0]
    assert B.scale((1.0, 2.0, 3.0), 2.0) == (2.0, 4.0, 6.0)
    x = np.array([[1.0, 2.0, 3.0]])
    assert B.add(x, 0.0) is x and B.add((0.0, 0.0, 0.0), x) is x and B.sub(x, 0.0) is x
    assert B.mul(1.0, x) is x and B.mul(x, 1.0) is x and B.scale(x, 1.0) is x
    assert B.mul(x, 2.0).tolist() == [[2.0, 4.0, 6.0]]
    assert B.scale(x, np.array([2.0])).tolist() == [[2.0, 4.0, 6.0]]
    assert B.group("g", lambda B, a, b: (a, b), 1, 2) == (1, 2)


def test_the_numpy_backend_sources():
    light = Light("L", "SPOT", position=(1.0, 2.0, 3.0), direction=(0.0, 2.0, 0.0),
                  spot_direction=(0.0, 0.0, -2.0), spot_cutoff=60.0)
    cam = Camera("C", ((1, 0, 0, 0), (0, 0, -1, 0), (0, 2, 0, 0), (0, 0, 0, 1)), (-1, 1, -1, 1))
    B = NumpyBackend(LightingState([light], [], LightModel(), cam), origin=(1.0, 1.0, 1.0))
    assert B.light_position(light) == (0.0, 1.0, 2.0)
    assert B.light_direction(light) == (0.0, 2.0, 0.0)
    assert B.spot_direction(light) == (0.0, 0.0, -1.0)
    assert B.spot_cos_cutoff(light) == pytest.approx(0.5, abs=1e-15, rel=0)
    assert B.eye_axis() == (0.0, -1.0, 0.0)
    assert NumpyBackend(LightingState()).eye_axis() == (0.0, 0.0, 1.0)


# --- the bounds that drop the clamps -------------------------------------------------------

def test_color_bounds_by_hand():
    sun = Light("S", "DIRECTIONAL", ambient=(0.1, 0.2, 0.3, 1), diffuse=(0.5, 0.5, 0.5, 1),
                specular=(1, 1, 1, 1))
    lamp = Light("P", "POINT", ambient=(0.0, 0.0, 0.0, 1), diffuse=(1, 1, 1, 1),
                 specular=(0, 0, 0, 1), constant_attenuation=0.5, linear_attenuation=1.0)
    mat = Material("M", emission=(0.1, 0, 0, 1), ambient=(1, 1, 1, 1), diffuse=(0.2, 0.2, 0.2, 1),
                   specular=(0.3, 0.3, 0.3, 1), shininess=5.0)
    state = LightingState([sun, lamp], [mat], LightModel(ambient=(0.1, 0.1, 0.1, 1)))
    b = equation.color_bounds(state, mat)
    # 0.1 + 0.1 (scene) + sun: 0.1 + 0.1 + 0.3 ; lamp: 2 * 0.2 (att <= 1 / 0.5)
    assert b.primary == pytest.approx((1.1, 1.1, 1.2), abs=1e-15, rel=0)
    assert b.secondary == (0.0, 0.0, 0.0) and b.nonnegative
    assert b.magnitude == pytest.approx(1.2, abs=1e-15, rel=0)
    state.light_model.color_control = "SEPARATE_SPECULAR_COLOR"
    b = equation.color_bounds(state, mat)
    assert b.primary == pytest.approx((0.8, 0.8, 0.9), abs=1e-15, rel=0)
    assert b.secondary == pytest.approx((0.3, 0.3, 0.3), abs=1e-15, rel=0)
    assert b.magnitude == pytest.approx(1.2, abs=1e-15, rel=0)
    # each channel its own: k_s I_s = (0.3, 0.2, 0.1) (1, 0.5, 0.25), the sun's alone
    sun.specular, mat.specular = (1.0, 0.5, 0.25, 1), (0.3, 0.2, 0.1, 1)
    assert equation.color_bounds(state, mat).secondary == pytest.approx((0.3, 0.1, 0.025),
                                                                        abs=1e-15, rel=0)
    sun.specular, mat.specular = (1, 1, 1, 1), (0.3, 0.3, 0.3, 1)
    sun.constant_attenuation = 4.0  # ignored by a directional light (w = 0): same bounds
    assert equation.color_bounds(state, mat).primary == pytest.approx((0.8, 0.8, 0.9), abs=1e-15,
                                                                      rel=0)
    lamp.diffuse = (-1, 1, 1, 1)
    b = equation.color_bounds(state, mat)
    assert not b.nonnegative and b.magnitude == pytest.approx(1.2, abs=1e-15, rel=0)
    lamp.constant_attenuation = 0.0  # no useful bound: 1 / ATTENUATION_FLOOR
    assert equation.color_bounds(state, mat).magnitude == pytest.approx(0.2e30, rel=1e-12)


@pytest.mark.parametrize("full, linked", [(False, False), (True, False), (False, True)])
def test_a_trees_lights_are_planned_once(monkeypatch, full, linked):
    """``lit_color`` plans the lights once for the shading and the bounds (every light, the
    plain tree): the same plans, made once; under light linking (``lights``) the shading
    plans its own lights and the bounds all of them; the full tree has no bounds."""
    state, mat = _plain()
    real, calls = equation.plan_material, []

    def counted(*args, **kwargs):
        calls.append(args)
        return real(*args, **kwargs)

    monkeypatch.setattr(equation, "plan_material", counted)
    B = NumpyBackend(state, np.float64)
    surface = equation.Surface(P=(0.0, 0.0, 0.0), n=(0.0, 0.0, 1.0), v=(0.0, 0.0, 1.0))
    got = equation.lit_color(B, state, mat, surface, full=full,
                             lights=list(state.lights) if linked else None)
    assert len(calls) == (2 if linked else 1), calls
    monkeypatch.setattr(equation, "plan_material", real)
    want = equation.lit_color(B, state, mat, surface, full=full)
    assert got == want


class Counting(NumpyBackend):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.clamps = self.limits = 0

    def _clamp01(self, a):
        self.clamps += 1
        return super()._clamp01(a)

    def _minimum(self, a, b):
        self.limits += 1
        return super()._minimum(a, b)


def _finish_calls(primary, secondary, clamp, bounds):
    B = Counting(None, np.float64)
    p = np.array([[0.5, 0.5, 0.5]])
    s = None if secondary is None else np.array([[0.25, 0.25, 0.25]])
    out = equation.finish(B, p, s, clamp, bounds)
    return B.clamps, B.limits, out


def test_finish_leaves_out_only_the_clamps_the_bounds_prove_idle():
    CB = equation.ColorBounds
    low = 1.0 - 2.0 ** -11  # below 1 by more than BOUND_ROOM
    edge = 1.0 - 2.0 ** -13  # within BOUND_ROOM of 1: the clamp stays
    assert _finish_calls(None, None, True, None)[:2] == (1, 0)
    assert _finish_calls(None, None, True, CB((low,) * 3, (0,) * 3, True, low))[:2] == (0, 0)
    assert _finish_calls(None, None, True, CB((edge,) * 3, (0,) * 3, True, edge))[:2] == (1, 0)
    at = 1.0 - 2.0 ** -12  # exactly at the room: proven
    assert _finish_calls(None, None, True, CB((at,) * 3, (0,) * 3, True, at))[:2] == (0, 0)
    assert _finish_calls(None, None, True, CB((low,) * 3, (0,) * 3, False, low))[:2] == (1, 0)
    assert _finish_calls(None, None, True, CB((0.1, 0.1, 1.5), (0,) * 3, True, 1.5))[:2] == (1, 0)
    # separate: each colour, then the sum (bounded by min(p, 1) + min(s, 1))
    assert _finish_calls(None, 1, True, None)[:2] == (3, 0)
    assert _finish_calls(None, 1, True, CB((0.5,) * 3, (0.25,) * 3, True, 0.75))[:2] == (0, 0)
    assert _finish_calls(None, 1, True, CB((0.5,) * 3, (0.6,) * 3, True, 1.1))[:2] == (1, 0)
    assert _finish_calls(None, 1, True, CB((2.0,) * 3, (0.25,) * 3, True, 2.25))[:2] == (2, 0)
    assert _finish_calls(None, 1, True, CB((0.5,) * 3, (2.0,) * 3, True, 2.5))[:2] == (2, 0)
    assert _finish_calls(None, 1, True, CB((0.25,) * 3, (1.5,) * 3, True, 1.75))[:2] == (2, 0)
    clamps, _, out = _finish_calls(None, 1, True, CB((0.5,) * 3, (0.25,) * 3, True, 0.75))
    assert out.tolist() == [[0.75, 0.75, 0.75]]
    # HDR: the limit, unless the magnitude is proven inside it
    assert _finish_calls(None, None, False, None)[:2] == (0, 1)
    assert _finish_calls(None, 1, False, CB((1e30,) * 3, (0,) * 3, True, 1e30))[:2] == (0, 0)
    assert _finish_calls(None, 1, False, CB((1e37,) * 3, (0,) * 3, True, 1e37))[:2] == (0, 1)
    at = 1e37 * (1.0 - 2.0 ** -12)
    assert _finish_calls(None, 1, False, CB((at,) * 3, (0,) * 3, True, at))[:2] == (0, 0)
    assert _finish_calls(None, 1, False, None)[2].tolist() == [[0.75, 0.75, 0.75]]


def test_a_matte_material_needs_no_clamp():
    sun = Light("S", "DIRECTIONAL", diffuse=(0.5, 0.5, 0.5, 1), specular=(0, 0, 0, 1))
    mat = Material("M", ambient=(0.2, 0.2, 0.2, 1), diffuse=(0.8, 0.8, 0.8, 1))
    state = LightingState([sun], [mat], LightModel(), random_camera(random.Random(1)))
    B = Counting(state, np.float64)
    P = np.zeros((4, 3))
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    out = equation.lit_color(B, state, mat, equation.Surface(P, n, None))
    assert B.clamps == 0
    assert np.allclose(out, 0.04 + 0.4, atol=1e-15, rtol=0)  # 0.2 * 0.2 + 0.8 * 0.5 * 1
    B = Counting(state, np.float64)
    equation.lit_color(B, state, mat, equation.Surface(P, n, None), full=True)
    assert B.clamps == 1  # "show every term" keeps the clamp


# --- plans and pruning ---------------------------------------------------------------------

def test_plan_light_by_hand():
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1), specular=(0, 0, 0, 1))
    spot = Light("S", "SPOT", ambient=(0.5, 0.5, 0.5, 1), specular=(1, 1, 1, 1),
                 spot_cutoff=30.0, constant_attenuation=2.0)
    p = equation.plan_light(spot, mat)
    assert (p.ambient, p.diffuse, p.specular, p.attenuated, p.cone) == \
        ((0.0, 0.0, 0.0), True, False, True, True)
    spot.spot_cutoff, spot.constant_attenuation = 180.0, 1.0
    p = equation.plan_light(spot, mat)
    assert (p.attenuated, p.cone) == (False, False)
    full = equation.plan_light(spot, mat, full=True)
    # every term, but no spot factor at cutoff 180 (OpenGL's spot_i = 1 there)
    assert (full.diffuse, full.specular, full.attenuated, full.cone) == (True, True, True, False)
    spot.diffuse = (0, 0, 0, 1)
    assert equation.plan_light(spot, mat) is None
    assert equation.plan_light(spot, mat, full=True) is not None
    mat.ambient = (0, 0.1, 0, 1)
    assert equation.plan_light(spot, mat).ambient == (0.0, 0.05, 0.0)
    sun = Light("D", "DIRECTIONAL", constant_attenuation=2.0)
    p = equation.plan_light(sun, mat, full=True)
    assert (p.attenuated, p.cone) == (False, False)


def test_light_flags_by_hand():
    assert not Light("P", "POINT").attenuated
    assert Light("P", "POINT", constant_attenuation=0.5).attenuated
    assert Light("P", "POINT", linear_attenuation=0.5).attenuated
    assert Light("P", "POINT", quadratic_attenuation=0.5).attenuated
    assert not Light("D", "DIRECTIONAL", quadratic_attenuation=0.5).attenuated
    assert Light("S", "SPOT", spot_cutoff=45.0).has_cone
    assert not Light("S", "SPOT").has_cone and not Light("P", "POINT", spot_cutoff=45.0).has_cone
    assert Light("P", "POINT").positional and not Light("D", "DIRECTIONAL").positional


# --- vertex_lighting's helpers ---------------------------------------------------------------

def test_view_vectors_and_origin_by_hand():
    state, _ = _plain()  # camera at (0, 0, 5)
    v = vl.view_vectors(state, np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 5.0], [3.0, 0.0, 1.0],
                                         [0.0, 0.0, 4.5]]))
    assert v.tolist() == [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-0.6, 0.0, 0.8], [0.0, 0.0, 1.0]]
    assert vl.origin_of(state, np.zeros((2, 3))).tolist() == [0.0, 0.0, 5.0]
    state.camera = None
    assert vl.origin_of(state, np.array([[0.0, 2.0, 4.0], [2.0, 0.0, 0.0]])).tolist() == \
        [1.0, 1.0, 2.0]
    assert vl.origin_of(state, np.zeros((0, 3))).tolist() == [0.0, 0.0, 0.0]


def test_combine_by_hand():
    front = np.array([[0.5, 0.5, 0.5], [0.25, 0.25, 0.25]])
    back = np.array([[0.125, 0.125, 0.125], [0.0, 0.0, 0.0]])
    spec = np.array([[0.75, 0.75, 0.75], [0.0, 0.0, 0.0]])
    bspec = np.array([[0.25, 0.0, 0.0], [0.5, 0.5, 0.5]])
    c = vl.PointColors(front, back, spec, bspec)
    bf = np.array([False, True])
    assert vl.combine(c, bf).tolist() == [[1.0, 1.0, 1.0], [0.5, 0.5, 0.5]]
    assert vl.combine(c, bf, clamp=False).tolist() == [[1.25, 1.25, 1.25], [0.5, 0.5, 0.5]]
    assert vl.combine(c).tolist() == [[1.0, 1.0, 1.0], [0.25, 0.25, 0.25]]
    c = vl.PointColors(front, back, -spec, bspec)  # HDR colours given, clamped when asked
    assert vl.combine(c, bf).tolist() == [[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]]
    assert vl.combine(vl.PointColors(front * 3, back), bf).tolist() == \
        [[1.5, 1.5, 1.5], [0.0, 0.0, 0.0]]  # one colour: stored clamped already, not again


def test_light_points_writes_into_the_callers_array_and_keeps_empty_input():
    state, mat = _plain("DIRECTIONAL", direction=(0.0, 0.0, 1.0))
    out = np.full((3, 3), -1.0, np.float32)
    P = np.zeros((3, 3), np.float32)
    n = np.tile(np.float32([0, 0, 1]), (3, 1))
    lit = vl.light_points(state, mat, P, n, front=out)
    assert lit.front is out
    # emission + 0.25 + 0.5 + n.h^10 (v = (0, 0, 1) = l): 1
    assert np.allclose(out, 1.75 + np.float32([0.01, 0.02, 0.03]), atol=1e-6, rtol=0)
    empty = vl.light_points(state, mat, np.zeros((0, 3)), np.zeros((0, 3)))
    assert empty.front.shape == (0, 3)


# --- mesh geometry by hand ---------------------------------------------------------------

# A unit square (z = 0, counter-clockwise, facing +Z) and a right triangle in the plane
# x = 1 facing +X: (1,0,0) (1,1,0) (1,0,4), legs 1 and 4, area 2.
SQUARE = mg.PolyMesh(
    np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [1, 0, 4]], float),
    np.array([0, 4]), np.array([4, 3]), np.array([0, 1, 2, 3, 1, 2, 4]))


def test_mesh_corners_normals_areas_centres_by_hand():
    assert SQUARE.corner_poly.tolist() == [0, 0, 0, 0, 1, 1, 1]
    assert SQUARE.next_corner().tolist() == [1, 2, 3, 0, 5, 6, 4]
    assert SQUARE.prev_corner().tolist() == [3, 0, 1, 2, 6, 4, 5]
    assert mg.newell_vectors(SQUARE).tolist() == [[0, 0, 2], [4, 0, 0]]
    assert mg.face_normals(SQUARE).tolist() == [[0, 0, 1], [1, 0, 0]]
    assert mg.face_areas(SQUARE).tolist() == [1.0, 2.0]
    assert np.allclose(mg.face_centers(SQUARE), [[0.5, 0.5, 0], [1, 1 / 3, 4 / 3]], atol=1e-15,
                       rtol=0)
    assert np.allclose(mg.corner_angles(SQUARE)[:4], math.pi / 2, atol=1e-15, rtol=0)
    # the triangle: right angle at (1,0,0), atan(4) at (1,1,0), atan(1/4) at (1,0,4)
    assert np.allclose(mg.corner_angles(SQUARE)[4:],
                       [math.pi / 2, math.atan(4), math.atan(0.25)], atol=1e-12, rtol=0)
    assert mg.last_corner(SQUARE).tolist() == [3, 6]


def test_degenerate_faces_give_zero_not_nan():
    mesh = mg.PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [5, 5, 5]], float),
                       np.array([0]), np.array([3]), np.array([0, 1, 2]))
    assert mg.face_normals(mesh).tolist() == [[0, 0, 0]]
    twice = mg.PolyMesh(mesh.positions, np.array([0]), np.array([3]), np.array([0, 0, 1]))
    angles = mg.corner_angles(twice)
    assert angles[0] == 0.0 and angles[1] == 0.0 and np.isfinite(angles).all()
    for method in ("AVERAGE", "AREA", "ANGLE"):
        out = mg.vertex_normals(mesh, method)
        assert out.tolist() == [[0, 0, 0]] * 4, method  # the unused vertex 3 too
    with pytest.raises(ValueError, match="unknown vertex normal method 'X'"):
        mg.vertex_normals(mesh, "X")


def test_vertex_normals_on_the_square_and_triangle():
    s = math.sqrt(0.5)
    # vertex 1 is shared: +Z (square: area 1, angle 90) and +X (triangle: area 2, angle 90)
    assert np.allclose(mg.vertex_normals(SQUARE, "AVERAGE")[1], [s, 0, s], atol=1e-15, rtol=0)
    assert np.allclose(mg.vertex_normals(SQUARE, "AREA")[1], _unit([2, 0, 1]), atol=1e-15, rtol=0)
    assert np.allclose(mg.vertex_normals(SQUARE, "ANGLE")[1], [s, 0, s], atol=1e-15, rtol=0)
    # vertex 2: the square's 90 degrees, the triangle's atan(4)
    want = _unit([math.atan(4), 0, math.pi / 2])
    assert np.allclose(mg.vertex_normals(SQUARE, "ANGLE")[2], want, atol=1e-12, rtol=0)


def test_transforms_and_flat_points_by_hand():
    M = np.array([[2, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]], float)
    assert mg.transform_points(M, np.array([[1.0, 1.0, 1.0]])).tolist() == [[3.0, 3.0, 4.0]]
    # the normal of the plane x + y = 0 under a stretch of x by 2: (1/2, 1, 0), unit
    got = mg.transform_normals(M, np.array([[s, s, 0.0] for s in [math.sqrt(0.5)]]))
    assert np.allclose(got, [_unit([0.5, 1, 0])], atol=1e-15, rtol=0)
    corner_normals = np.arange(21, dtype=float).reshape(7, 3)
    arrays = mg.MeshArrays("m", SQUARE, corner_normals * 2, np.zeros(2, int),
                           np.zeros((0, 3), int), np.zeros(0, int), np.eye(4))
    p, n = mg.flat_points(arrays, "CENTER", corner_normals)
    assert np.allclose(p, mg.face_centers(SQUARE), rtol=0,
                       atol=1e-12) and n.tolist() == [[0, 0, 1], [1, 0, 0]]
    p, n = mg.flat_points(arrays, "PROVOKING", corner_normals)
    assert p.tolist() == [[0, 1, 0], [1, 0, 4]] and n.tolist() == [[9, 10, 11], [18, 19, 20]]
    got = mg.corner_normals_by(arrays, "BLENDER")
    assert np.allclose(got[1], _unit([6, 8, 10]), atol=1e-15, rtol=0)
    got = mg.corner_normals_by(arrays, "AREA")
    assert np.allclose(got, mg.vertex_normals(SQUARE, "AREA")[SQUARE.corner_vert], rtol=0,
                       atol=1e-12)
    assert np.allclose(got[1], _unit([2, 0, 1]), atol=1e-15, rtol=0)


# --- the validator's messages ----------------------------------------------------------------

def _raises(obj, message):
    from classic_shading.addon.lighting import state as st

    check = {Light: st.validate_light, Material: st.validate_material,
             LightModel: st.validate_light_model, Camera: st.validate_camera}[type(obj)]
    with pytest.raises(StateError) as info:
        check(obj)
    assert str(info.value) == message
    return info.value


CAM = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))


@pytest.mark.parametrize("kw,message", [
    (dict(name=""), "<unnamed light>: name = '' must be a non-empty string"),
    (dict(type="AREA"), "L: type = 'AREA' is not one of DIRECTIONAL, POINT, SPOT"),
    (dict(ambient=(1, 1, 1)), "L: ambient = (1, 1, 1) has 3 components, not 4"),
    (dict(diffuse=(0, 0, 2e30, 1)), "L: diffuse[2] = 2e+30 is beyond +-1e+30"),
    (dict(specular=(0, 0, -2e30, 1)), "L: specular[2] = -2e+30 is beyond +-1e+30"),
    (dict(specular=5), "L: specular = 5 is not a list of 4 numbers"),
    (dict(position=(0, 0, float("nan"))), "L: position[2] = nan is not finite"),
    (dict(position=(0, "x", 0)), "L: position[1] = 'x' is not a number"),
    (dict(position=(0, [1], 0)), "L: position[1] = [1] is not a number"),
    (dict(position=(0, None, 0)), "L: position[1] = None is not a number"),
    (dict(position=(0, True, 0)), "L: position[1] = True is not a number"),
    (dict(position=(0, 2e18, 0)),
     "L: position[1] = 2e+18 is too far from the origin (more than 1e+18)"),
    (dict(position=(0, -2e18, 0)),
     "L: position[1] = -2e+18 is too far from the origin (more than 1e+18)"),
    (dict(direction=(0, 0, 0)), "L: direction = (0, 0, 0) is not a usable direction (zero length)"),
    (dict(direction=(0, 1)), "L: direction = (0, 1) has 2 components, not 3"),
    (dict(spot_direction=(0, "x", 1)), "L: spot_direction[1] = 'x' is not a number"),
    (dict(spot_direction=(0.0, 0.0, 0.0)),
     "L: spot_direction = (0.0, 0.0, 0.0) is not a usable direction (zero length)"),
    (dict(direction=(1.5e308, 1.5e308, 0)),  # its length overflows
     "L: direction = (1.5e+308, 1.5e+308, 0) is not a usable direction (zero length)"),
    (dict(constant_attenuation=-1e-9),
     "L: constant_attenuation = -1e-09 is negative (OpenGL requires >= 0)"),
    (dict(linear_attenuation=-1), "L: linear_attenuation = -1 is negative (OpenGL requires >= 0)"),
    (dict(quadratic_attenuation=-1),
     "L: quadratic_attenuation = -1 is negative (OpenGL requires >= 0)"),
    (dict(quadratic_attenuation=float("inf")), "L: quadratic_attenuation = inf is not finite"),
    (dict(spot_cutoff=90.5), "L: spot_cutoff = 90.5 is outside 0..90 and not 180"),
    (dict(spot_cutoff=-0.5), "L: spot_cutoff = -0.5 is outside 0..90 and not 180"),
    (dict(spot_cutoff=179.0), "L: spot_cutoff = 179.0 is outside 0..90 and not 180"),
    (dict(spot_cutoff="x"), "L: spot_cutoff = 'x' is not a number"),
    (dict(spot_exponent=-1e-9), "L: spot_exponent = -1e-09 is negative"),
    (dict(spot_exponent=float("nan")), "L: spot_exponent = nan is not finite"),
    (dict(fixed_to="object"), "L: fixed_to = 'object' is not 'world' or 'camera'"),
])
def test_the_light_validator_names_the_light_key_and_value(kw, message):
    e = _raises(Light(**{"name": "L", **kw}), message)
    key = message.split(": ", 1)[1].split(" = ")[0]
    assert e.owner == ("<unnamed light>" if kw.get("name") == "" else "L") and e.key == key


@pytest.mark.parametrize("kw", [
    dict(), dict(spot_cutoff=0.0), dict(spot_cutoff=90.0), dict(spot_cutoff=180.0),
    dict(spot_exponent=0.0), dict(constant_attenuation=0.0, linear_attenuation=0.0),
    dict(position=(1e18, -1e18, 0)), dict(diffuse=(1e30, -1e30, 0, 1)),
    dict(diffuse=(1.0000000150474662e+30, 0, 0, 1)), dict(direction=(0, 0, -1e-30)),
    dict(fixed_to="camera"), dict(type="DIRECTIONAL"), dict(type="SPOT"),
])
def test_the_light_validator_accepts_the_limits(kw):
    from classic_shading.addon.lighting import state as st

    st.validate_light(Light(**{"name": "L", **kw}))


@pytest.mark.parametrize("kw,message", [
    (dict(name=""), "<unnamed material>: name = '' must be a non-empty string"),
    (dict(name=None), "<unnamed material>: name = None must be a non-empty string"),
    (dict(emission=(0, 0, 0, float("inf"))), "M: emission[3] = inf is not finite"),
    (dict(ambient=(0, 0, 0)), "M: ambient = (0, 0, 0) has 3 components, not 4"),
    (dict(diffuse=(0, 3e30, 0, 1)), "M: diffuse[1] = 3e+30 is beyond +-1e+30"),
    (dict(specular=(3e30, 0, 0, 1)), "M: specular[0] = 3e+30 is beyond +-1e+30"),
    (dict(shininess=-1), "M: shininess = -1 is negative"),
    (dict(shininess=float("nan")), "M: shininess = nan is not finite"),
    (dict(specular_model="COOK"), "M: specular_model = 'COOK' is not PHONG or BLINN_PHONG"),
    (dict(mode="wire"), "M: mode = 'wire' is not one of FLAT, GOURAUD, PIXEL"),
    (dict(flat_rule="FIRST"), "M: flat_rule = 'FIRST' is not one of CENTER, PROVOKING"),
    (dict(vertex_normals="NONE"),
     "M: vertex_normals = 'NONE' is not one of BLENDER, AVERAGE, AREA, ANGLE"),
])
def test_the_material_validator_names_the_material_key_and_value(kw, message):
    _raises(Material(**{"name": "M", **kw}), message)


def test_the_material_validator_accepts_the_limits():
    from classic_shading.addon.lighting import state as st

    st.validate_material(Material("M", shininess=0.0, specular=(1e30, 0, 0, 1)))
    st.validate_material(Material("M", shininess=1e7, mode="FLAT", flat_rule="PROVOKING",
                                  vertex_normals="ANGLE", specular_model="PHONG"))


def test_the_light_model_and_camera_validators():
    _raises(LightModel(ambient=(0, 0, 0, 2e30)),
            "light model: ambient[3] = 2e+30 is beyond +-1e+30")
    _raises(LightModel(color_control="BOTH"), "light model: color_control = 'BOTH' is unknown")
    _raises(Camera("C", CAM[:3] + ((0, 0, 0),), (-1, 1, -1, 1)),
            "C: matrix_world[3] = (0, 0, 0) has 3 components, not 4")
    _raises(Camera("", CAM, (-1, 1, -1)), "<camera>: frame = (-1, 1, -1) has 3 components, not 4")
    _raises(Camera("C", CAM, (1, 1, -1, 1)), "C: frame = (1, 1, -1, 1) is empty")
    _raises(Camera("C", CAM, (-1, 1, 1, 1)), "C: frame = (-1, 1, 1, 1) is empty")
    _raises(Camera("C", CAM, (-1, 1, -1, 1), resolution=(0, 4)),
            "C: resolution = (0, 4) must be at least 1x1")
    _raises(Camera("C", CAM, (-1, 1, -1, 1), resolution=(4, 0)),
            "C: resolution = (4, 0) must be at least 1x1")
    from classic_shading.addon.lighting import state as st

    st.validate_camera(Camera("C", CAM, (-1, 1, -1, 1), resolution=(1, 1)))


def test_the_state_validator_checks_every_part_and_chains():
    good = LightingState([Light("A"), Light("B")], [Material("M")], LightModel(),
                         Camera("C", CAM, (-1, 1, -1, 1)))
    assert good.validate() is good
    assert good.material("M") is good.materials[0]
    with pytest.raises(KeyError, match="'N'"):
        good.material("N")
    for broken, message in [
        (LightingState([Light("A"), Light("A")]), "A: name = 'A' is used by two lights"),
        (LightingState([Light("A", spot_exponent=-1)]), "A: spot_exponent = -1 is negative"),
        (LightingState([], [Material("M", shininess=-1)]), "M: shininess = -1 is negative"),
        (LightingState(light_model=LightModel(color_control="X")),
         "light model: color_control = 'X' is unknown"),
        (LightingState(camera=Camera("C", CAM, (1, -1, -1, 1))),
         "C: frame = (1, -1, -1, 1) is empty"),
    ]:
        with pytest.raises(StateError) as info:
            broken.validate()
        assert str(info.value) == message
    e = StateError("o", "k", 3, "is bad")
    assert (e.owner, e.key, e.value, str(e)) == ("o", "k", 3, "o: k = 3 is bad")
    assert isinstance(e, ValueError)


# --- the named groups (the node backend reuses a group by its name) ------------------------

# The groups of the README's "Node groups", each with the term function it is made of.
GROUPS = {
    "Classic Ambient": "ambient_term", "Classic Diffuse": "diffuse_term",
    "Classic Phong Specular": "phong_specular",
    "Classic Blinn-Phong Specular": "blinn_phong_specular",
    "Classic Front Facing": "front_facing_gate", "Classic Directional Light": "directional_light",
    "Classic Point Light": "point_light", "Classic Spot Light": "spot_light",
    "Classic Light Vector": "light_vector", "Classic Attenuation": "attenuation",
    "Classic Spot Factor": "spot_factor",
    "Classic Sharp Blinn-Phong Specular": "sharp_blinn_phong_specular",
    "Classic Sharp Phong Specular": "sharp_phong_specular",
    "Classic Sharp Spot Factor": "sharp_spot_factor",
}


class Groups(NumpyBackend):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.used = set()

    def group(self, name, fn, *args):
        self.used.add((name, fn.__name__))
        return super().group(name, fn, *args)


def test_every_term_is_made_in_the_group_of_its_name(cases):
    used = set()
    for state, mat, P, n, bf, _want in cases:
        for full in (False, True):
            B = Groups(state, np.float64)
            surface = equation.Surface(P=P, n=n, v=_view(state, P), backfacing=bf.astype(float))
            equation.lit_color(B, state, mat, surface, full=full)
            used |= B.used
    assert used <= set(GROUPS.items()), used - set(GROUPS.items())
    # every group but the two that only the hand-wired "Classic Shading" uses
    names = {name for name, _ in used}
    assert names == set(GROUPS) - {"Classic Point Light", "Classic Spot Light"} \
        or names == set(GROUPS)


def test_light_contribution_the_classic_shading_group():
    """The hand-wired group: att spot (k_a I_a + diffuse + Blinn-Phong), against gl_spec."""
    rng = random.Random(4)
    for _ in range(30):
        state, mat = random_case(rng, max_lights=1)
        light = state.lights[0]
        mat.specular_model, mat.shininess = "BLINN_PHONG", rng.uniform(1, 100)
        state.light_model.color_control = "SINGLE_COLOR"
        P, n = points_for(state, mat, rng, count=10)
        B = Groups(state, np.float64)
        v = _view(state, P) if state.light_model.local_viewer else \
            np.broadcast_to(_unit(state.camera.axis_z), P.shape)
        plan = equation.plan_light(light, mat, full=True)
        l, att, spot = equation._light_geometry(B, plan, P)
        got = equation.light_contribution(
            B, n, l, v, att, spot, equation.rgb(mat.ambient), equation.rgb(light.ambient),
            equation.rgb(mat.diffuse), equation.rgb(light.diffuse), equation.rgb(mat.specular),
            equation.rgb(light.specular), mat.shininess)
        base = np.array(mat.emission[:3]) + np.array(mat.ambient[:3]) * np.array(
            state.light_model.ambient[:3])
        want = np.array([ref.parts(state, mat, p, q)[0] for p, q in zip(P, n)]) - base
        err = np.abs(np.broadcast_to(got, P.shape) - want).max()
        assert err <= tolerance(state, mat), (err, tolerance(state, mat))
        assert {name for name, _ in B.used} >= {"Classic Ambient", "Classic Diffuse",
                                                 "Classic Blinn-Phong Specular"}
        assert B.used <= set(GROUPS.items())


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("soa", [False, True])
def test_numpy_backend_keeps_its_dtype_and_zero_vectors(dtype, soa):
    B = NumpyBackend(None, dtype, soa=soa)
    # a vector whose squared length underflows to 0 is "no direction", like 0
    tiny = 1e-200 if dtype == np.float64 else 1e-30
    a = np.array([[0.0, 0.0, 0.0], [0.0, 3.0, 4.0], [tiny, 0.0, 0.0]], dtype)
    a = a.T.copy() if soa else a
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        u = B.normalize(a)
    want = np.array([[0.0, 0.0, 0.0], [0.0, 0.6, 0.8], [0.0, 0.0, 0.0]])
    assert u.dtype == dtype and np.allclose(u.T if soa else u, want, atol=1e-7, rtol=0)
    for x in (B.power(B.dot(a, a), 0.5), B.exp(B.dot(a, a) * -1), B.cross(a, a),
              B.greater(B.dot(a, a), 1.0), B.not_less(B.dot(a, a), 1.0),
              B.power(B.dot(a, a), B.dot(a, a))):
        assert np.asarray(x).dtype == dtype


# --- the bake's recorded program: its shape (block_backend.py's design) -------------------

def _program(lights, mat, lm=None):
    from classic_shading.addon.lighting.block_backend import Recorder

    state = LightingState(lights, [mat], lm or LightModel(), None)
    rec = Recorder(state, np.float32, origin=(0.0, 0.0, 0.0))
    P, n = rec.input(), rec.input()
    return rec.program(*equation.shade(rec, state, mat, equation.Surface(P, n, None)))


def _names(program):
    return [getattr(fn, "__name__", "?") for fn, _ in program.steps]


def test_a_diffuse_sum_is_one_row_operation_per_light_and_one_product():
    # Each sun's diffuse is n.l and max(., 0): two (N,) fields; the colours times the fields
    # stay a ColourSum until one einsum (combine) makes the RGB rows. A ColourSum holds 4
    # fields: the 5th makes it combine them into its base, and the constant (emission +
    # ambients) is added to that base at the end (one _add), or goes into the last combine.
    def sun(i):
        return Light(f"S{i}", "DIRECTIONAL", direction=(0, 0, 1), specular=(0, 0, 0, 1))
    mat = Material("M")
    assert _names(_program([sun(0)], mat)) == ["_dot", "_maximum", "combine"]
    assert _names(_program([sun(0), sun(1)], mat)) == ["_dot", "_maximum"] * 2 + ["combine"]
    assert _names(_program([sun(i) for i in range(4)], mat)) == \
        ["_dot", "_maximum"] * 4 + ["combine"]
    assert _names(_program([sun(i) for i in range(5)], mat)) == \
        ["_dot", "_maximum"] * 5 + ["combine", "_add"]
    assert _names(_program([sun(i) for i in range(6)], mat)) == \
        ["_dot", "_maximum"] * 5 + ["combine", "_dot", "_maximum", "combine"]
    # an attenuated point light: its light vector (4 steps: d, |d|, max, 1 / .), l = d / .,
    # the attenuation, and the whole term scaled by it as fields, not as rows
    # (k_c + d (k_l + d k_q): two multiply-adds, floored, inverted), n.l, max, the diffuse
    # field times the attenuation (one product of fields), one combine
    point = Light("P", "POINT", position=(0, 0, 2), specular=(0, 0, 0, 1),
                  constant_attenuation=1.0, linear_attenuation=0.5, quadratic_attenuation=0.25)
    names = _names(_program([point], mat))
    assert names == ["_sub", "_length", "_maximum", "_div", "_scale", "_mul_add", "_mul_add",
                     "_maximum", "_div", "_dot", "_maximum", "_mul", "combine"], names


def test_the_program_drops_each_value_after_its_last_use(cases):
    """Program.free: every value made or given is dropped at the step that last reads it,
    except the outputs; none earlier, none twice."""
    from classic_shading.addon.lighting.block_backend import Recorder, Sym

    for state, mat, *_ in cases[:40]:
        rec = Recorder(state, np.float32, origin=(0.0, 0.0, 0.0))
        inputs = [rec.input(), rec.input(), rec.input()]
        program = rec.program(*equation.shade(rec, state, mat, equation.Surface(*inputs)))
        last = {}
        for i, (_, args) in enumerate(program.steps):
            for a in args:
                if isinstance(a, Sym):
                    last[a.index] = i
        outputs = {o.index for o in program.outputs if isinstance(o, Sym)}
        freed = {}
        for i, indices in enumerate(program.free):
            for index in indices:
                assert index not in freed
                freed[index] = i
        assert freed == {k: v for k, v in last.items() if k not in outputs}



def test_newell_is_the_cross_product_for_any_triangle_and_twice_the_area_for_any_polygon():
    rng = np.random.default_rng(5)
    tri = rng.normal(size=(20, 3, 3))
    mesh = mg.PolyMesh(tri.reshape(-1, 3), np.arange(0, 60, 3), np.full(20, 3), np.arange(60))
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert np.allclose(mg.newell_vectors(mesh), cross, atol=1e-12, rtol=0)
    assert np.allclose(mg.face_areas(mesh), 0.5 * np.linalg.norm(cross, axis=1), atol=1e-12, rtol=0)
    assert np.allclose(mg.face_normals(mesh), cross / np.linalg.norm(cross, axis=1)[:, None],
                       atol=1e-12, rtol=0)
    assert np.allclose(mg.face_centers(mesh), tri.mean(axis=1), atol=1e-15, rtol=0)
    # a planar pentagon in a turned plane: Newell = 2 area n (area by the shoelace formula)
    R = _rotation(random.Random(2))
    xy = np.array([[0, 0], [3, 0], [4, 2], [1, 3], [-1, 1]], float)
    area = 0.5 * sum(xy[i, 0] * xy[(i + 1) % 5, 1] - xy[(i + 1) % 5, 0] * xy[i, 1]
                     for i in range(5))
    pts = np.c_[xy, np.zeros(5)] @ R.T + [1.0, -2.0, 0.5]
    pent = mg.PolyMesh(pts, np.array([0]), np.array([5]), np.arange(5))
    assert np.allclose(mg.newell_vectors(pent), [2 * area * R[:, 2]], atol=1e-12, rtol=0)


def test_corner_angles_stay_finite_where_rounding_leaves_the_cosine_range():
    # three collinear points: the unit edge vectors' dot product rounds beyond -1 at the
    # middle one and beyond +1 at a spike (found by search): pi and 0, not NaN
    straight = [[3.0149989463350653, 1.3195764964918137, -0.3018356951288538],
                [1.801634869866125, 1.31510376473437, 0.357380410658956],
                [0.9250973338773406, 1.3118726510481813, 0.8335999331067676]]
    spike = [[-0.7546057912599311, 1.689107452443673, -0.2873877078086663],
             [0.38392128684183535, 1.3761400902558891, -0.8192495222280098],
             [2.329570633250838, 0.8413045510755172, -1.7281577173060065]]
    for pts, corner, want in ((straight, 1, math.pi), (spike, 0, 0.0)):
        mesh = mg.PolyMesh(np.array(pts), np.array([0]), np.array([3]), np.arange(3))
        angles = mg.corner_angles(mesh)
        assert np.isfinite(angles).all() and angles[corner] == pytest.approx(want, abs=1e-7, rel=0)


def test_geometry_is_float64_whatever_the_input():
    # Blender hands float32 arrays; the reference geometry is float64
    p32 = SQUARE.positions.astype(np.float32)
    mesh32 = mg.PolyMesh(p32, SQUARE.loop_start, SQUARE.loop_total, SQUARE.corner_vert)
    for method in ("AVERAGE", "AREA", "ANGLE"):
        got = mg.vertex_normals(mesh32, method)
        assert got.dtype == np.float64
        assert np.allclose(got, mg.vertex_normals(SQUARE, method), atol=1e-7, rtol=0)
    n32 = np.array([[0.0, 0.6, 0.8]] * 7, np.float32) * np.float32(3.3)
    arrays = mg.MeshArrays("m", SQUARE, n32, np.zeros(2, int), np.zeros((0, 3), int),
                           np.zeros(0, int), np.eye(4))
    got = mg.corner_normals_by(arrays, "BLENDER")
    assert got.dtype == np.float64
    assert np.abs(np.linalg.norm(got, axis=1) - 1.0).max() < 1e-15
    M32 = np.eye(4, dtype=np.float32) * np.float32(3.0)
    M32[3, 3] = 1
    q = mg.transform_points(M32, np.float32([[0.1, 0.2, 0.3]]))
    assert q.dtype == np.float64
    assert mg.transform_normals(M32, np.float32([[0.0, 0.0, 2.0]])).dtype == np.float64


def test_a_polygon_of_one_corner_has_its_vertex_as_centre():
    mesh = mg.PolyMesh(np.array([[1.0, 2.0, 3.0]]), np.array([0]), np.array([1]), np.array([0]))
    assert mg.face_centers(mesh).tolist() == [[1.0, 2.0, 3.0]]


def test_the_recorder_records_every_operation_the_backend_has():
    """Each operation recorded and replayed equals the numpy backend's own, by components:
    also those the bake's shade() never asks for (the clamps, minimum, negation)."""
    from classic_shading.addon.lighting.block_backend import Recorder

    rng = np.random.default_rng(3)
    a = rng.normal(size=(3, 9))
    b = rng.normal(size=(3, 9))
    f = rng.normal(size=9)
    g = rng.uniform(0.1, 2, size=9)
    B = NumpyBackend(None, np.float64, soa=True)
    ops = [
        ("clamp01", (a,)), ("clamp01", (f,)), ("minimum", (a, b)), ("minimum", (f, 0.5)),
        ("maximum", (a, b)), ("neg", (a,)), ("neg", (f,)), ("exp", (f,)), ("cross", (a, b)),
        ("normalize", (a,)), ("length", (a,)), ("dot", (a, b)), ("power", (g, 2.5)),
        ("power", (g, f)), ("greater", (f, 0.0)), ("not_less", (f, 0.0)), ("div", (f, g)),
        ("sub", (a, b)), ("mul", (f, g)), ("add", (a, b)), ("mul_add", (f, g, f)),
        ("scale", (a, f)),
    ]
    for name, args in ops:
        rec = Recorder(None, np.float64, origin=(0.0, 0.0, 0.0))
        syms = [rec.input(rows=np.ndim(x) == 2) if isinstance(x, np.ndarray) else x
                for x in args]
        out = getattr(rec, name)(*syms)
        got = rec.program(out).run(*[x for x in args if isinstance(x, np.ndarray)])[0]
        want = getattr(B, name)(*args)
        assert np.allclose(got, want, atol=1e-15, equal_nan=False, rtol=0), name


def test_color_sums_of_random_expressions():
    """The recorder's ColourSum algebra (constants, colours times fields, bases once more than
    FIELDS fields were combined) against the same expression in plain numpy, by components:
    sums of sums, constants on either side, scaling by numbers and by fields, and a sum read
    by an ordinary operation (a clamp)."""
    from classic_shading.addon.lighting.block_backend import Recorder

    rng = random.Random(8)
    data = [np.random.default_rng(i).uniform(0.5, 1.5, 7) for i in range(6)]
    for trial in range(300):
        rec = Recorder(None, np.float64, origin=(0.0, 0.0, 0.0))
        fields = [rec.input(rows=False) for _ in data]

        def color():
            return tuple(rng.uniform(-1, 1) for _ in range(3))

        def term(depth, rec=rec, fields=fields):  # bound: a trial's own
            kind = rng.random()
            if depth > 3 or kind < 0.3:  # a sum of 1..8 colours times fields (past 4: a base)
                c, i = color(), rng.randrange(len(data))
                x, xv = rec.scale(c, fields[i]), np.array(c)[:, None] * data[i]
                for _ in range(rng.choice([0, 0, 3, 4, 5, 7])):
                    c, i = color(), rng.randrange(len(data))
                    x, xv = rec.add(x, rec.scale(c, fields[i])), xv + np.array(c)[:, None] * data[i]
                return x, xv
            if kind < 0.4:
                c = color()
                return c, np.array(c)[:, None] * np.ones(7)
            if kind < 0.7:
                (x, xv), (y, yv) = term(depth + 1), term(depth + 1)
                return rec.add(x, y), xv + yv
            if kind < 0.8:
                x, xv = term(depth + 1)
                s = rng.uniform(-2, 2)
                return rec.scale(x, s), xv * s
            x, xv = term(depth + 1)
            i = rng.randrange(len(data))
            return rec.scale(x, fields[i]), xv * data[i]

        value, want = term(0)
        if rng.random() < 0.3:
            value, want = rec.clamp01(value), np.clip(want, 0, 1)
        got = rec.program(value).run(*data)[0]
        got = np.broadcast_to(np.asarray(got).reshape(3, -1), (3, 7))
        assert np.allclose(got, want, atol=1e-12, rtol=0), trial


def test_a_float32_program_computes_in_float32_throughout(cases):
    """Every step of the bake's program makes float32 (a float64 constant would turn the
    rest of the program to float64: twice the memory per point, half the speed)."""
    from classic_shading.addon.lighting.block_backend import Recorder

    for state, mat, P, n, *_ in cases[:30]:
        rec = Recorder(state, np.float32, origin=tuple(state.camera.location))
        inputs = [rec.input(), rec.input(), rec.input()]
        program = rec.program(*equation.shade(rec, state, mat, equation.Surface(*inputs)))
        seen = []

        def checked(fn, seen=seen):
            def run(*operands):
                out = fn(*operands)
                seen.append(np.asarray(out).dtype)
                return out
            return run
        program.steps = [(checked(fn), args) for fn, args in program.steps]
        for _fn, args in program.steps:
            for a in args:
                assert not isinstance(a, np.ndarray) or a.dtype == np.float32
                assert not isinstance(a, np.generic) or a.dtype == np.float32
        rel = (P - np.asarray(state.camera.location)).T.astype(np.float32)
        v = _view(state, P).T.astype(np.float32)
        outs = program.run(rel.copy(), n.T.astype(np.float32), v.copy())
        assert set(seen) <= {np.dtype(np.float32)}, set(seen)
        for o in outs:
            assert o is None or isinstance(o, tuple) or o.dtype == np.float32


def test_the_recorder_takes_inputs_only_before_the_first_step():
    from classic_shading.addon.lighting.block_backend import Recorder

    rec = Recorder(None, np.float32, origin=(0.0, 0.0, 0.0))
    a = rec.input()
    assert a.rows is True and rec.input(rows=False).rows is False
    rec.dot(a, a)
    with pytest.raises(AssertionError, match="^inputs come before the first step$"):
        rec.input()


def test_constants_fold_in_float64_whatever_the_backends_dtype(cases):
    """A point given as constants folds to the same tuple of Python floats in a float32
    backend as in a float64 one (equation.py: constants are folded in float64)."""
    for state, mat, P, n, bf, _want in cases[:40]:
        for i in range(0, len(P), 9):
            v = tuple(float(x) for x in _view(state, P[i:i + 1])[0])
            surface = equation.Surface(P=tuple(map(float, P[i])), n=tuple(map(float, n[i])),
                                       v=v, backfacing=float(bf[i]))
            got32 = equation.lit_color(NumpyBackend(state, np.float32), state, mat, surface)
            got64 = equation.lit_color(NumpyBackend(state, np.float64), state, mat, surface)
            assert got32 == got64 and all(type(c) is float for c in got32)


def test_folding_mixes_numbers_and_vectors():
    B = NumpyBackend(None, np.float32)
    assert B.mul(2.0, (1.0, 2.0, 3.0)) == (2.0, 4.0, 6.0)
    assert B.add(1.0, (1.0, 2.0, 3.0)) == (2.0, 3.0, 4.0)
    assert B.sub((1.0, 2.0, 3.0), 1.0) == (0.0, 1.0, 2.0)
    assert B.maximum(0.5, (0.0, 1.0, 2.0)) == (0.5, 1.0, 2.0)
    x = np.zeros((2, 3), np.float32)
    assert B.add(x, (1.0, 2.0, 3.0)).dtype == np.float32
    assert B.mul(x[:, 0], 3.0).dtype == np.float32
    A = NumpyBackend(None, np.float64)
    # an array exponent (no backend of the equation makes one, but the backend takes it)
    got = A.power(np.array([1.0, 0.0, 0.0, 4.0]), np.array([2.0, 0.5, 0.0, 0.5]))
    assert got.tolist() == [1.0, 0.0, 1.0, 2.0]


def test_the_bake_through_a_matrix_without_a_camera_far_from_the_origin():
    # No camera: the origin is the first point brought to world space; a mesh 1e6 away keeps
    # float32's digits near itself (an origin elsewhere would round positions to 0.06)
    light = Light("P", "POINT", position=(1e6 + 1.0, 2.0, 3.0), specular=(0, 0, 0, 1),
                  linear_attenuation=0.5)
    mat = Material("M", ambient=(0.2, 0.2, 0.2, 1), diffuse=(0.8, 0.6, 0.4, 1))
    state = LightingState([light], [mat], LightModel(), None).validate()
    M = np.array([[0.0, -1.0, 0.0, 1e6], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0],
                  [0.0, 0.0, 0.0, 1.0]])
    rng = np.random.default_rng(9)
    P = rng.uniform(-1, 1, (50, 3))
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    n[7] = 0.0  # no normal: the ambient only, not NaN
    world_P = P @ M[:3, :3].T + M[:3, 3]
    world_n = n @ np.linalg.inv(M[:3, :3])
    # the reference needs an eye, which no term here uses (no specular)
    seen = LightingState(state.lights, [mat], state.light_model, Camera("C", CAM, (-1, 1, -1, 1)))
    want = np.array([ref.color(seen, mat, p, q) if np.any(q) else [0.0] * 3
                     for p, q in zip(world_P, world_n)])
    want[7] = 0.2 * 0.2  # the scene's ambient only (the light's ambient is 0)
    got = vl.light_points(state, mat, P.astype(np.float32), n.astype(np.float32),
                          matrix=M).front
    assert np.abs(got - want).max() < 1e-5
    # and given in world space: the origin is the points' centre
    got = vl.light_points(state, mat, world_P, world_n.astype(np.float32)).front
    assert np.abs(got - want).max() < 1e-5


def test_a_single_channel_term_is_not_pruned():
    # a red light on a white material: the products (x, 0, 0) are not zero
    mat = Material("M", emission=(0, 0, 0, 1), ambient=(1, 1, 1, 1), diffuse=(1, 1, 1, 1),
                   specular=(0, 0, 0, 1))
    for kw, want in ((dict(diffuse=(0.5, 0, 0, 1), ambient=(0, 0, 0, 1)), [0.5, 0.0, 0.0]),
                     (dict(diffuse=(0, 0, 0, 1), ambient=(0.25, 0, 0, 1)), [0.25, 0.0, 0.0]),
                     (dict(diffuse=(0, 0.5, 0, 1), ambient=(0, 0, 0, 1)), [0.0, 0.5, 0.0])):
        sun = Light("S", "DIRECTIONAL", direction=(0, 0, 1), specular=(0, 0, 0, 1), **kw)
        cam = Camera("C", ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 5), (0, 0, 0, 1)),
                     (-1, 1, -1, 1))
        state = LightingState([sun], [mat], LightModel(ambient=(0, 0, 0, 1)), cam)
        assert equation.plan_light(sun, mat) is not None
        assert np.allclose(_at(state, mat, (0, 0, 0), (0, 0, 1)), want, atol=1e-15, rtol=0)
    assert equation.is_zero((0.0, 0.0, 0.0)) and not equation.is_zero((1e-300, 0.0, 0.0))
    assert not equation.is_zero((0.0, 1.0, 0.0)) and not equation.is_zero((0.0, 0.0, 1.0))


def test_factors_keep_the_coefficients_up_to_the_limit_itself():
    assert equation.factors((1e37, 1.0, 1.0), (1.0, 2.0, 1.0)) == ((1e37, 1.0, 1.0),
                                                                   (1.0, 2.0, 1.0))


class Plans(NumpyBackend):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.plans, self.groups = [], []

    def begin_light(self, plan):
        self.plans.append(plan)

    def group(self, name, fn, *args):
        self.groups.append(name)
        return super().group(name, fn, *args)


def test_every_term_keeps_every_light_and_its_groups():
    dark = Light("Dark", "POINT", ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    sun = Light("Sun", "DIRECTIONAL", direction=(0, 0, 1))
    mat = Material("M", specular=(0.5, 0.5, 0.5, 1), shininess=8.0)
    state = LightingState([dark, sun], [mat], LightModel(), Camera("C", CAM, (-1, 1, -1, 1)))
    P, n = np.zeros((2, 3)), np.tile([0.0, 0.0, 1.0], (2, 1))
    B = Plans(state, np.float64)
    equation.shade(B, state, mat, equation.Surface(P, n, None), full=True)
    assert [p.light.name for p in B.plans] == ["Dark", "Sun"]
    assert all(p.diffuse and p.specular and p is not None for p in B.plans)
    assert B.groups.count("Classic Ambient") == 3  # the scene's and each light's
    B = Plans(state, np.float64)
    equation.shade(B, state, mat, equation.Surface(P, n, None))
    assert [p.light.name for p in B.plans] == ["Sun"] and "Classic Ambient" not in B.groups


# What the bake returns and what it computes in (mutation_equivalent.json once excused these
# as memory or speed only: an uninitialised back specular array handed to bake.py, and a
# float64 bake where float32 was asked).
LIGHT_MODELS = [(two, sep) for two in (False, True) for sep in (False, True)]


def _bake_inputs(rng, n=40):
    P = np.array([[rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)]
                  for _ in range(n)])
    normals = np.array([_unit([rng.gauss(0, 1) for _ in range(3)]) for _ in range(n)])
    return P, normals


@pytest.mark.parametrize("two_side, separate", LIGHT_MODELS)
def test_the_bake_returns_only_the_colors_its_light_model_makes(two_side, separate):
    """back under two-sided lighting, specular under SEPARATE_SPECULAR_COLOR, back_specular
    under both, each None otherwise; those returned are the float64 evaluation's (rounded to
    float32: 2e-5 relative, the file's float32 tolerance), not memory left as it was."""
    state, mat = _plain()
    state.light_model.two_side = two_side
    state.light_model.color_control = "SEPARATE_SPECULAR_COLOR" if separate else "SINGLE_COLOR"
    state.validate()
    P, n = _bake_inputs(random.Random(7))
    got = vl.light_points(state, mat, P, n)
    want = {"front": vl.evaluate(NumpyBackend(state, np.float64), state, mat, P, n,
                                 _view(state, P), False)}
    want["front"], want["specular"] = want["front"]
    if two_side:
        want["back"], want["back_specular"] = vl.evaluate(
            NumpyBackend(state, np.float64), state, mat, P, -n, _view(state, P), False)
    expected = {"front": True, "back": two_side, "specular": separate,
                "back_specular": two_side and separate}
    for name, present in expected.items():
        value = getattr(got, name)
        if not present:
            assert value is None, name
            continue
        assert value.dtype == np.float32 and value.shape == (len(P), 3), name
        w = np.broadcast_to(want[name], value.shape)
        assert np.abs(value - w).max() <= 2e-5 * max(1.0, np.abs(w).max()), name


@pytest.mark.parametrize("matrix", [False, True])
@pytest.mark.parametrize("local_viewer, two_side, colored",
                         [(False, False, False), (True, True, False), (True, False, True)])
def test_the_bake_lights_in_float32_on_every_path(monkeypatch, matrix, local_viewer, two_side,
                                                  colored):
    """Every array the bake's program is given and every step it makes is float32 where
    float32 is asked (world or object space, the local viewer's v, the vertex colours, the
    back side): float64 there is twice the memory per point and half the speed."""
    from classic_shading.addon.lighting import block_backend
    from classic_shading.addon.lighting.state import ColorMaterial

    state, mat = _plain()
    state.light_model.local_viewer, state.light_model.two_side = local_viewer, two_side
    color = None
    rng = random.Random(11)
    P, n = _bake_inputs(rng)
    if colored:
        mat.color_material = ColorMaterial("Col", "DIFFUSE")
        color = np.array([[rng.random(), rng.random(), rng.random()] for _ in P])
    state.validate()
    M = None
    if matrix:
        M = np.eye(4)
        M[:3, :3], M[:3, 3] = 2.0 * _rotation(rng), (0.5, -1.0, 0.25)
    seen = []
    original = block_backend.Program.run

    def run(self, *inputs):
        seen.extend(("input", np.asarray(a).dtype) for a in inputs)
        steps = self.steps

        def checked(fn):
            def step(*args):
                out = fn(*args)
                seen.append(("step", np.asarray(out).dtype))
                return out
            return step
        self.steps = [(checked(fn), args) for fn, args in steps]
        try:
            return original(self, *inputs)
        finally:
            self.steps = steps
    monkeypatch.setattr(block_backend.Program, "run", run)
    got = vl.light_points(state, mat, P, n, matrix=M, color=color)
    assert got.front.dtype == np.float32
    assert len(seen) > 6 and {d for _, d in seen} == {np.dtype(np.float32)}, sorted(set(seen))


def test_the_recorders_dot_products_are_one_step_per_unordered_pair():
    """The recorder caches a dot product by its pair of operands in either order: the same
    pair (a, b) or (b, a) is one step, two different pairs are two (a key that drops an
    operand would hand one pair's product to another: a wrong colour)."""
    from classic_shading.addon.lighting.block_backend import Recorder

    rec = Recorder(None, np.float32, origin=(0.0, 0.0, 0.0))
    xs = [rec.input() for _ in range(4)]
    got = {(i, j): rec.dot(xs[i], xs[j]).index for i in range(4) for j in range(4) if i != j}
    for (i, j), index in got.items():
        assert index == got[j, i], (i, j)
    assert len(set(got.values())) == 6 and len(rec.steps) == 6
    # and each step multiplies the pair it was asked for
    data = [np.arange(3 * k, 3 * k + 6, dtype=np.float32).reshape(3, 2) for k in range(4)]
    out = rec.program(*[rec.dot(xs[i], xs[j]) for i in range(4) for j in range(i + 1, 4)])
    values = out.run(*data)
    pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
    for (i, j), value in zip(pairs, values):
        assert np.array_equal(value, (data[i] * data[j]).sum(axis=0)), (i, j)


def test_linear_fog_with_start_and_end_per_fragment():
    """fog_linear's general form, where start and end are not constants (the trees' driven
    fog): f = (end - c) / (end - start), clamped, against the formula by hand."""
    B = NumpyBackend(None, np.float64)
    c = np.array([0.0, 2.0, 5.0, 9.0, 12.0])
    start, end = np.full(5, 2.0), np.array([10.0, 10.0, 6.0, 10.0, 10.0])
    want = np.clip((end - c) / (end - start), 0, 1)  # 1, 1, 0.25, 0.125, 0
    assert want.tolist() == [1.0, 1.0, 0.25, 0.125, 0.0]
    assert equation.fog_linear(B, c, start, end).tolist() == want.tolist()
    assert equation.fog_linear(B, c, 2.0, 10.0).tolist() == [1.0, 1.0, 0.625, 0.125, 0.0]


def test_near_texel_boundary_by_filter_axis_and_margin():
    """NEAREST's boundaries are at integer texel coordinates, LINEAR's kinks at texel
    centres (u w - 1/2 integer), on each axis; strictly within the margin."""
    from classic_shading.addon.lighting import texturing
    from classic_shading.addon.lighting.state import Texture

    tex = Texture("T", texels=np.zeros((2, 4, 4)), filter="NEAREST")
    # u w, v h: (1, 0.5) on a u boundary; (1.5, 1) on a v boundary; (1.5, 0.5) a centre;
    # (1.25, 0.5) exactly the margin 0.25 from a boundary: not within it
    uv = [(1 / 4, 0.5 / 2), (1.5 / 4, 1 / 2), (1.5 / 4, 0.5 / 2), (1.25 / 4, 0.5 / 2),
          (1.5 / 4, 0.75 / 2)]
    near = texturing.near_texel_boundary(tex, uv, margin=0.25)
    assert near.tolist() == [True, True, False, False, False]
    tex.filter = "LINEAR"  # the centres are the kinks now: (1.5, 1) on a u kink, (1, 1.5)
    # on a v kink, (1, 1) between them, (1.75, 1) and (1, 1.25) the margin from a kink
    uv = [(1.5 / 4, 1 / 2), (1 / 4, 1.5 / 2), (1 / 4, 1 / 2), (1.75 / 4, 1 / 2),
          (1 / 4, 1.25 / 2)]
    near = texturing.near_texel_boundary(tex, uv, margin=0.25)
    assert near.tolist() == [True, True, False, False, False]


def test_an_rgb_texture_has_alpha_one_whatever_its_texels_say():
    from classic_shading.addon.lighting import texturing
    from classic_shading.addon.lighting.state import Texture

    texels = np.full((2, 2, 4), 0.3)
    for fmt, alpha in (("RGB", 1.0), ("RGBA", 0.3)):
        tex = Texture("T", texels=texels, format=fmt, filter="NEAREST")
        color, a = texturing.texel_of(tex, [(0.25, 0.25), (0.75, 0.75)])
        assert color.tolist() == [[0.3] * 3] * 2 and a.tolist() == [alpha, alpha]
    with pytest.raises(ValueError, match="texture 'Checker' has no texels"):
        texturing.texel_of(Texture("Checker"), [(0.5, 0.5)])


def test_flat_face_values_are_means_in_float64():
    """A flat polygon's colour-material value (CENTER) is its corners' mean in float64,
    whatever the corners' dtype: float32 corners of 0.1 average to float64's 0.1f."""
    poly = mg.PolyMesh(positions=np.zeros((5, 3)), loop_start=np.array([0, 4]),
                       loop_total=np.array([4, 3]), corner_vert=np.array([0, 1, 2, 3, 1, 4, 2]))
    arrays = mg.MeshArrays("M", poly, np.zeros((7, 3)), np.zeros(2, np.int64),
                           np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.eye(4))
    corner = np.full((7, 3), np.float32(0.1), np.float32)
    got = mg.face_values(arrays, "CENTER", corner)
    assert got.dtype == np.float64 and (got == float(np.float32(0.1))).all()


def test_evaluate_takes_the_vertex_colors_and_the_lights_it_is_given():
    """evaluate (the straight-through float64 path) lights with the colours and only the
    lights given, as the bake does (light_points, by blocks)."""
    from classic_shading.addon.lighting.state import ColorMaterial

    state, mat = _plain()
    state.lights.append(Light("Sun", "DIRECTIONAL", direction=(0.0, 0.0, 1.0),
                              diffuse=(0.3, 0.2, 0.1, 1)))
    mat.color_material = ColorMaterial("Col", "DIFFUSE")
    state.validate()
    P, n = _bake_inputs(random.Random(5), 12)
    color = np.array([[0.2 + 0.05 * i, 0.5, 0.9 - 0.05 * i] for i in range(12)])
    for lights in (None, state.lights[1:]):
        got, _ = vl.evaluate(NumpyBackend(state, np.float64), state, mat, P, n,
                             _view(state, P), False, color=color, lights=lights)
        bake = vl.light_points(state, mat, P, n, dtype=np.float64, color=color,
                               lights=lights).front
        assert np.abs(got - bake).max() <= 1e-12, lights
    plain, _ = vl.evaluate(NumpyBackend(state, np.float64), state, mat, P, n, _view(state, P),
                           False, color=color)
    assert np.abs(plain - got).max() > 0.01  # the point light's share is gone


def test_face_normals_are_unit_vectors_or_zero_even_where_the_length_underflows():
    """_safe_unit's promise: a unit vector, or 0 where the length is 0. A triangle 1e-85
    across has a Newell vector of 1e-170, whose square underflows to 0 in float64: its normal
    is 0, not that vector (which would open the n.l > 0 gate of a shininess-0 highlight)."""
    for scale in (1.0, 1e-85, 0.0):
        tri = mg.PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float) * scale,
                          np.array([0]), np.array([3]), np.array([0, 1, 2]))
        n = mg.face_normals(tri)
        length = float(np.sqrt((n * n).sum()))
        assert length == 0.0 or abs(length - 1.0) <= 1e-15, (scale, n)
        assert (n == 0).all() if scale != 1.0 else n.tolist() == [[0.0, 0.0, 1.0]], (scale, n)


# The fragment's named groups (the README's node groups; their names are public).
FRAGMENT_GROUPS = {
    "MODULATE": ("Classic Texture Modulate", "texture_modulate"),
    "DECAL": ("Classic Texture Decal", "texture_decal"),
    "BLEND": ("Classic Texture Blend", "texture_blend"),
    "ADD": ("Classic Texture Add", "texture_add"),
    "LINEAR": ("Classic Linear Fog", "fog_linear"),
    "EXP": ("Classic Exp Fog", "fog_exp"), "EXP2": ("Classic Exp2 Fog", "fog_exp2"),
}


@pytest.mark.parametrize("mode, fmt", [(m, f) for m in ("REPLACE", "MODULATE", "DECAL",
                                                        "BLEND", "ADD") for f in ("RGB", "RGBA")])
def test_each_texture_environment_is_made_in_the_group_of_its_name(mode, fmt):
    """REPLACE, and DECAL of an RGB texture, are C_t itself: no group; the others their own
    (the node backend builds and reuses a group by that name)."""
    from classic_shading.addon.lighting.state import Texture

    B = Groups(None, np.float64)
    tex = Texture("T", env_mode=mode, format=fmt, env_color=(0.2, 0.4, 0.6, 1.0))
    C_f, C_t, A_t = np.array([[0.5, 0.25, 1.0]]), np.array([[0.2, 0.8, 0.4]]), np.array([0.25])
    got = equation.texture_environment(B, tex, C_f, C_t, A_t)
    plain = mode == "REPLACE" or (mode, fmt) == ("DECAL", "RGB")
    assert B.used == (set() if plain else {FRAGMENT_GROUPS[mode]})
    want = {"REPLACE": C_t, "MODULATE": C_f * C_t, "ADD": C_f + C_t,
            "DECAL": C_t if fmt == "RGB" else C_f * (1 - A_t[:, None]) + C_t * A_t[:, None],
            "BLEND": C_f * (1 - C_t) + np.array([0.2, 0.4, 0.6]) * C_t}[mode]
    assert np.abs(np.asarray(got) - want).max() <= 1e-15


@pytest.mark.parametrize("mode", ["LINEAR", "EXP", "EXP2"])
def test_each_fog_factor_is_made_in_the_group_of_its_name(mode):
    from classic_shading.addon.lighting.state import Fog

    B = Groups(None, np.float64)
    c = np.array([0.5, 2.0, 7.0])
    got = equation.fog_factor(B, Fog(mode, density=0.3, start=1.0, end=5.0), c)
    assert B.used == {FRAGMENT_GROUPS[mode]}
    want = {"LINEAR": np.clip((5.0 - c) / 4.0, 0, 1), "EXP": np.exp(-0.3 * c),
            "EXP2": np.exp(-(0.3 * c) ** 2)}[mode]
    assert np.abs(np.asarray(got) - want).max() <= 1e-15


def test_an_unknown_texture_environment_or_fog_mode_is_named():
    from classic_shading.addon.lighting.state import Fog, Texture

    B = NumpyBackend(None, np.float64)
    with pytest.raises(ValueError, match="unknown texture environment 'COMBINE'"):
        equation.texture_environment(B, Texture("T", env_mode="COMBINE"), 0.5, 0.5, 1.0)
    with pytest.raises(ValueError, match="unknown fog mode 'FANCY'"):
        equation.fog_factor(B, Fog("FANCY"), np.array([1.0]))


def test_the_eye_and_the_lights_are_relative_to_the_backends_origin():
    state, _ = _plain(position=(1.0, 2.0, 3.0))  # the camera at (0, 0, 5)
    B = NumpyBackend(state, np.float64, origin=(0.5, -1.0, 2.0))
    assert B.camera_position() == (-0.5, 1.0, 3.0)
    assert B.light_position(state.lights[0]) == (0.5, 3.0, 1.0)


def test_sampling_defaults_dtype_and_messages():
    """sample's defaults are LINEAR and REPEAT; it answers in float64 whatever it is given
    (float32 texels, float32 coordinates: the weights from the coordinates in float64); an
    unknown filter or wrap mode is named."""
    from classic_shading.addon.lighting import texturing

    texels = (np.arange(2 * 3 * 4).reshape(2, 3, 4) / 23.0).astype(np.float32)
    uv32 = np.array([[0.3, 0.7], [0.95, 0.1]], np.float32)
    got = texturing.sample(texels, uv32)
    assert got.dtype == np.float64
    assert texturing.sample(texels, uv32, "NEAREST").dtype == np.float64
    want = texturing.sample(texels.astype(np.float64), uv32.astype(np.float64), "LINEAR",
                            "REPEAT")
    assert got.tolist() == want.tolist()
    with pytest.raises(ValueError, match="unknown filter 'CUBIC'"):
        texturing.sample(texels, uv32, "CUBIC")
    with pytest.raises(ValueError, match="unknown wrap mode 'MIRROR'"):
        texturing.sample(texels, uv32, "NEAREST", "MIRROR")


@pytest.mark.parametrize("mode, want", [(None, (0.5, 1.2, 0.0)), ("MODULATE", (0.5, 1.2, 0.0)),
                                        ("ADD", (1.5, 2.2, 1.0)), ("BLEND", (1.0, 1.2, 1.0)),
                                        ("DECAL", (1.0, 1.2, 1.0)), ("REPLACE", (1.0, 1.2, 1.0))])
def test_the_bound_after_the_texture_environment(mode, want):
    """What finish may prove of the textured colour from the bound ``top`` of C_f, texels in
    [0, 1]: MODULATE C_f C_t <= top; ADD <= top + 1; BLEND, DECAL, REPLACE between C_f and
    C_t or C_c: <= max(top, 1)."""
    from classic_shading.addon.lighting.state import Texture

    texture = None if mode is None else Texture("T", env_mode=mode)
    assert equation._after_texture(texture, (0.5, 1.2, 0.0)) == want


def test_a_switched_light_lights_only_where_its_switch_is_one():
    """shade's switches (a material shared by objects different lights reach): a light's
    whole part times its switch per point; the others untouched."""
    state, mat = _plain()
    state.lights.append(Light("Sun", "DIRECTIONAL", direction=(0.0, 0.0, 1.0),
                              diffuse=(0.3, 0.2, 0.1, 1)))
    state.validate()
    P, n = _bake_inputs(random.Random(9), 6)
    surface = equation.Surface(P=P, n=n, v=_view(state, P))
    B = NumpyBackend(state, np.float64)
    both, _ = equation.shade(B, state, mat, surface)
    sun_only, _ = equation.shade(B, state, mat, surface, lights=[state.lights[1]])
    switch = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    got, _ = equation.shade(B, state, mat, surface, switches={"L": switch})
    want = np.where(switch[:, None] > 0, np.broadcast_to(both, P.shape),
                    np.broadcast_to(sun_only, P.shape))
    assert np.abs(np.broadcast_to(got, P.shape) - want).max() <= 1e-12
    # the separate specular colour is switched with the rest of the light
    state.light_model.color_control = "SEPARATE_SPECULAR_COLOR"
    _, both = equation.shade(B, state, mat, surface)
    _, sun_only = equation.shade(B, state, mat, surface, lights=[state.lights[1]])
    _, got = equation.shade(B, state, mat, surface, switches={"L": switch})
    want = np.where(switch[:, None] > 0, np.broadcast_to(both, P.shape),
                    np.broadcast_to(sun_only, P.shape))
    assert np.abs(np.broadcast_to(got, P.shape) - want).max() <= 1e-12


def test_fog_in_finish_only_with_fog_and_in_hdr_too():
    """finish fogs only when there is fog and a fog coordinate; unclamped (HDR) it fogs the
    unclamped sum, f C + (1 - f) C_fog, with bounds or without."""
    from classic_shading.addon.lighting.state import Fog

    B = NumpyBackend(None, np.float64)
    primary, secondary = np.array([[1.5, 0.2, 0.4]]), np.array([[0.5, 0.5, 0.0]])
    frag = equation.Fragment(distance=np.array([2.0]))
    # a fog coordinate but no fog: the plain clamped sum
    got = equation.finish(B, primary, secondary, True, fragment=frag)
    assert np.asarray(got).tolist() == [[1.0, 0.7, 0.4]]
    fog = Fog("LINEAR", start=0.0, end=4.0, color=(0.2, 0.4, 0.6, 1.0))  # f = 0.5 at 2
    want = 0.5 * (primary + secondary) + 0.5 * np.array([0.2, 0.4, 0.6])
    for bounds in (None, equation.color_bounds(*_plain())):
        got = equation.finish(B, primary, secondary, False, bounds=bounds, fragment=frag,
                              fog=fog)
        assert np.abs(np.asarray(got) - want).max() <= 1e-15, bounds


def test_a_color_material_without_vertex_colors_is_refused_naming_it():
    from classic_shading.addon.lighting.state import ColorMaterial

    state, mat = _plain()
    mat.color_material = ColorMaterial("Col", "DIFFUSE")
    state.validate()
    P, n = _bake_inputs(random.Random(3), 4)
    with pytest.raises(ValueError, match="material 'M' has colour material: the surface "
                                         "needs its vertex colour"):
        vl.light_points(state, mat, P, n)


def test_linear_fog_of_constant_start_and_end_is_one_multiply_add():
    """The trees' LINEAR fog with a constant start and end: c (-1/(e - s)) + e/(e - s), one
    step and the clamp, not a subtraction, a difference and a division per fragment."""
    from classic_shading.addon.lighting.block_backend import Recorder

    rec = Recorder(None, np.float32, origin=(0.0, 0.0, 0.0))
    c = rec.input(rows=False)
    out = rec.program(equation.fog_linear(rec, c, 2.0, 10.0))
    assert [fn.__name__ for fn, _ in out.steps] == ["_mul_add", "_clamp01"]
    assert out.run(np.array([0.0, 6.0, 12.0], np.float32))[0].tolist() == [1.0, 0.5, 0.0]


def test_nothing_is_proven_of_a_color_material_and_lit_color_passes_its_lights_on():
    """Under colour material a vertex colour is any float: no bound (inf, not nonnegative);
    lit_color lights with the lights and switches it is given, as shade and finish do."""
    from classic_shading.addon.lighting.state import ColorMaterial

    state, mat = _plain()
    state.lights.append(Light("Sun", "DIRECTIONAL", direction=(0.0, 0.0, 1.0),
                              diffuse=(0.3, 0.2, 0.1, 1)))
    state.validate()
    P, n = _bake_inputs(random.Random(13), 6)
    surface = equation.Surface(P=P, n=n, v=_view(state, P))
    B = NumpyBackend(state, np.float64)
    switch = np.array([1.0, 0.0, 1.0, 0.0, 0.0, 1.0])
    for lights, switches in ((state.lights[1:], None), (None, {"L": switch})):
        got = equation.lit_color(B, state, mat, surface, lights=lights, switches=switches)
        p, s = equation.shade(B, state, mat, surface, lights=lights, switches=switches)
        want = equation.finish(B, p, s, state.light_model.clamp, equation.color_bounds(state, mat))
        plain = equation.lit_color(B, state, mat, surface)
        assert np.abs(np.broadcast_to(got, P.shape) - np.broadcast_to(want, P.shape)).max() == 0
        assert np.abs(np.broadcast_to(got, P.shape) - np.broadcast_to(plain, P.shape)).max() > 0.01
    mat.color_material = ColorMaterial("Col", "DIFFUSE")
    inf = (math.inf,) * 3
    assert equation.color_bounds(state, mat) == equation.ColorBounds(inf, inf, False, math.inf)


def test_a_textured_material_without_texels_is_refused():
    from classic_shading.addon.lighting.state import Texture

    B = NumpyBackend(None, np.float64)
    with pytest.raises(ValueError, match="^a textured material needs the texel of each "
                                         "fragment$"):
        equation.finish(B, np.array([[0.5, 0.5, 0.5]]), None, True, texture=Texture("T"))


@pytest.mark.parametrize("clamp", [True, False])
def test_finish_textures_and_fogs_in_hdr_too_in_the_fog_group(clamp):
    """finish with a texture and fog, clamped and unclamped (HDR), with bounds or without:
    OpenGL's order (texture on the primary colour, the secondary added, fog last), the fog
    made in the "Classic Fog" group (a public node group name)."""
    from classic_shading.addon.lighting.state import Fog, Texture

    primary, secondary = np.array([[1.5, 0.2, 0.4]]), np.array([[0.5, 0.5, 0.0]])
    texel = (np.array([[0.5, 1.0, 0.25]]), np.array([1.0]))
    frag = equation.Fragment(texel=texel, distance=np.array([2.0]))
    fog = Fog("LINEAR", start=0.0, end=4.0, color=(0.2, 0.4, 0.6, 1.0))  # f = 0.5 at 2
    p = np.clip(primary, 0, 1) if clamp else primary
    c = p * texel[0] + secondary
    c = np.clip(c, 0, 1) if clamp else c
    want = 0.5 * c + 0.5 * np.array([0.2, 0.4, 0.6])
    for bounds in (None, equation.color_bounds(*_plain())):
        B = Groups(None, np.float64)
        got = equation.finish(B, primary, secondary, clamp, bounds=bounds,
                              texture=Texture("T", env_mode="MODULATE"), fragment=frag, fog=fog)
        assert np.abs(np.asarray(got) - want).max() <= 1e-15, bounds
        assert ("Classic Fog", "fog_blend") in B.used


@pytest.mark.parametrize("mode", ["MODULATE", "DECAL", "BLEND", "REPLACE", "ADD"])
def test_only_add_clamps_the_textured_color_again(mode):
    """Texels and the clamped primary colour are in [0, 1]: every environment but ADD keeps
    the textured colour there, so finish clamps it again only under ADD (one clamp before
    the texture, one after ADD: the tree's nodes)."""
    from classic_shading.addon.lighting.block_backend import Recorder
    from classic_shading.addon.lighting.state import Texture

    rec = Recorder(None, np.float32, origin=(0.0, 0.0, 0.0))
    primary, c_t = rec.input(), rec.input()
    a_t = rec.input(rows=False)
    out = rec.program(equation.finish(rec, primary, None, True, texture=Texture(
        "T", env_mode=mode, format="RGBA"), fragment=equation.Fragment(texel=(c_t, a_t))))
    clamps = [fn.__name__ for fn, _ in out.steps].count("_clamp01")
    assert clamps == (2 if mode == "ADD" else 1), [fn.__name__ for fn, _ in out.steps]


def test_the_hdr_limit_is_left_out_only_where_the_bound_proves_it_idle():
    """Unclamped, finish keeps the colour inside +-CONST_LIMIT unless the material's bound
    (plus 1 for texels, at least 1 under fog) proves it there: a bound of 5e37 with a
    texture keeps the limit (3e37 becomes 1e37); a bound of 0.5 under fog leaves it out of
    the program (no minimum, no maximum)."""
    from classic_shading.addon.lighting.block_backend import Recorder
    from classic_shading.addon.lighting.state import Fog, Texture

    B = NumpyBackend(None, np.float64)
    huge = equation.ColorBounds((5e37,) * 3, (0.0,) * 3, True, 5e37)
    frag = equation.Fragment(texel=(np.array([[0.5, 0.5, 0.5]]), np.array([1.0])))
    got = equation.finish(B, np.array([[3e37, 0.2, 0.0]]), None, False, bounds=huge,
                          texture=Texture("T", env_mode="ADD"), fragment=frag)
    assert np.asarray(got).tolist() == [[equation.CONST_LIMIT, 0.7, 0.5]]
    rec = Recorder(None, np.float32, origin=(0.0, 0.0, 0.0))
    primary, c = rec.input(), rec.input(rows=False)
    small = equation.ColorBounds((0.5,) * 3, (0.0,) * 3, True, 0.5)
    out = rec.program(equation.finish(rec, primary, None, False, bounds=small,
                                      fragment=equation.Fragment(distance=c),
                                      fog=Fog("EXP", density=0.5)))
    names = [fn.__name__ for fn, _ in out.steps]
    assert "_minimum" not in names and "_maximum" not in names, names
