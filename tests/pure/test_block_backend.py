"""The bake's recorded program (block_backend.py, replayed on blocks over threads by
vertex_lighting.light_points) against the independent transcription of the OpenGL 2.1
specification (tests/gl_spec.py), in float64 so that only rounding differs, and in float32
against the float64 result of the same program."""

import random

import numpy as np
import pytest

import gl_spec
from classic_shading.addon.lighting import vertex_lighting
from random_states import random_state

TOL64 = 1e-9  # float64 against float64 (test_equation's bound)


def _state(rng, model_name, local_viewer, two_side, separate):
    return random_state(rng, model_name, max_lights=5,
                        specular=((0.7, 0.8, 0.9, 1.0), (0.0, 0.0, 0.0, 1.0)),
                        local_viewer=local_viewer, two_side=two_side, clamp=False,
                        color_control="SEPARATE_SPECULAR_COLOR" if separate else
                        "SINGLE_COLOR")


def _spec(state, mat, P, n, phong):
    lights = [dict(
        position=(tuple(L.position) + (1.0,)) if L.positional else (tuple(L.direction) + (0.0,)),
        ambient=L.ambient, diffuse=L.diffuse, specular=L.specular,
        spot_direction=L.spot_direction, spot_exponent=L.spot_exponent,
        spot_cutoff=L.spot_cutoff if L.type == "SPOT" else 180.0,
        k0=L.constant_attenuation, k1=L.linear_attenuation, k2=L.quadratic_attenuation)
        for L in state.lights]
    cam, lm = state.camera, state.light_model
    out = [gl_spec.gl_color(list(p), list(q), list(cam.location), list(cam.axis_z), lights,
                            dict(emission=mat.emission, ambient=mat.ambient,
                                 diffuse=mat.diffuse, specular=mat.specular,
                                 shininess=mat.shininess),
                            dict(ambient=lm.ambient, local_viewer=lm.local_viewer),
                            phong=phong) for p, q in zip(P, n)]
    return np.array([o[0] for o in out]), np.array([o[1] for o in out])


@pytest.mark.parametrize("model_name", ["BLINN_PHONG", "PHONG"])
@pytest.mark.parametrize("local_viewer", [False, True])
@pytest.mark.parametrize("two_side,separate", [(False, False), (True, True)])
def test_recorded_program_against_the_specification(model_name, local_viewer, two_side,
                                                    separate):
    rng = random.Random(11)
    worst = 0.0
    for _ in range(12):
        state, mat = _state(rng, model_name, local_viewer, two_side, separate)
        P = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(40)])
        n = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(40)])
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        # blocks of 7 points over 3 threads: several blocks, the last one short
        lit = vertex_lighting.light_points(state, mat, P, n, dtype=np.float64, block=7,
                                           threads=3)
        sides = [(lit.front, lit.specular, n)]
        if two_side:
            sides.append((lit.back, lit.back_specular, -n))
        for primary, secondary, normal in sides:
            want_p, want_s = _spec(state, mat, P, normal, model_name == "PHONG")
            if not separate:
                want_p, want_s = want_p + want_s, None
            worst = max(worst, np.abs(primary - want_p).max())
            if separate:
                worst = max(worst, np.abs(secondary - want_s).max())
    assert worst < TOL64, worst


def test_float32_program_and_object_space_input():
    # The bake's own call: float32, object-space points with the object's matrix, the
    # colours written into a caller's (N, 3) view. Against float64 world-space input: float32
    # rounding of unit quantities and colours below 2 (relative 1e-6, x a few operations).
    rng = random.Random(5)
    state, mat = _state(rng, "BLINN_PHONG", True, False, False)
    M = np.array([[0.0, -2.0, 0.0, 0.3], [2.0, 0.0, 0.0, -0.2], [0.0, 0.0, 2.0, 0.1],
                  [0.0, 0.0, 0.0, 1.0]])
    P = np.array([[rng.uniform(-0.5, 0.5) for _ in range(3)] for _ in range(1000)])
    n = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(1000)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    world_P = P @ M[:3, :3].T + M[:3, 3]
    world_n = n @ np.linalg.inv(M[:3, :3])
    world_n /= np.linalg.norm(world_n, axis=1, keepdims=True)
    want = vertex_lighting.light_points(state, mat, world_P, world_n, dtype=np.float64).front
    rgba = np.zeros((1000, 4), np.float32)
    vertex_lighting.light_points(state, mat, P.astype(np.float32), n.astype(np.float32),
                                 dtype=np.float32, block=64, threads=2, matrix=M,
                                 front=rgba[:, :3])
    assert np.abs(rgba[:, :3] - want).max() < 2e-5
    assert (rgba[:, 3] == 0).all()  # the view's other column untouched
