"""The equation (numpy backend, float64) against hand-derived values and against an
independent transcription of the OpenGL 2.1 specification (tests/gl_spec.py)."""

import math
import random

import numpy as np
import pytest

import gl_spec
from classic_shading.addon.lighting import equation
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import (Camera, Light, LightingState, LightModel,
                                                  Material)

TOL = 1e-12  # float64 against float64: only rounding differs


def eye_camera(eye=(0.0, -5.0, 0.0)):
    # Camera at ``eye`` looking down +Y (its local -Z), +Z up: rotation X by 90 degrees.
    M = ((1.0, 0.0, 0.0, eye[0]), (0.0, 0.0, -1.0, eye[1]), (0.0, 1.0, 0.0, eye[2]),
         (0.0, 0.0, 0.0, 1.0))
    return Camera("Camera", M, (-0.36, 0.36, -0.36, 0.36))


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
    assert np.allclose(c, [0.4, 0.2, 0.1], atol=TOL)


def test_no_specular_when_light_is_behind():
    # n.l < 0: no diffuse and no highlight even though n.h > 0 (f_i = 0).
    light = Light("Sun", "DIRECTIONAL", direction=(1.0, 0.0, -0.05))
    mat = Material("M", ambient=(0, 0, 0, 1), specular=(1, 1, 1, 1), shininess=1.0)
    model = LightModel(ambient=(0, 0, 0, 1))
    state = LightingState([light], [mat], model, eye_camera())
    # the infinite viewer (0, 0, 1) in eye space is the camera's +Z axis: world -Y
    c = one(state, mat, (0, 0, 0), (0.0, -0.7071067811865476, 0.7071067811865476))
    assert np.allclose(c, 0.0, atol=TOL)


def test_attenuation_and_w0():
    # Point light 2 units above: att = 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1/3.
    point = Light("P", "POINT", position=(0, 0, 2), specular=(0, 0, 0, 1),
                  constant_attenuation=1, linear_attenuation=0.5, quadratic_attenuation=0.25)
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1))
    state = LightingState([point], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 1 / 3, atol=TOL)
    # A directional light ignores attenuation (w = 0): 1, not 1/3.
    sun = Light("S", "DIRECTIONAL", direction=(0, 0, 1), specular=(0, 0, 0, 1),
                constant_attenuation=1, linear_attenuation=0.5, quadratic_attenuation=0.25)
    state.lights = [sun]
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 1.0, atol=TOL)


def test_spot_cone_removes_ambient_outside():
    spot = Light("S", "SPOT", position=(0, 0, 1), spot_direction=(0, 0, -1), spot_cutoff=30.0,
                 spot_exponent=2.0, ambient=(0.5, 0.5, 0.5, 1), diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    mat = Material("M", ambient=(1, 1, 1, 1))
    state = LightingState([spot], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    # inside: directly below, -l.s = 1: spot 1, ambient 0.5
    assert np.allclose(one(state, mat, (0, 0, 0), (0, 0, 1)), 0.5, atol=TOL)
    # at 20 degrees off axis: spot = cos(20)^2
    x = math.tan(math.radians(20))
    assert np.allclose(one(state, mat, (x, 0, 0), (0, 0, 1)),
                       0.5 * math.cos(math.radians(20)) ** 2, atol=TOL)
    # outside the cone (40 degrees): the light's ambient is gone too
    x = math.tan(math.radians(40))
    assert np.allclose(one(state, mat, (x, 0, 0), (0, 0, 1)), 0.0, atol=TOL)


def test_clamping_and_separate_specular():
    light = Light("S", "DIRECTIONAL", direction=(0, 0, 1), diffuse=(2, 0.5, 0, 1),
                  specular=(1, 1, 1, 1))
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1), specular=(0.3, 0.3, 0.3, 1),
                   shininess=0.0)
    B = NumpyBackend(None, np.float64)
    state = LightingState([light], [mat], LightModel(ambient=(0, 0, 0, 1)), eye_camera())
    c = one(state, mat, (0, 0, 0), (0, 0, 1))
    assert np.allclose(c, [2.3, 0.8, 0.3], atol=TOL)  # unclamped: shininess 0 gives f k_s I_s
    assert np.allclose(equation.finish(B, np.array(c), None, True), [1, 0.8, 0.3], atol=TOL)
    state.light_model.color_control = "SEPARATE_SPECULAR_COLOR"
    p, s = one(state, mat, (0, 0, 0), (0, 0, 1))
    assert np.allclose(p, [2, 0.5, 0], atol=TOL) and np.allclose(s, [0.3, 0.3, 0.3], atol=TOL)
    assert np.allclose(equation.finish(B, np.array(p), np.array(s), True), [1, 0.8, 0.3],
                       atol=TOL)


def _random_case(rng):
    kind = rng.choice(["DIRECTIONAL", "POINT", "SPOT"])
    rand3 = lambda lo, hi: tuple(rng.uniform(lo, hi) for _ in range(3))  # noqa: E731
    rgba = lambda: rand3(0, 1) + (1.0,)  # noqa: E731
    light = Light(f"L{rng.random()}", kind, ambient=rgba(), diffuse=rgba(), specular=rgba(),
                  position=rand3(-4, 4), direction=rand3(-1, 1), spot_direction=rand3(-1, 1),
                  constant_attenuation=rng.uniform(0.2, 2), linear_attenuation=rng.uniform(0, 1),
                  quadratic_attenuation=rng.uniform(0, 1))
    if kind == "SPOT":
        light.spot_cutoff = rng.choice([rng.uniform(1, 89), 90.0])
        light.spot_exponent = rng.choice([0.0, rng.uniform(0, 128)])
    else:
        light.constant_attenuation = 1.0 if kind == "DIRECTIONAL" else light.constant_attenuation
    return light


def random_state(rng, model_name, max_lights=4, specular=((0.7, 0.8, 0.9, 1.0),), **model):
    """1..max_lights random lights, a material of the given specular model, a light model
    with the keywords ``model``."""
    lights = [_random_case(rng) for _ in range(rng.randint(1, max_lights))]
    for light in lights:
        if light.type == "DIRECTIONAL":
            light.linear_attenuation = light.quadratic_attenuation = 0.0
    mat = Material("M", emission=(rng.uniform(0, 0.2),) * 3 + (1.0,),
                   ambient=(0.2, 0.3, 0.1, 1.0), diffuse=(0.6, 0.5, 0.9, 1.0),
                   specular=rng.choice(specular),
                   shininess=rng.choice([0.0, 1.0, rng.uniform(0.5, 128)]),
                   specular_model=model_name)
    lm = LightModel(ambient=(0.1, 0.2, 0.3, 1.0), **model)
    return LightingState(lights, [mat], lm, eye_camera()).validate(), mat


@pytest.mark.parametrize("model_name", ["BLINN_PHONG", "PHONG"])
@pytest.mark.parametrize("local_viewer", [False, True])
def test_against_the_gl_specification(model_name, local_viewer):
    rng = random.Random(7)
    worst = 0.0
    for case in range(60):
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
    lights = [_random_case(rng) for _ in range(4)]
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
    assert np.allclose(pruned, full, atol=1e-12)


def test_a_light_that_gives_nothing_is_left_out():
    dark = Light("Dark", "POINT", ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                 specular=(0, 0, 0, 1))
    lit = Light("Lit", "POINT")
    mat = Material("M")
    state = LightingState([dark, lit], [mat], LightModel(), eye_camera())
    assert [p.light.name for p in equation.plan_material(state, mat)] == ["Lit"]
