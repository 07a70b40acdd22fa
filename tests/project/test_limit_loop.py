"""The benchmark's speed limit (scripts/harness/limit_loop.c, compiled at run time) computes the
bench scene's equation: its float32 colours against the float64 numpy model and against
tests/gl_spec.py's scalar transcription of the specification."""

import math

import numpy as np
import pytest

import gl_spec
import needs
from classic_shading.addon.lighting.state import Camera, Light, LightingState, LightModel, Material
from classic_shading.addon.lighting.vertex_lighting import light_points
from harness import limit

pytestmark = needs.mark(needs.has_c_compiler(), needs.C_COMPILER)

# float32 against float64 on colours in [0, 1]: a few dozen roundings of ~6e-8 each, the
# specular power (shininess 30) multiplying the rounding of n.h by 30, and the loop's
# polynomial exp and log (about 2 ulp each): measured worst 2.2e-6 at shininess 128 (numpy
# in float32: 2.3e-6), 6e-7 at 30.
TOL = 1e-5


def bench_state(n_lights=8, shininess=30.0):
    """The bench's scene (scripts/bench.py build_scene): point lights on a ring above a cap."""
    M = ((1.0, 0.0, 0.0, 0.0), (0.0, math.cos(0.5), -math.sin(0.5), -3.0),
         (0.0, math.sin(0.5), math.cos(0.5), 5.0), (0.0, 0.0, 0.0, 1.0))
    lights = [Light(f"Point {k}", "POINT", ambient=(0.05, 0.04, 0.03, 1.0),
                    diffuse=(0.25, 0.22, 0.2, 1.0), specular=(0.3, 0.3, 0.3, 1.0),
                    position=(1.5 * math.cos(2 * math.pi * k / n_lights),
                              1.5 * math.sin(2 * math.pi * k / n_lights), 0.8 + 0.1 * k),
                    linear_attenuation=0.2, quadratic_attenuation=0.1)
              for k in range(n_lights)]
    material = Material("Bench", emission=(0.01, 0.02, 0.03, 1.0), ambient=(0.2, 0.2, 0.2, 1.0),
                        diffuse=(0.7, 0.5, 0.3, 1.0), specular=(0.6, 0.6, 0.6, 1.0),
                        shininess=shininess, mode="GOURAUD")
    state = LightingState(lights=lights, materials=[material],
                          light_model=LightModel(ambient=(0.2, 0.2, 0.2, 1.0)),
                          camera=Camera("Camera", M, (-0.4, 0.4, -0.4, 0.4)))
    return state, material


def cap_points(N, seed=1):
    """N points on the bench's cap z = -0.15 (x^2 + y^2) and their unit normals; N is not a
    multiple of the loop's chunk, so the last chunk is a partial one."""
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(-2.0, 2.0, N), rng.uniform(-2.0, 2.0, N)
    P = np.stack([x, y, -0.15 * (x * x + y * y)], axis=-1)
    n = np.stack([0.3 * x, 0.3 * y, np.ones(N)], axis=-1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return P.astype(np.float32), n.astype(np.float32)


@pytest.fixture(scope="module")
def loop(tmp_path_factory):
    return limit.Limit(folder=str(tmp_path_factory.mktemp("limit")))


@pytest.mark.parametrize("shininess", [30.0, 1.0, 128.0])
def test_limit_matches_the_float64_model(loop, shininess):
    state, material = bench_state(shininess=shininess)
    P, n = cap_points(20_001)
    got = loop.light(P, n, limit.parameters(state, material))
    want = light_points(state, material, P.astype(np.float64), n.astype(np.float64),
                        dtype=np.float64).front
    assert np.isfinite(got).all()
    assert 0.05 < want.mean() < 0.95 and want.std() > 0.01  # a scene that lights and varies
    assert np.allclose(got, want, atol=TOL, rtol=0), float(np.abs(got - want).max())


def test_limit_one_thread_equals_every_core(loop):
    state, material = bench_state()
    P, n = cap_points(5_000, seed=2)
    params = limit.parameters(state, material)
    assert np.array_equal(loop.light(P, n, params, threads=1), loop.light(P, n, params))


def test_limit_matches_the_spec_transcription(loop):
    state, material = bench_state()
    P, n = cap_points(40, seed=3)
    got = loop.light(P, n, limit.parameters(state, material))
    lights = [dict(position=(*L.position, 1.0), ambient=L.ambient, diffuse=L.diffuse,
                   specular=L.specular, spot_direction=L.spot_direction,
                   spot_exponent=L.spot_exponent, spot_cutoff=L.spot_cutoff,
                   k0=L.constant_attenuation, k1=L.linear_attenuation,
                   k2=L.quadratic_attenuation) for L in state.lights]
    mat = dict(emission=material.emission, ambient=material.ambient,
               diffuse=material.diffuse, specular=material.specular,
               shininess=material.shininess)
    model = dict(ambient=state.light_model.ambient, local_viewer=False)
    eye_axis = tuple(float(x) for x in state.camera.axis_z)
    for k in range(len(P)):
        pri, sec = gl_spec.gl_color(tuple(map(float, P[k])), tuple(map(float, n[k])), None,
                                    eye_axis, lights, mat, model)
        want = [min(max(a + b, 0.0), 1.0) for a, b in zip(pri, sec)]
        assert np.allclose(got[k], want, atol=TOL, rtol=0), (k, got[k], want)


def test_limit_refuses_what_it_does_not_compute():
    state, material = bench_state()
    state.lights[3] = Light("Sun", "DIRECTIONAL", direction=(0.0, 0.0, 1.0))
    with pytest.raises(limit.LimitError, match="'Sun' of type DIRECTIONAL"):
        limit.parameters(state, material)
