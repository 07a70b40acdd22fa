"""The equation (numpy backend, float64) against hand-derived values and against an
independent transcription of the OpenGL 2.1 specification (tests/gl_spec.py)."""

import math
import random
import zlib

import numpy as np
import pytest

import gl_spec
from classic_shading.addon.lighting import equation
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import Light, LightingState, LightModel, Material
from random_states import eye_camera, random_light, random_state, spec_lights

TOL = 1e-12  # float64 against float64: only rounding differs


def shade_points(state, material, P, n):
    B = NumpyBackend(state, np.float64)
    eye = np.asarray(state.camera.location)
    v = eye - P
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    surface = equation.Surface(P=P, n=n, v=v)
    primary, secondary = equation.shade(B, state, material, surface)
    out_p = np.broadcast_to(np.asarray(primary, float), P.shape)
    out_s = None if secondary is None else np.broadcast_to(np.asarray(secondary, float), P.shape)
    return out_p, out_s


def one(state, material, P, n):
    p, s = shade_points(state, material, np.array([P], float), np.array([n], float))
    return p[0] if s is None else (p[0], s[0])


def test_lambert_at_sixty_degrees():
    # Directional light at 60 degrees from the normal: diffuse = k_d I_d cos 60.
    light = Light("Sun", "DIRECTIONAL", diffuse=(1, 1, 1, 1), specular=(0, 0, 0, 1),
                  direction=(math.sin(math.radians(60)), 0.0, math.cos(math.radians(60))))
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(0.8, 0.4, 0.2, 1))
    state = LightingState([light], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    c = one(state, mat, (0, 0, 0), (0, 0, 1))
    assert np.allclose(c, [0.4, 0.2, 0.1], atol=TOL, rtol=0)


def test_no_specular_when_light_is_behind():
    # n.l < 0: no diffuse and no highlight even though n.h > 0 (f_i = 0).
    light = Light("Sun", "DIRECTIONAL", direction=(1.0, 0.0, -0.05))
    mat = Material("M", ambient=(0, 0, 0, 1), specular=(1, 1, 1, 1), shininess=1.0)
    model = LightModel(ambient=(0, 0, 0, 1))
    state = LightingState([light], [mat], model, eye_camera())
    # the infinite viewer (0, 0, 1) in eye space is the camera's +Z axis: world -Y
    c = one(state, mat, (0, 0, 0), (0.0, -0.7071067811865476, 0.7071067811865476))
    assert np.allclose(c, 0.0, atol=TOL, rtol=0)


def test_attenuation_and_w0():
    # Point light 2 units above: att = 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1/3.
    point = Light("P", "POINT", position=(0, 0, 2), specular=(0, 0, 0, 1),
                  constant_attenuation=1, linear_attenuation=0.5, quadratic_attenuation=0.25)
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1))
    state = LightingState([point], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 1 / 3, atol=TOL, rtol=0)
    # A directional light ignores attenuation (w = 0): 1, not 1/3.
    sun = Light("S", "DIRECTIONAL", direction=(0, 0, 1), specular=(0, 0, 0, 1),
                constant_attenuation=1, linear_attenuation=0.5, quadratic_attenuation=0.25)
    state.lights = [sun]
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 1.0, atol=TOL, rtol=0)


def test_spot_cone_removes_ambient_outside():
    spot = Light("S", "SPOT", position=(0, 0, 1), spot_direction=(0, 0, -1), spot_cutoff=30.0,
                 spot_exponent=2.0, ambient=(0.5, 0.5, 0.5, 1), diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    mat = Material("M", ambient=(1, 1, 1, 1))
    state = LightingState([spot], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    # inside: directly below, -l.s = 1: spot 1, ambient 0.5
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 0.5, atol=TOL, rtol=0)
    # at 20 degrees off axis: spot = cos(20)^2
    x = math.tan(math.radians(20))
    assert np.allclose(one(state, mat, (x, 0, 0), (0, 0, 1)),
                       0.5 * math.cos(math.radians(20)) ** 2, atol=TOL, rtol=0)
    # outside the cone (40 degrees): the light's ambient is gone too
    x = math.tan(math.radians(40))
    assert np.allclose(one(state, mat, (x, 0, 0), (0, 0, 1)), 0.0, atol=TOL, rtol=0)


def test_clamping_and_separate_specular():
    light = Light("S", "DIRECTIONAL", direction=(0, 0, 1), diffuse=(2, 0.5, 0, 1),
                  specular=(1, 1, 1, 1))
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1), specular=(0.3, 0.3, 0.3, 1),
                   shininess=0.0)
    B = NumpyBackend(None, np.float64)
    state = LightingState([light], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    c = one(state, mat, (0, 0, 0), (0, 0, 1))
    assert np.allclose(c, [2.3, 0.8, 0.3], atol=TOL,
                       rtol=0)  # unclamped: shininess 0 gives f k_s I_s
    assert np.allclose(equation.finish(B, np.array(c), None, True), [1, 0.8, 0.3], atol=TOL, rtol=0)
    state.light_model.color_control = "SEPARATE_SPECULAR_COLOR"
    p, s = one(state, mat, (0, 0, 0), (0, 0, 1))
    assert np.allclose(p, [2, 0.5, 0], atol=TOL, rtol=0) and np.allclose(s, [0.3, 0.3, 0.3],
                       atol=TOL, rtol=0)
    assert np.allclose(equation.finish(B, np.array(p), np.array(s), True), [1, 0.8, 0.3],
                       atol=TOL, rtol=0)


@pytest.mark.parametrize("model_name", ["BLINN_PHONG", "PHONG"])
@pytest.mark.parametrize("local_viewer", [False, True])
def test_against_the_gl_specification(model_name, local_viewer):
    rng = random.Random(7)
    worst = 0.0
    for _ in range(60):
        state, mat = random_state(rng, model_name, local_viewer=local_viewer,
                                  color_control="SEPARATE_SPECULAR_COLOR")
        lights, model = state.lights, state.light_model
        P = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(16)])
        n = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(16)])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        got_p, got_s = shade_points(state, mat, P, n)
        spec_lights = [dict(
            position=(tuple(L.position) + (1.0,)) if L.positional else
            (tuple(L.direction) + (0.0,)),
            ambient=L.ambient, diffuse=L.diffuse, specular=L.specular,
            spot_direction=L.spot_direction, spot_exponent=L.spot_exponent,
            spot_cutoff=L.spot_cutoff if L.type == "SPOT" else 180.0,
            k0=L.constant_attenuation, k1=L.linear_attenuation, k2=L.quadratic_attenuation)
            for L in lights]
        cam = state.camera
        for i in range(len(P)):
            want_p, want_s = gl_spec.gl_color(
                list(P[i]), list(n[i]), list(cam.location), list(cam.axis_z), spec_lights,
                dict(emission=mat.emission, ambient=mat.ambient, diffuse=mat.diffuse,
                     specular=mat.specular, shininess=mat.shininess),
                dict(ambient=model.ambient, local_viewer=local_viewer),
                phong=model_name == "PHONG")
            worst = max(worst, np.abs(got_p[i] - want_p).max(), np.abs(got_s[i] - want_s).max())
    assert worst < 1e-9, worst


def test_pruning_leaves_the_result_unchanged():
    rng = random.Random(3)
    lights = [random_light(rng) for _ in range(4)]
    lights[0].diffuse = (0, 0, 0, 1)
    lights[1].specular = (0, 0, 0, 1)
    mat = Material("M", specular=(0.5, 0.5, 0.5, 1), shininess=12.0)
    state = LightingState(lights, [mat], LightModel(), eye_camera()).validate()
    P = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    n = np.random.default_rng(1).normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    B = NumpyBackend(state)
    v = np.asarray(state.camera.location) - P
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    s = equation.Surface(P, n, v)
    pruned = np.asarray(equation.shade(B, state, mat, s)[0])
    full = np.asarray(equation.shade(B, state, mat, s, full=True)[0])
    assert np.allclose(pruned, full, atol=1e-12, rtol=0)


def test_a_light_that_gives_nothing_is_left_out():
    dark = Light("Dark", "POINT", ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    lit = Light("Lit", "POINT")
    mat = Material("M")
    state = LightingState([dark, lit], [mat], LightModel(), eye_camera())
    assert [p.light.name for p in equation.plan_material(state, mat)] == ["Lit"]


# --- the whole domain: every light type and flag, exponents up to 1e7 ----------------------

EPS = 2.0 ** -52  # float64's spacing at 1
SHARP_MAX = 1e7


def _loguniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def _exponent(rng):
    """0, 1, OpenGL's range, or a sharp lobe up to 1e7 (log-uniform above 128)."""
    return rng.choice([0.0, 1.0, rng.uniform(0.5, 128.0), _loguniform(rng, 128.0, SHARP_MAX),
                       _loguniform(rng, 128.0, SHARP_MAX)])


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def _turned(rng, axis, angle):
    """A unit vector ``angle`` radians from unit ``axis``, in a random direction."""
    axis = _unit(axis)
    side = np.cross(axis, rng_vector(rng))
    side = _unit(side)
    return math.cos(angle) * axis + math.sin(angle) * side


def rng_vector(rng):
    return np.array([rng.uniform(-1, 1) for _ in range(3)]) + 1e-3


def _domain_light(rng, kind):
    rand3 = lambda lo, hi: tuple(rng.uniform(lo, hi) for _ in range(3))  # noqa: E731
    rgba = lambda: rand3(0, 1) + (1.0,)  # noqa: E731
    light = Light(f"L{rng.random()}", kind, ambient=rgba(), diffuse=rgba(), specular=rgba(),
                  position=rand3(-4, 4), direction=tuple(_unit(rand3(-1, 1))),
                  spot_direction=rand3(-1, 1))
    if kind != "DIRECTIONAL" and rng.random() < 0.6:  # else OpenGL's (1, 0, 0)
        light.constant_attenuation = rng.uniform(0.2, 2)
        light.linear_attenuation = rng.choice([0.0, rng.uniform(0, 1)])
        light.quadratic_attenuation = rng.choice([0.0, rng.uniform(0, 1)])
    if kind == "SPOT":
        light.spot_cutoff = rng.choice([rng.uniform(0.5, 89), 90.0, 180.0, rng.uniform(0.5, 5)])
        light.spot_exponent = _exponent(rng)
    return light


def _lobe_points(rng, state, mat, count):
    """Points and normals where the sharp lobes are lit: normals turned from a light's
    half vector (or mirror direction) by up to 4 lobe widths, points turned from a spot's
    axis by up to 4 widths of its lobe; the rest random."""
    P, n = [], []
    cam = np.asarray(state.camera.location)
    for _ in range(count):
        light = rng.choice(state.lights)
        p = np.array([rng.uniform(-1, 1) for _ in range(3)])
        if light.type == "SPOT" and light.spot_exponent > 0 and rng.random() < 0.5:
            width = math.sqrt(2.0 / light.spot_exponent)
            # inside the cone, off its edge (a step, undecidable within rounding)
            angle = min(rng.uniform(0, 4) * width,
                        0.98 * math.radians(min(light.spot_cutoff, 89.0)))
            axis = _unit(light.spot_direction)
            p = np.asarray(light.position) + rng.uniform(0.5, 3) * _turned(rng, axis, angle)
        l = _unit(np.asarray(light.position) - p) if light.positional else _unit(
            light.direction)
        v = _unit(cam - p) if state.light_model.local_viewer else np.asarray(
            state.camera.axis_z)
        s = max(mat.shininess, 1.0)
        width = math.sqrt(8.0 / s)
        if mat.specular_model == "PHONG":  # n with v.r near 1: n halfway between l and v
            axis = _unit(l + v)
            width /= 2.0  # r turns twice as fast as n
        else:
            axis = _unit(l + v)
        normal = _turned(rng, axis, rng.uniform(0, 4) * width) if rng.random() < 0.7 else \
            _unit(rng_vector(rng))
        P.append(p)
        n.append(normal)
    return np.array(P), np.array(n)


def sharp_tolerance(state, mat):
    """What equation.py and gl_spec may differ by, per channel, in float64:

    - the series of ln(1 - y) to y^4 in a lobe sharper than 128: at most 67 / s^4 of the
      exact power (remainder y^5/5 times s/2 at the worst y = 10/s: 1e4 e^-5 / s^4);
    - round-off: each cosine is made by about 12 float64 operations (differences, a dot
      product, a square root, divisions), relative 12 eps; a power s multiplies a relative
      error by s (gl_spec's power of a cosine near 1), so 12 s eps per lobe; the stable form
      of the lobe errs less (its y is relative);
    - both per light, for the spot's lobe and the specular lobe, times the largest
      attenuation 1 / k_c and the colours (<= 1), plus 1e-9 for the sums of the terms
      (the level the old random states met)."""
    total = 1e-9
    s = mat.shininess
    for light in state.lights:
        att = 1.0 / light.constant_attenuation if light.positional else 1.0
        e = light.spot_exponent if light.has_cone else 0.0
        lobes = 0.0
        for x in (s, e):
            lobes += 12.0 * x * EPS + (67.0 / x ** 4 if x > equation.SHARP_EXPONENT else 0.0)
        total += att * (lobes + 12.0 * (1.0 + e) * EPS)
    return total


FLAGS = [dict(local_viewer=lv, two_side=ts, color_control=cc)
         for lv in (False, True) for ts in (False, True)
         for cc in ("SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR")]


@pytest.mark.parametrize("model_name", ["BLINN_PHONG", "PHONG"])
@pytest.mark.parametrize("flags", FLAGS, ids=lambda f: "-".join(
    k for k, v in f.items() if v is True or v == "SEPARATE_SPECULAR_COLOR") or "plain")
def test_whole_domain_against_the_gl_specification(model_name, flags):
    """Every light type (and a SPOT of cutoff 180, positional lights at (1, 0, 0)) with
    every flag, shininess and spot exponents up to 1e7, against gl_spec in float64, the
    points chosen inside the sharp lobes."""
    rng = random.Random(zlib.crc32(repr((model_name, flags)).encode()))  # the same every run
    worst, compared, sharp_highlights, sharp_spots = 0.0, 0, 0, 0
    kinds = ["DIRECTIONAL", "POINT", "SPOT"]
    for case in range(40):
        lights = [_domain_light(rng, kinds[(case + i) % 3]) for i in range(rng.randint(1, 3))]
        mat = Material("M", emission=(rng.uniform(0, 0.2),) * 3 + (1.0,),
                       ambient=(0.2, 0.3, 0.1, 1.0), diffuse=(0.6, 0.5, 0.9, 1.0),
                       specular=(0.7, 0.8, 0.9, 1.0), shininess=_exponent(rng),
                       specular_model=model_name)
        lm = LightModel(ambient=(0.1, 0.2, 0.3, 1.0), **flags)
        state = LightingState(lights, [mat], lm, eye_camera()).validate()
        P, n = _lobe_points(rng, state, mat, 24)
        back = np.array([rng.random() < 0.5 for _ in range(len(P))]) if lm.two_side else None
        B = NumpyBackend(state, np.float64)
        eye = np.asarray(state.camera.location)
        v = (eye - P) / np.linalg.norm(eye - P, axis=1, keepdims=True)
        surface = equation.Surface(P=P, n=n, v=v,
                                   backfacing=None if back is None else back.astype(float))
        got_p, got_s = equation.shade(B, state, mat, surface)
        got_p = np.broadcast_to(np.asarray(got_p, float), P.shape)
        got_s = np.zeros_like(P) if got_s is None else np.broadcast_to(
            np.asarray(got_s, float), P.shape)
        tol = sharp_tolerance(state, mat)
        for i in range(len(P)):
            normal = -n[i] if back is not None and back[i] else n[i]
            want_p, want_s = gl_spec.gl_color(
                list(P[i]), list(normal), list(eye), list(state.camera.axis_z),
                spec_lights(lights),
                dict(emission=mat.emission, ambient=mat.ambient, diffuse=mat.diffuse,
                     specular=mat.specular, shininess=mat.shininess),
                dict(ambient=lm.ambient, local_viewer=lm.local_viewer),
                phong=model_name == "PHONG")
            sharp_highlights += mat.shininess > 128 and max(want_s) > 1e-3
            sharp_spots += _in_sharp_spot(P[i], lights)
            if lm.color_control != "SEPARATE_SPECULAR_COLOR":
                want_p, want_s = [a + b for a, b in zip(want_p, want_s)], [0.0, 0.0, 0.0]
            err = max(np.abs(got_p[i] - want_p).max(), np.abs(got_s[i] - want_s).max())
            assert err <= tol, (case, i, err, tol, mat.shininess,
                                [(L.type, L.spot_cutoff, L.spot_exponent) for L in lights])
            worst = max(worst, err / tol)
            compared += 1
    print(f"\n{model_name} {flags}: {compared} points, {sharp_highlights} in a sharp highlight "
          f"(> 1e-3), {sharp_spots} in a sharp spot's lobe, worst error / tolerance {worst:.3g}")
    assert compared == 40 * 24
    # the sharp lobes were seen lit, not only their dark tails
    assert sharp_highlights >= 10 and sharp_spots >= 10, (sharp_highlights, sharp_spots)


def _in_sharp_spot(P, lights):
    """Whether P is inside a spot of exponent above 128 where its lobe is above 1e-3."""
    for L in lights:
        if L.has_cone and L.spot_exponent > equation.SHARP_EXPONENT:
            c = float(np.dot(_unit(np.asarray(P) - np.asarray(L.position)),
                             _unit(L.spot_direction)))
            if c >= math.cos(math.radians(L.spot_cutoff)) and c ** L.spot_exponent > 1e-3:
                return True
    return False


@pytest.mark.parametrize("model_name", ["BLINN_PHONG", "PHONG"])
@pytest.mark.parametrize("s", [128.5, 1e3, 1e5, 1e7])
def test_sharp_lobes_against_gl_spec(model_name, s):
    """The stable form of a lobe sharper than 128 (equation.sharp_lobe) against gl_spec's
    power of a float64 cosine, across the highlight and a spot's lobe: within the series'
    67 / s^4 and 12 s eps of round-off (``sharp_tolerance``, colours 1)."""
    theta = np.linspace(0.0, 6.0 * math.sqrt(8.0 / s), 301)
    white = (1.0, 1.0, 1.0, 1.0)
    sun = Light("Sun", "DIRECTIONAL", direction=(0.0, -0.6, 0.8), ambient=(0, 0, 0, 1),
                diffuse=(0, 0, 0, 1), specular=white)
    mat = Material("M", emission=(0, 0, 0, 1), ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                   specular=white, shininess=s, specular_model=model_name)
    state = LightingState([sun], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    state.validate()
    l, v = _unit(sun.direction), np.asarray(state.camera.axis_z)
    axis = _unit(l + v)  # n = h: the top of both lobes (Phong's r = v there)
    side = _unit(np.cross(axis, (1.0, 0.0, 0.0)))
    scale = 0.5 if model_name == "PHONG" else 1.0  # r turns twice as fast as n
    n = np.cos(scale * theta)[:, None] * axis + np.sin(scale * theta)[:, None] * side
    P = np.zeros_like(n)
    got, _ = shade_points(state, mat, P, n)
    want = np.array([gl_spec.gl_color(list(P[i]), list(n[i]), [0, -5, 0], list(v),
                                      spec_lights([sun]),
                                      dict(emission=mat.emission, ambient=mat.ambient,
                                           diffuse=mat.diffuse, specular=mat.specular,
                                           shininess=s),
                                      dict(ambient=(0, 0, 0, 1), local_viewer=False),
                                      phong=model_name == "PHONG")[1] for i in range(len(n))])
    tol = sharp_tolerance(state, mat)
    err = np.abs(got - want).max()
    print(f"\n{model_name} s={s:g}: max {err:.3g} (tolerance {tol:.3g}), peak "
          f"{want.max():.6f}")
    assert want.max() > 0.99 and want.min() < 1e-6  # the whole lobe, top to tail
    assert err <= tol

    # the spot's lobe: points turned from the axis of a spot of exponent s, cutoff 90
    spot = Light("Spot", "SPOT", position=(0.0, 0.0, 1.0), spot_direction=(0.0, 0.0, -1.0),
                 spot_cutoff=90.0, spot_exponent=s, ambient=white, diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    matte = Material("M", emission=(0, 0, 0, 1), ambient=white, diffuse=(0, 0, 0, 1),
                     specular=(0, 0, 0, 1))
    state = LightingState([spot], [matte], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    state.validate()
    theta = np.linspace(0.0, 6.0 * math.sqrt(2.0 / s), 301)
    P = np.stack([np.tan(theta), np.zeros_like(theta), np.zeros_like(theta)], axis=1)
    up = np.tile([0.0, 0.0, 1.0], (len(P), 1))
    got, _ = shade_points(state, matte, P, up)
    want = np.array([gl_spec.gl_color(list(P[i]), [0.0, 0.0, 1.0], [0, -5, 0], list(v),
                                      spec_lights([spot]),
                                      dict(emission=matte.emission, ambient=matte.ambient,
                                           diffuse=matte.diffuse, specular=matte.specular,
                                           shininess=0.0),
                                      dict(ambient=(0, 0, 0, 1), local_viewer=False))[0]
                     for i in range(len(P))])
    tol = sharp_tolerance(state, matte)
    err = np.abs(got - want).max()
    print(f"spot exponent {s:g}: max {err:.3g} (tolerance {tol:.3g})")
    assert want.max() > 0.99 and want.min() < 1e-6
    assert err <= tol
