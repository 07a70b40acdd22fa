"""What a pruned tree leaves out (issue 6), decided once in equation.py: the view vector where
no term uses it, the normalization of a unit direction, and the clamp where the colour is
proved inside [0, 1]; the full tree ("show every term") keeps everything and renders the
same."""

import math
import random

import numpy as np
import pytest

from classic_shading.addon.lighting import equation
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import Camera, Light, LightingState, LightModel, Material
from classic_shading.addon.trees import light_groups
from classic_shading.node_groups.node_backend import generated
from harness import measure
from scenes import builders as scenes


def _camera():
    M = ((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, -5.0), (0.0, 1.0, 0.0, 0.0),
         (0.0, 0.0, 0.0, 1.0))
    return Camera("Camera", M, (-0.36, 0.36, -0.36, 0.36))


def _random_state(rng, top):
    lights = []
    for i in range(rng.randint(1, 4)):
        kind = rng.choice(["DIRECTIONAL", "POINT", "SPOT"])
        col = lambda: tuple(rng.uniform(0.0, top) for _ in range(3)) + (1.0,)  # noqa: E731
        lights.append(Light(
            f"L{i}", kind, ambient=col(), diffuse=col(), specular=col(),
            position=tuple(rng.uniform(-3, 3) for _ in range(3)),
            direction=tuple(rng.uniform(-1, 1) for _ in range(3)),
            spot_direction=tuple(rng.uniform(-1, 1) for _ in range(3)),
            spot_cutoff=rng.choice([180.0, 30.0, 90.0]), spot_exponent=rng.choice([0.0, 4.0]),
            constant_attenuation=rng.choice([1.0, 0.5, 2.0]),
            linear_attenuation=rng.choice([0.0, 0.3]),
            quadratic_attenuation=rng.choice([0.0, 0.1])))
    col = lambda: tuple(rng.uniform(0.0, 1.0) for _ in range(3)) + (1.0,)  # noqa: E731
    mat = Material("M", emission=tuple(rng.uniform(0, 0.1) for _ in range(3)) + (1.0,),
                   ambient=col(), diffuse=col(), specular=col(),
                   shininess=rng.choice([0.0, 1.0, 10.0, 128.0, 500.0]),
                   specular_model=rng.choice(["BLINN_PHONG", "PHONG"]))
    model = LightModel(ambient=tuple(rng.uniform(0, 0.2) for _ in range(3)) + (1.0,),
                       local_viewer=rng.random() < 0.5,
                       color_control=rng.choice(["SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"]))
    return LightingState(lights, [mat], model, _camera()).validate(), mat


def test_the_bound_holds_in_float32_wherever_it_drops_the_clamp():
    """Wherever color_bounds lets the clamp go, the unclamped float32 colour of random
    points, normals and lights stays inside [0, 1]; and the bound is never below what the
    float64 equation reaches."""
    rng = random.Random(6)
    gen = np.random.default_rng(6)
    proved = 0
    for trial in range(300):
        state, mat = _random_state(rng, top=rng.choice([0.05, 0.15, 0.6]))
        bounds = equation.color_bounds(state, mat)
        P = gen.uniform(-2, 2, (2000, 3))
        n = gen.normal(size=(2000, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        v = np.asarray(state.camera.location) - P
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        for dtype in (np.float32, np.float64):
            B = NumpyBackend(state, dtype)
            s = equation.Surface(P=P.astype(dtype), n=n.astype(dtype), v=v.astype(dtype))
            primary, secondary = equation.shade(B, state, mat, s)
            primary = np.broadcast_to(np.asarray(primary, np.float64), P.shape)
            secondary = np.zeros(3) if secondary is None else \
                np.broadcast_to(np.asarray(secondary, np.float64), P.shape)
            assert (primary.max(axis=0) <= np.asarray(bounds.primary) * (1 + 1e-4) + 1e-7).all()
            assert (secondary.max(axis=0) <= np.asarray(bounds.secondary) * (1 + 1e-4)
                    + 1e-7).all()
            color = primary + secondary
            assert np.abs(color).max() <= bounds.magnitude * (1 + 1e-4) + 1e-7
            if equation._below(bounds.primary, 1.0) and equation._below(
                    tuple(p + s for p, s in zip(bounds.primary, bounds.secondary)), 1.0) \
                    and bounds.nonnegative:
                proved += dtype is np.float32
                assert color.min() >= 0.0 and color.max() <= 1.0, (trial, color.max())
    assert proved >= 30, proved  # the fuzz exercises the proof, not only its refusals


class Recording:
    """A backend that records the clamps asked of it."""

    def __init__(self):
        self.calls = []

    def clamp01(self, x):
        self.calls.append("clamp01")
        return x

    def add(self, a, b):
        return a

    def maximum(self, a, b):
        self.calls.append("max")
        return a

    def minimum(self, a, b):
        self.calls.append("min")
        return a

    def neg(self, a):
        return a


def test_finish_leaves_out_only_the_clamps_the_bounds_prove_idle():
    dim = Light("Sun", "DIRECTIONAL", diffuse=(0.5, 0.5, 0.5, 1), specular=(0.3, 0.3, 0.3, 1))
    mat = Material("M", ambient=(0, 0, 0, 1), diffuse=(0.8, 0.8, 0.8, 1),
                   specular=(0.5, 0.5, 0.5, 1), shininess=10.0)
    state = LightingState([dim], [mat], LightModel(ambient=(0, 0, 0, 1)), _camera())
    b = equation.color_bounds(state, mat)
    assert b.nonnegative and b.primary == pytest.approx((0.55, 0.55, 0.55))
    B = Recording()
    equation.finish(B, "p", None, True, b)
    assert B.calls == []
    equation.finish(B, "p", None, True, None)  # no bounds: OpenGL's clamp
    assert B.calls == ["clamp01"]
    # a brighter light: 0.8 + 0.5 > 1, the clamp stays
    bright = Light("Sun", "DIRECTIONAL", diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1))
    state = LightingState([bright], [mat], LightModel(ambient=(0, 0, 0, 1)), _camera())
    B = Recording()
    equation.finish(B, "p", None, True, equation.color_bounds(state, mat))
    assert B.calls == ["clamp01"]
    # a light without constant attenuation (k_c = 0) has no bound near the light
    near = Light("Lamp", "POINT", diffuse=(0.1, 0.1, 0.1, 1), specular=(0, 0, 0, 1),
                 constant_attenuation=0.0, quadratic_attenuation=1.0)
    state = LightingState([near], [mat], LightModel(ambient=(0, 0, 0, 1)), _camera())
    B = Recording()
    equation.finish(B, "p", None, True, equation.color_bounds(state, mat))
    assert B.calls == ["clamp01"]
    # a negative coefficient: no proof of >= 0
    neg = Material("N", emission=(-0.1, 0, 0, 1), ambient=(0, 0, 0, 1),
                   diffuse=(0.1, 0.1, 0.1, 1))
    state = LightingState([dim], [neg], LightModel(ambient=(0, 0, 0, 1)), _camera())
    B = Recording()
    equation.finish(B, "p", None, True, equation.color_bounds(state, neg))
    assert B.calls == ["clamp01"]
    # HDR: the +-CONST_LIMIT limit goes where the magnitude is bounded, stays otherwise
    B = Recording()
    equation.finish(B, "p", None, False, equation.color_bounds(state, neg))
    assert B.calls == []
    state = LightingState([near], [mat], LightModel(ambient=(0, 0, 0, 1)), _camera())
    equation.finish(B, "p", None, False, equation.color_bounds(state, mat))
    assert B.calls == []  # 0.08 / ATTENUATION_FLOOR = 8e28: inside float32's range still
    blinding = Light("Lamp", "POINT", diffuse=(1e9, 1e9, 1e9, 1), specular=(0, 0, 0, 1),
                     constant_attenuation=0.0, quadratic_attenuation=1.0)
    state = LightingState([blinding], [mat], LightModel(ambient=(0, 0, 0, 1)), _camera())
    equation.finish(B, "p", None, False, equation.color_bounds(state, mat))
    assert B.calls == ["min", "max"]


def test_the_view_vector_is_made_only_when_a_term_uses_it():
    asked = []

    class Counting(NumpyBackend):
        def eye_axis(self):
            asked.append("eye")
            return super().eye_axis()

    matte = Material("M", diffuse=(0.5, 0.5, 0.5, 1), specular=(0, 0, 0, 1))
    state = LightingState([Light("Sun", "DIRECTIONAL")], [matte], LightModel(), _camera())
    P, n = np.zeros((4, 3)), np.tile([0.0, 0.0, 1.0], (4, 1))
    made = []
    equation.shade(Counting(state), state, matte, equation.Surface(
        P=P, n=n, v=lambda: made.append("v") or n))
    assert asked == [] and made == []
    shiny = Material("S", specular=(1, 1, 1, 1), shininess=10.0)
    state = LightingState([Light("Sun", "DIRECTIONAL")], [shiny], LightModel(), _camera())
    equation.shade(Counting(state), state, shiny, equation.Surface(P=P, n=n, v=n))
    assert asked == ["eye"]


def _one_sun(bpy, diffuse=(0.7, 0.5, 0.3, 1.0), light_diffuse=(1.0, 1.0, 1.0, 1.0)):
    scenes.clear()
    scenes.add_camera(resolution=(48, 48))
    mat = scenes.add_material("Matte", use=True, diffuse=diffuse,
                              ambient=(0.0, 0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0, 1.0))
    scenes.add_sphere(material=mat)
    scenes.add_light("Sun", "SUN", (0, 0, 5), rotation=(math.radians(40), 0.3, 0.0),
                     diffuse=light_diffuse, specular=(0.0, 0.0, 0.0, 1.0))
    bpy.context.scene.classic_shading.ambient = (0.0, 0.0, 0.0, 1.0)
    bpy.ops.classic_shading.update_materials()
    return bpy.context.scene, mat


def _generated(tree):
    """The extension's nodes of ``tree``, with the groups that materials share (each light's
    part and live values, the camera: ``light_groups.py``) opened in place: what the tree
    computes, as one list."""
    out = []
    for n in tree.nodes:
        if not generated(n):
            continue
        if n.bl_idname == "ShaderNodeGroup" and n.node_tree.get(light_groups.OWNER_KEY):
            out += _generated(n.node_tree)
        else:
            out.append(n)
    return out


def _drivers(tree):
    """The drivers of ``tree`` and of the shared groups it uses."""
    found = list(tree.animation_data.drivers) if tree.animation_data else []
    for n in tree.nodes:
        if n.bl_idname == "ShaderNodeGroup" and n.node_tree.get(light_groups.OWNER_KEY):
            found += _drivers(n.node_tree)
    return found


def test_one_sun_diffuse_tree_holds_only_what_it_needs_and_renders_as_the_full_one(bpy_clean):
    scene, mat = _one_sun(bpy_clean)
    nodes = _generated(mat.node_tree)
    kinds = sorted((n.bl_idname, getattr(n, "operation", "")) for n in nodes
                   if n.bl_idname not in ("NodeFrame",))
    assert kinds == sorted([
        ("ShaderNodeNewGeometry", ""), ("ShaderNodeMath", "MULTIPLY_ADD"),
        ("ShaderNodeVectorMath", "SCALE"), ("ShaderNodeCombineXYZ", ""),
        ("ShaderNodeGroup", ""), ("ShaderNodeGroup", ""), ("ShaderNodeEmission", ""),
        ("ShaderNodeOutputMaterial", "")] + [
        # the stored normal (Attribute, to world, normalized), or where none is stored the
        # renderer's (above): the one picked by its length, exactly (a sum of 0 and 1 times)
        ("ShaderNodeAttribute", ""), ("ShaderNodeVectorMath", "LENGTH"),
        ("ShaderNodeMath", "GREATER_THAN"), ("ShaderNodeMath", "MULTIPLY_ADD"),
        ("ShaderNodeVectorMath", "SCALE"), ("ShaderNodeVectorMath", "ADD"),
        ("ShaderNodeVectorTransform", ""), ("ShaderNodeVectorMath", "NORMALIZE"),
        ("ShaderNodeVectorMath", "SCALE"), ("ShaderNodeVectorMath", "SCALE"),
        ("ShaderNodeVectorMath", "ADD")]), kinds  # no camera axis, no clamp
    assert sorted(n.node_tree.name for n in nodes if n.bl_idname == "ShaderNodeGroup") == \
        ["Classic Diffuse", "Classic Directional Light"]
    # the sun's direction: its world matrix's Z column, which Cycles folds to a constant
    paths = sorted(v.targets[0].data_path for fc in _drivers(mat.node_tree)
                   for v in fc.driver.variables)
    assert paths == ["matrix_world[2][0]", "matrix_world[2][1]", "matrix_world[2][2]"]
    pruned = measure.render_exr(scene)
    mat.classic_shading.full_tree = True
    bpy_clean.ops.classic_shading.update_materials()
    full_kinds = [(n.bl_idname, getattr(n, "operation", "")) for n in _generated(mat.node_tree)]
    assert ("ShaderNodeVectorMath", "MINIMUM") in full_kinds  # the full tree shows the clamp
    full = measure.render_exr(scene)
    assert np.abs(full - pruned).max() <= 2e-6
    assert 0.05 < pruned[..., :3].max() <= 1.0


def test_a_bright_scene_keeps_its_clamp(bpy_clean):
    scene, mat = _one_sun(bpy_clean, diffuse=(1.0, 1.0, 1.0, 1.0),
                          light_diffuse=(3.0, 3.0, 3.0, 1.0))
    kinds = [(n.bl_idname, getattr(n, "operation", "")) for n in _generated(mat.node_tree)]
    assert ("ShaderNodeVectorMath", "MINIMUM") in kinds
    img = measure.render_exr(scene)
    assert img[..., :3].max() == pytest.approx(1.0)


def test_scaled_and_turned_lights_are_followed_without_rebuilding(bpy_clean):
    """The light and camera axes are their world matrices' Z columns (driven), normalized in
    the tree: a scaled light or camera shades as the state says."""
    from pixel_checks import check

    scene = scenes.three_lights_scene()
    scene.classic_shading.local_viewer = False  # the camera's axis is used too
    bpy_clean.ops.classic_shading.update_materials()
    objs = bpy_clean.data.objects
    objs["Spot"].scale = (2.0, 0.5, 3.0)
    objs["Sun"].scale = (1.0, 1.0, 0.25)
    objs["Sun"].rotation_euler = (math.radians(-20), math.radians(35), 0.4)
    objs["Camera"].scale = (1.5, 1.5, 1.5)
    check(scene, "scaled and turned lights, scaled camera")
