"""Colour material, the texture environment, the colour sum and fog (equation.py, numpy
backend, float64) against the independent transcription of OpenGL 2.1 (tests/gl_spec.py),
on random states, points, vertex colours, texels and fog settings."""

import dataclasses
import random
import zlib

import numpy as np
import pytest

import gl_spec
from classic_shading.addon.lighting import equation
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import (
    COLOR_MATERIAL_MODES,
    FOG_DISTANCES,
    FOG_MODES,
    TEXTURE_ENV_MODES,
    AlphaTest,
    Blend,
    ColorMaterial,
    Fog,
    Material,
    Texture,
)
from random_states import random_state, spec_lights

TOL = 1e-12  # float64 against float64: only rounding differs


def _eye_space(camera, P):
    M = np.asarray(camera.matrix_world, dtype=np.float64)
    return (P - M[:3, 3]) @ M[:3, :3]  # rigid camera: R^T (P - C)


def _ours(state, mat, P, n, vc, texel, fog_on):
    B = NumpyBackend(state, np.float64)
    eye = np.asarray(state.camera.location)
    v = (eye - P) / np.linalg.norm(eye - P, axis=1, keepdims=True)
    surface = equation.Surface(P=P, n=n, v=v, color=vc)
    fragment = equation.Fragment(
        texel=None if texel is None else (texel[:, :3], texel[:, 3]),
        distance=equation.fog_coordinate(B, P, state.fog.distance) if fog_on else None)
    c = equation.lit_color(B, state, mat, surface, fragment=fragment)
    return np.broadcast_to(np.asarray(c, float), P.shape)


def _spec(state, mat, P, n, vc, texel):
    return np.array([rgba[:3] for rgba in _spec_rgba(state, mat, P, n, vc, None, texel)])


def _spec_rgba(state, mat, P, n, vc, va, texel):
    """gl_spec's fragments (RGBA) of the points, one at a time; ``va``: the vertex colours'
    alphas (None: 1)."""
    cam, lm = state.camera, state.light_model
    spec_mat = dict(emission=mat.emission, ambient=mat.ambient, diffuse=mat.diffuse,
                    specular=mat.specular, shininess=mat.shininess)
    p_eye = _eye_space(cam, P)
    out = []
    for i in range(len(P)):
        m = spec_mat
        if mat.color_material is not None:
            alpha = 1.0 if va is None else va[i]
            m = gl_spec.color_material(spec_mat, list(vc[i]) + [alpha], mat.color_material.mode)
        pri, sec = gl_spec.gl_color(list(P[i]), list(n[i]), list(cam.location),
                                    list(cam.axis_z), spec_lights(state.lights), m,
                                    dict(ambient=lm.ambient, local_viewer=lm.local_viewer),
                                    phong=mat.specular_model == "PHONG")
        tex = None if mat.texture is None else dict(
            env_mode=mat.texture.env_mode, format=mat.texture.format,
            env_color=mat.texture.env_color)
        fog = None if state.fog is None else dataclasses.asdict(state.fog)
        out.append(gl_spec.fragment(pri, sec, gl_spec.lit_alpha(m), lm.color_control,
                                    None if texel is None else list(texel[i]), tex, fog,
                                    list(p_eye[i])))
    return out


def _case(rng, color_control, cm_mode=None, env_mode=None, fmt="RGBA", fog_mode=None,
          fog_distance="EYE_PLANE_ABSOLUTE"):
    state, mat = random_state(rng, rng.choice(["BLINN_PHONG", "PHONG"]),
                              local_viewer=rng.random() < 0.5, color_control=color_control)
    if cm_mode is not None:
        mat.color_material = ColorMaterial("Col", cm_mode)
    if env_mode is not None:
        mat.texture = Texture("T", env_mode=env_mode, format=fmt,
                              env_color=tuple(rng.uniform(-0.2, 1.2) for _ in range(4)))
    if fog_mode is not None:
        start = rng.uniform(0, 5)
        state.fog = Fog(fog_mode, density=rng.uniform(0, 0.6), start=start,
                        end=start + rng.choice([-1, 1]) * rng.uniform(0.5, 4),
                        color=tuple(rng.uniform(-0.2, 1.2) for _ in range(4)),
                        distance=fog_distance)
    state.validate()
    P = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(12)])
    n = np.array([[rng.uniform(-1, 1) for _ in range(3)] for _ in range(12)])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    vc = np.array([[rng.uniform(0, 1) for _ in range(3)] for _ in range(12)])
    texel = np.array([[rng.uniform(0, 1) for _ in range(4)] for _ in range(12)])
    return state, mat, P, n, vc, (texel if env_mode is not None else None)


CONTROLS = ["SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"]


def _worst_difference(params, make_case, fog=False):
    """The largest |ours - gl_spec| over 20 random cases ``make_case(rng)``, seeded by the
    test's ``params`` (each parameter set has its own fixed cases)."""
    rng = random.Random(zlib.crc32(repr(params).encode()))
    worst = 0.0
    for _ in range(20):
        state, mat, P, n, vc, texel = make_case(rng)
        got = _ours(state, mat, P, n, vc, texel, fog)
        worst = max(worst, np.abs(got - _spec(state, mat, P, n, vc, texel)).max())
    return worst


@pytest.mark.parametrize("mode", COLOR_MATERIAL_MODES)
@pytest.mark.parametrize("color_control", CONTROLS)
def test_color_material_against_gl_spec(mode, color_control):
    worst = _worst_difference((mode, color_control),
                              lambda rng: _case(rng, color_control, cm_mode=mode))
    assert worst < TOL, worst


@pytest.mark.parametrize("env_mode", TEXTURE_ENV_MODES)
@pytest.mark.parametrize("fmt", ["RGB", "RGBA"])
@pytest.mark.parametrize("color_control", CONTROLS)
def test_texture_environment_and_color_sum_against_gl_spec(env_mode, fmt, color_control):
    def case(rng):
        state, mat, P, n, vc, texel = _case(rng, color_control, env_mode=env_mode, fmt=fmt)
        if fmt == "RGB":
            texel[:, 3] = 1.0  # an RGB texture's alpha is 1 (what the sampler gives)
        return state, mat, P, n, vc, texel

    worst = _worst_difference((env_mode, fmt, color_control), case)
    assert worst < TOL, worst


@pytest.mark.parametrize("fog_mode", FOG_MODES)
@pytest.mark.parametrize("distance", FOG_DISTANCES)
def test_fog_after_texture_and_color_sum_against_gl_spec(fog_mode, distance):
    worst = _worst_difference(
        (fog_mode, distance),
        lambda rng: _case(rng, rng.choice(CONTROLS), cm_mode=rng.choice([None, "DIFFUSE"]),
                          env_mode=rng.choice([None, "MODULATE", "ADD"]), fog_mode=fog_mode,
                          fog_distance=distance),
        fog=True)
    assert worst < TOL, worst


def test_fog_moves_the_color_towards_the_fog_color():
    # hand-worked: EXP fog, density ln 2 / 5, a fragment 5 units in front: f = 1/2
    rng = random.Random(1)
    state, mat, P, n, vc, _ = _case(rng, "SINGLE_COLOR")
    state.fog = Fog("EXP", density=np.log(2.0) / 5.0, color=(1.0, 0.0, 0.5, 1.0))
    B = NumpyBackend(state, np.float64)
    P = np.array([[0.0, 0.0, 0.0]])  # the camera is at (0, -5, 0), looking down +Y
    c = equation.fog_coordinate(B, P, "EYE_PLANE_ABSOLUTE")
    assert np.allclose(c, 5.0, atol=TOL, rtol=0)
    fogged = equation.finish(B, (0.2, 0.4, 0.6), None, True, fog=state.fog,
                             fragment=equation.Fragment(distance=c))
    assert np.allclose(fogged, [0.6, 0.2, 0.55], atol=TOL, rtol=0)


def test_fog_pruning_rules():
    assert not equation.fog_needed(None)
    assert not equation.fog_needed(Fog("EXP", density=0.0))
    assert not equation.fog_needed(Fog("EXP2", density=0.0))
    assert equation.fog_needed(Fog("EXP", density=1e-6))
    linear = Fog("LINEAR", start=10.0, end=20.0)
    assert not equation.fog_needed(linear, max_distance=9.5)  # f = 1 everywhere
    assert equation.fog_needed(linear, max_distance=10.5)
    assert equation.fog_needed(linear)  # no bound known: kept
    assert equation.fog_needed(Fog("LINEAR", start=20.0, end=10.0), max_distance=5.0)


def _refused_without(what, call, **options):
    """``call`` (an equation entry point) raises naming ``what`` for a material whose
    ``options`` need it, on a surface given none."""
    state, mat, P, n, vc, _ = _case(random.Random(2), "SINGLE_COLOR", **options)
    with pytest.raises(ValueError, match=what):
        call(NumpyBackend(state, np.float64), state, mat, equation.Surface(P=P, n=n, v=n))


def test_a_textured_material_needs_its_texel():
    _refused_without("texel", equation.lit_color, env_mode="MODULATE")


def test_color_material_needs_the_vertex_color():
    _refused_without("vertex colour", equation.shade, cm_mode="DIFFUSE")


def test_color_material_keeps_terms_a_zero_material_color_would_prune():
    # the material's diffuse is black, but the vertex colour replaces it: the diffuse term stays
    rng = random.Random(4)
    state, mat, P, n, vc, _ = _case(rng, "SINGLE_COLOR", cm_mode="DIFFUSE")
    mat.diffuse = (0.0, 0.0, 0.0, 1.0)
    got = _ours(state, mat, P, n, vc, None, False)
    assert np.abs(got - _spec(state, mat, P, n, vc, None)).max() < TOL


def test_flat_color_material_takes_the_face_value_by_its_rule():
    """mesh_geometry.face_values: a quad and a triangle, corner colours by hand."""
    from classic_shading.addon.lighting import mesh_geometry as mg

    poly = mg.PolyMesh(positions=np.zeros((5, 3)), loop_start=np.array([0, 4]),
                       loop_total=np.array([4, 3]), corner_vert=np.array([0, 1, 2, 3, 1, 4, 2]))
    arrays = mg.MeshArrays("M", poly, np.zeros((7, 3)), np.zeros(2, np.int64),
                           np.zeros((0, 3), np.int64), np.zeros(0, np.int64), np.eye(4))
    corner = np.array([[0.1, 0.0, 0.0], [0.3, 0.2, 0.0], [0.5, 0.4, 0.0], [0.7, 0.6, 0.0],
                       [1.0, 0.0, 0.5], [0.0, 1.0, 0.5], [0.5, 0.5, 0.2]])
    # CENTER: the mean of the corners, (0.1 + 0.3 + 0.5 + 0.7) / 4 = 0.4, ...
    assert np.allclose(mg.face_values(arrays, "CENTER", corner),
                       [[0.4, 0.3, 0.0], [0.5, 0.5, 0.4]], atol=TOL, rtol=0)
    # PROVOKING: the last corner of each polygon (OpenGL's provoking vertex)
    assert np.allclose(mg.face_values(arrays, "PROVOKING", corner), corner[[3, 6]], atol=TOL,
                       rtol=0)


@pytest.mark.parametrize("cm_mode", COLOR_MATERIAL_MODES)
def test_the_float32_bake_lights_vertex_colors_and_linked_lights(cm_mode):
    """vertex_lighting.light_points (the recorded float32 program, in blocks) with vertex
    colours and a subset of the lights, against the float64 equation: within float32's
    rounding of a few dozen steps on colours <= 1 (64 u per sum, 1e-5)."""
    from classic_shading.addon.lighting.vertex_lighting import light_points

    rng = random.Random(zlib.crc32(cm_mode.encode()))
    state, mat, P, n, vc, _ = _case(rng, "SEPARATE_SPECULAR_COLOR", cm_mode=cm_mode)
    P = np.repeat(P, 300, axis=0)  # past one block of the bake
    n, vc = np.repeat(n, 300, axis=0), np.repeat(vc, 300, axis=0)
    lights = state.lights[:1]
    got = light_points(state, mat, P, n, dtype=np.float32, block=1024, color=vc,
                       lights=lights)
    B = NumpyBackend(state, np.float64)
    eye = np.asarray(state.camera.location)
    v = (eye - P) / np.linalg.norm(eye - P, axis=1, keepdims=True)
    want_p, want_s = equation.shade(B, state, mat, equation.Surface(P=P, n=n, v=v, color=vc),
                                    lights=lights)
    want_p = np.clip(np.broadcast_to(np.asarray(want_p, float), P.shape), 0, 1)
    want_s = np.clip(np.broadcast_to(np.asarray(want_s, float), P.shape), 0, 1)
    assert np.abs(got.front - want_p).max() < 1e-5
    assert np.abs(got.specular - want_s).max() < 1e-5
    # and with every light (the default), the float64 equation's colours with every light
    every = light_points(state, mat, P, n, dtype=np.float32, color=vc)
    all_p, _ = equation.shade(B, state, mat, equation.Surface(P=P, n=n, v=v, color=vc))
    all_p = np.clip(np.broadcast_to(np.asarray(all_p, float), P.shape), 0, 1)
    assert np.abs(every.front - all_p).max() < 1e-5


# --- version 3: the fragment's alpha, the alpha test and blending ------------------------------

ALPHA_FUNCS_ = ["NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS"]


def _alpha_case(rng, func, blend, env_mode, fmt, cm_mode):
    """A random material with alpha test ``func`` (None: off) and ``blend``, its fragments'
    vertex alphas (some outside [0, 1]: clamped) and what is behind them."""
    state, mat, P, n, vc, texel = _case(rng, rng.choice(CONTROLS), cm_mode=cm_mode,
                                        env_mode=env_mode, fmt=fmt)
    mat.diffuse = tuple(mat.diffuse[:3]) + (rng.uniform(-0.2, 1.2),)
    va = np.array([rng.uniform(-0.2, 1.2) for _ in range(len(P))])
    if texel is not None and fmt == "RGB":
        texel[:, 3] = 1.0
    behind = np.array([[rng.uniform(0, 1) for _ in range(3)] for _ in range(len(P))])
    if func is not None:
        # ref: a value of its own, or exactly one fragment's alpha (EQUAL and the <=, >= ties)
        mat.alpha_test = AlphaTest(func, rng.choice([rng.uniform(-0.3, 1.3), None]))
    mat.blend = Blend() if blend else None
    return state, mat, P, n, vc, va, texel, behind


def _composited(state, mat, P, n, vc, va, texel, behind):
    """(ours, gl_spec's) colour of each fragment drawn over ``behind``."""
    spec = _spec_rgba(state, mat, P, n, vc, va, texel)
    if mat.alpha_test is not None and mat.alpha_test.ref is None:
        mat.alpha_test.ref = spec[0][3]  # a tie at fragment 0, exactly
    want = []
    for rgba, dst in zip(spec, behind):
        if mat.alpha_test is not None and not gl_spec.alpha_test(
                mat.alpha_test.func, mat.alpha_test.ref, rgba[3]):
            want.append(list(dst))  # the fragment is discarded
        elif mat.blend is not None:
            want.append(gl_spec.blend(rgba, list(dst) + [1.0])[:3])
        else:
            want.append(rgba[:3])
    B = NumpyBackend(state, np.float64)
    eye = np.asarray(state.camera.location)
    v = (eye - P) / np.linalg.norm(eye - P, axis=1, keepdims=True)
    surface = equation.Surface(P=P, n=n, v=v, color=vc, alpha=va)
    fragment = equation.Fragment(texel=None if texel is None else (texel[:, :3], texel[:, 3]))
    color = np.broadcast_to(np.asarray(equation.lit_color(B, state, mat, surface,
                                                          fragment=fragment), float), P.shape)
    weight = np.broadcast_to(np.asarray(equation.material_coverage(B, mat, surface, fragment),
                                        float), len(P))[:, None]
    return color * weight + behind * (1.0 - weight), np.array(want)


@pytest.mark.parametrize("env_mode", TEXTURE_ENV_MODES)
@pytest.mark.parametrize("fmt", ["RGB", "RGBA"])
@pytest.mark.parametrize("cm_mode", [None, "AMBIENT_AND_DIFFUSE", "DIFFUSE", "AMBIENT"])
def test_texture_environment_alpha_rules_against_gl_spec(env_mode, fmt, cm_mode):
    """Every environment's alpha rule, on the diffuse alpha or the vertex colour's (colour
    material), as GL 2.1 defines it: drawn blended over a random colour, so that the
    fragment's alpha is what shows."""
    rng = random.Random(zlib.crc32(repr((env_mode, fmt, cm_mode)).encode()))
    worst = 0.0
    for _ in range(20):
        ours, want = _composited(*_alpha_case(rng, None, True, env_mode, fmt, cm_mode))
        worst = max(worst, np.abs(ours - want).max())
    assert worst < TOL, worst


@pytest.mark.parametrize("func", ALPHA_FUNCS_)
@pytest.mark.parametrize("blend", [False, True])
def test_alpha_test_and_blending_against_gl_spec(func, blend):
    """glAlphaFunc's eight functions (ref clamped to [0, 1]; ties at a fragment's own
    alpha), with and without blending, on textured, colour-material and plain materials."""
    rng = random.Random(zlib.crc32(repr((func, blend)).encode()))
    worst, passed, failed = 0.0, 0, 0
    for _ in range(30):
        case = _alpha_case(rng, func, blend, rng.choice([None, "MODULATE", "REPLACE"]),
                           "RGBA", rng.choice([None, "DIFFUSE"]))
        ours, want = _composited(*case)
        worst = max(worst, np.abs(ours - want).max())
        drawn = np.abs(want - case[-1]).max(axis=1) > 0
        passed, failed = passed + int(drawn.sum()), failed + int((~drawn).sum())
    assert worst < TOL, worst
    if func not in ("NEVER", "ALWAYS"):  # the cases reach both sides of the test
        assert passed > 20 and failed > 20, (passed, failed)


def test_alpha_needs_nothing_where_unused_and_is_folded_where_constant():
    """Left out where the scene does not need it: no alpha test and no blend give coverage
    1.0 (a constant: no tree node); a constant diffuse alpha folds the test to 0 or 1."""
    rng = random.Random(5)
    state, mat, P, n, vc, _ = _case(rng, "SINGLE_COLOR")
    B = NumpyBackend(state, np.float64)
    surface = equation.Surface(P=P, n=n, v=n)
    assert equation.material_coverage(B, mat, surface) == 1.0
    mat.diffuse = (0.5, 0.5, 0.5, 0.3)
    mat.alpha_test = AlphaTest("GREATER", 0.5)
    assert equation.material_coverage(B, mat, surface) == 0.0
    mat.alpha_test = AlphaTest("LESS", 2.0)  # ref clamped to 1: 0.3 < 1 passes
    assert equation.material_coverage(B, mat, surface) == 1.0
    mat.blend = Blend()
    assert equation.material_coverage(B, mat, surface) == 0.3


def test_vertex_alpha_is_needed_where_color_material_gives_it():
    state, mat, P, n, vc, _ = _case(random.Random(6), "SINGLE_COLOR", cm_mode="DIFFUSE")
    mat.blend = Blend()
    with pytest.raises(ValueError) as info:
        equation.material_coverage(NumpyBackend(state, np.float64), mat,
                                   equation.Surface(P=P, n=n, v=n, color=vc))
    assert str(info.value) == (f"material {mat.name!r} takes its alpha from the vertex colour: "
                               "the surface needs the vertex colour's alpha")


def test_a_textured_alpha_needs_the_texel_and_an_unknown_alpha_function_is_named():
    """Refused with what is missing, not an AttributeError or TypeError from deeper down: a
    textured material's fragment alpha without a fragment, or one without its texel."""
    B = NumpyBackend(None, np.float64)
    mat = Material("Glass", texture=Texture("T", env_mode="MODULATE", format="RGBA"),
                   blend=Blend())
    for fragment in (None, equation.Fragment(texel=None, distance=np.ones(2))):
        with pytest.raises(ValueError) as info:
            equation.fragment_alpha(B, mat, np.full(2, 0.5), fragment)
        assert str(info.value) == "a textured material needs the texel of each fragment"
    with pytest.raises(ValueError) as info:
        equation.alpha_test(B, "GREATER_THAN", 0.5, np.full(2, 0.5))
    assert str(info.value) == "unknown alpha function 'GREATER_THAN'"
