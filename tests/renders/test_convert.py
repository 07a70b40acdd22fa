"""Classic settings from Principled BSDF materials, Blender lights and the world.

The conversions are checked against values computed by hand (the computation is written
next to each expected value), and the "Match Cycles" convention against Cycles itself: a
matte plane rendered with Cycles' own Diffuse BSDF, then converted and rendered with the
classic tree, must give the same pixels.
"""

import math

import numpy as np
import pytest

from classic_shading.addon.interface import convert
from classic_shading.addon.lighting import conversion
from classic_shading.node_groups.node_backend import generated
from harness import measure, render_setup
from scenes import builders as scenes

pytestmark = pytest.mark.bpy


def approx(values, rel=1e-6, abs=1e-6):  # noqa: A002
    return pytest.approx(values, rel=rel, abs=abs)


def rgba(settings, key):
    return tuple(getattr(settings, key))


def node_material(bpy, name, shader="ShaderNodeBsdfPrincipled", **inputs):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    node = tree.nodes.new(shader)
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(node.outputs[0], out.inputs["Surface"])
    for key, value in inputs.items():
        node.inputs[key].default_value = value
    return mat


# --- the mappings by hand ----------------------------------------------------------------

def test_shininess_from_roughness_by_hand():
    # n = 2 / a^2 - 2 with a = r^2, i.e. n = 2 / r^4 - 2
    assert conversion.shininess_from_roughness(0.5) == pytest.approx(30.0)  # 2/0.0625 - 2
    assert conversion.shininess_from_roughness(1.0) == pytest.approx(0.0)  # 2/1 - 2
    assert conversion.shininess_from_roughness(0.8) == pytest.approx(2 / 0.4096 - 2)  # 2.8828
    assert conversion.shininess_from_roughness(0.2) == 128.0  # 2/0.0016 - 2 = 1248, clamped
    assert conversion.shininess_from_roughness(0.2, 2000.0) == pytest.approx(1248.0)
    assert conversion.shininess_from_roughness(0.0) == 128.0  # a mirror: the clamp
    # 2 / r^4 - 2 = 128 at r = (2/130)^(1/4) = 0.35218: the clamp starts there, continuously
    r = (2.0 / 130.0) ** 0.25
    assert conversion.shininess_from_roughness(r) == pytest.approx(128.0)
    assert conversion.shininess_from_roughness(r + 1e-3) < 128.0


def test_dielectric_f0_by_hand():
    assert conversion.dielectric_f0(1.5) == pytest.approx(0.04)  # (0.5/2.5)^2 * 2 * 0.5
    assert conversion.dielectric_f0(1.5, 1.0) == pytest.approx(0.08)  # level 1 doubles it
    assert conversion.dielectric_f0(1.45, 0.5) == pytest.approx((0.45 / 2.45) ** 2)


def test_principled_material_by_hand(bpy_clean):
    bpy = bpy_clean
    mat = node_material(bpy, "Painted", **{
        "Base Color": (0.8, 0.4, 0.2, 1.0), "Metallic": 0.25, "Roughness": 0.5, "IOR": 1.5,
        "Specular IOR Level": 0.5, "Specular Tint": (1.0, 1.0, 1.0, 1.0),
        "Emission Color": (1.0, 0.5, 0.0, 1.0), "Emission Strength": 2.0, "Alpha": 1.0})
    scenes.add_plane(material=mat)
    bpy.ops.classic_shading.convert_materials(scope="ALL")
    cs = mat.classic_shading
    # k_d = b (1 - m) = 0.75 (0.8, 0.4, 0.2) = (0.6, 0.3, 0.15); k_a = k_d
    assert rgba(cs, "diffuse") == approx((0.6, 0.3, 0.15, 1.0))
    assert rgba(cs, "ambient") == approx((0.6, 0.3, 0.15, 1.0))
    # F0 = 0.04; k_s = 0.75 * 0.04 + 0.25 b = 0.03 + (0.2, 0.1, 0.05) = (0.23, 0.13, 0.08)
    assert rgba(cs, "specular") == approx((0.23, 0.13, 0.08, 1.0))
    # r = 0.5: a = 0.25, n = 2 / 0.0625 - 2 = 30
    assert cs.shininess == pytest.approx(30.0)
    # e_m = (1, 0.5, 0) * 2
    assert rgba(cs, "emission") == approx((2.0, 1.0, 0.0, 1.0))
    # made classic, with a tree; the Principled BSDF is still there and converts again
    assert cs.use and any(generated(n) for n in mat.node_tree.nodes)
    cs.diffuse = (0.0, 0.0, 0.0, 1.0)
    bpy.ops.classic_shading.convert_materials(scope="ALL")
    assert rgba(cs, "diffuse") == approx((0.6, 0.3, 0.15, 1.0))


def test_principled_options_by_hand(bpy_clean):
    bpy = bpy_clean
    mat = node_material(bpy, "Metal", **{
        "Base Color": (0.9, 0.6, 0.3, 1.0), "Metallic": 1.0, "Roughness": 0.5,
        "Specular Tint": (1.0, 0.0, 0.0, 1.0)})
    scenes.add_plane(material=mat)
    bpy.ops.classic_shading.convert_materials(scope="ALL", ambient_factor=0.25,
                                              normalize_specular=True, make_classic=False)
    cs = mat.classic_shading
    assert not cs.use
    # a metal: k_d = 0, k_s = b (the tint only colours dielectric reflection)
    assert rgba(cs, "diffuse") == approx((0.0, 0.0, 0.0, 1.0))
    assert rgba(cs, "ambient") == approx((0.0, 0.0, 0.0, 1.0))
    # normalised: k_s = b (n + 8) / 8 = (0.9, 0.6, 0.3) * 38 / 8 = (4.275, 2.85, 1.425)
    assert rgba(cs, "specular") == approx((4.275, 2.85, 1.425, 1.0))
    # a dielectric with a red tint and transmission 0.5: k_d = b * 0.5, k_s = 0.04 * tint
    d = conversion.principled_to_classic((0.8, 0.8, 0.8), 0.0, 1.0, 1.5, 0.5, (1.0, 0.0, 0.0),
                                      transmission=0.5, ambient_factor=0.25)
    assert d["diffuse"] == approx((0.4, 0.4, 0.4, 1.0))
    assert d["ambient"] == approx((0.1, 0.1, 0.1, 1.0))
    assert d["specular"] == approx((0.04, 0.0, 0.0, 1.0))
    assert d["shininess"] == pytest.approx(0.0)


def test_diffuse_linked_and_viewport_materials(bpy_clean):
    bpy = bpy_clean
    diffuse = node_material(bpy, "Matte", "ShaderNodeBsdfDiffuse",
                            Color=(0.3, 0.5, 0.7, 1.0))
    linked = node_material(bpy, "Textured", **{"Base Color": (0.5, 0.5, 0.5, 1.0),
                                               "Metallic": 0.0, "Roughness": 1.0})
    rgb = linked.node_tree.nodes.new("ShaderNodeRGB")
    principled = next(n for n in linked.node_tree.nodes
                      if n.bl_idname == "ShaderNodeBsdfPrincipled")
    linked.node_tree.links.new(rgb.outputs[0], principled.inputs["Base Color"])
    plain = bpy.data.materials.new("Plain")  # no nodes: its viewport display values
    plain.diffuse_color = (0.2, 0.4, 0.6, 1.0)
    plain.metallic, plain.roughness = 0.5, 0.5
    plain.specular_intensity = 0.5
    if bpy.app.version >= (5, 0, 0) and plain.node_tree is not None:
        plain.node_tree.nodes.clear()

    warnings = []
    d, source = convert.material_classic_values(diffuse, warnings=warnings)
    assert source.startswith("Diffuse")
    assert d["diffuse"] == approx((0.3, 0.5, 0.7, 1.0)) and d["ambient"] == d["diffuse"]
    assert d["specular"] == approx((0.0, 0.0, 0.0, 1.0)) and d["shininess"] == 0.0
    assert warnings == []

    d, _ = convert.material_classic_values(linked, warnings=warnings)
    assert d["diffuse"] == approx((0.5, 0.5, 0.5, 1.0))  # the socket's own value
    assert len(warnings) == 1 and "Base Color is linked" in warnings[0]

    d, source = convert.material_classic_values(plain, warnings=[])
    assert source == "viewport display"
    # k_d = 0.5 (0.2, 0.4, 0.6); k_s = 0.5 * 0.04 + 0.5 (0.2, 0.4, 0.6); n = 30
    assert d["diffuse"] == approx((0.1, 0.2, 0.3, 1.0))
    assert d["specular"] == approx((0.12, 0.22, 0.32, 1.0))
    assert d["shininess"] == pytest.approx(30.0)


def test_lights_by_hand(bpy_clean):
    bpy = bpy_clean
    sun = scenes.add_light("Sun", "SUN", (0, 0, 5))
    sun.data.energy, sun.data.color = 3.0, (1.0, 0.5, 0.25)
    sun.data.specular_factor = 0.5
    point = scenes.add_light("Point", "POINT", (1, 0, 2))
    point.data.energy = 1000.0
    spot = scenes.add_light("Spot", "SPOT", (0, 1, 2))
    spot.data.energy, spot.data.diffuse_factor = 500.0, 0.5
    area = scenes.add_light("Area", "AREA", (0, 0, 2))
    area.data.energy = 100.0
    for obj in bpy.data.objects:
        obj.select_set(obj.name == "Sun")
    bpy.ops.classic_shading.convert_lights(scope="SELECTED")
    # only the selected Sun: I_d = c S / pi = (3/pi)(1, 0.5, 0.25), I_s = half of it
    s = 3.0 / math.pi
    assert rgba(sun.data.classic_shading, "diffuse") == approx((s, s / 2, s / 4, 1.0))
    assert rgba(sun.data.classic_shading, "specular") == approx((s / 2, s / 4, s / 8, 1.0))
    assert rgba(point.data.classic_shading, "diffuse") == approx((1.0, 1.0, 1.0, 1.0))

    bpy.ops.classic_shading.convert_lights(scope="ALL")
    pc = point.data.classic_shading
    p = 1000.0 / (4 * math.pi ** 2)  # 25.330296
    assert rgba(pc, "diffuse") == approx((p, p, p, 1.0))
    assert rgba(pc, "specular") == approx((p, p, p, 1.0))
    assert (pc.constant_attenuation, pc.linear_attenuation, pc.quadratic_attenuation) == \
        (0.0, 0.0, 1.0)
    q = 500.0 / (4 * math.pi ** 2)  # 12.665148, diffuse factor 0.5
    assert rgba(spot.data.classic_shading, "diffuse") == approx((q / 2, q / 2, q / 2, 1.0))
    assert rgba(spot.data.classic_shading, "specular") == approx((q, q, q, 1.0))
    a = 100.0 / math.pi ** 2  # 10.132118
    assert rgba(area.data.classic_shading, "diffuse") == approx((a, a, a, 1.0))
    assert area.data.classic_shading.quadratic_attenuation == 1.0

    bpy.ops.classic_shading.convert_lights(scope="ALL", convention="COLOR")
    assert rgba(pc, "diffuse") == approx((1.0, 1.0, 1.0, 1.0))
    assert rgba(sun.data.classic_shading, "specular") == approx((0.5, 0.25, 0.125, 1.0))
    assert (pc.constant_attenuation, pc.quadratic_attenuation) == (1.0, 0.0)
    bpy.ops.classic_shading.convert_lights(scope="ALL", convention="ENERGY", factor=0.01)
    assert rgba(pc, "diffuse") == approx((10.0, 10.0, 10.0, 1.0))  # 1000 * 0.01
    assert rgba(sun.data.classic_shading, "diffuse") == approx((0.03, 0.015, 0.0075, 1.0))


def test_lights_temperature_exposure_normalize(bpy_clean):
    bpy = bpy_clean
    area = scenes.add_light("Area", "AREA", (0, 0, 2))
    d = area.data
    if not all(hasattr(d, key) for key in ("use_temperature", "exposure", "normalize")):
        pytest.skip(f"bpy {bpy.app.version_string} lights have no Temperature, Exposure, "
                    "Normalize")
    d.energy, d.exposure, d.shape, d.size, d.size_y = 100.0, 1.0, "RECTANGLE", 0.5, 0.2
    d.normalize = False
    d.use_temperature, d.temperature = True, 3000.0
    values = convert.light_classic_values(d)
    # P = 100 * 2^1 * (0.5 * 0.2) = 20; I = c * blackbody * 20 / pi^2
    t = tuple(d.temperature_color)
    assert values["diffuse"][:3] == approx(tuple(x * 20.0 / math.pi ** 2 for x in t))


def test_world_ambient_by_hand(bpy_clean):
    bpy = bpy_clean
    scene = bpy.context.scene
    world = bpy.data.worlds.new("Sky")
    scene.world = world
    render_setup.black_world(scene)  # gives it a Background node (4.2: use_nodes)
    bg = next(n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeBackground")
    bg.inputs["Color"].default_value = (0.1, 0.2, 0.3, 1.0)
    bg.inputs["Strength"].default_value = 2.0
    assert convert.world_ambient(world) == approx((0.2, 0.4, 0.6, 1.0))
    bpy.ops.classic_shading.convert_scene(convention="COLOR")
    assert rgba(scene.classic_shading, "ambient") == approx((0.2, 0.4, 0.6, 1.0))
    assert scene.classic_shading.clamp  # only matching Cycles turns clamping off
    bpy.ops.classic_shading.convert_scene()
    assert not scene.classic_shading.clamp


# --- "Match Cycles" against Cycles --------------------------------------------------------

MATCH_REL_TOL = 1e-5  # float32 arithmetic: measured 2e-7 (sun), 4.5e-7 (point, spot)
# Sources with a size: Cycles samples points on them, whose distance and angle differ by
# ~ size / distance ~ 7e-4 (a 1 mm square at 1.5) or ~ sin(35 deg) 0.1 deg = 1e-3 (a sun
# of 0.2 deg) from the centre's: measured 1.9e-5 to 3.5e-5 at 16 samples (a 1 cm square
# gives 8.5e-4 at 16 samples, 1.6e-4 at 256: that is sampling noise, not a bias).
FINITE_SOURCE_REL_TOL = 1e-4
SAMPLES = 16  # delta lights through a Diffuse BSDF are noiseless; 16 all the same


def _matte_scene(bpy, kind):
    """A 2 x 2 plane facing +Z, an orthographic camera above it, a Diffuse BSDF."""
    scenes.clear()
    cam = scenes.add_camera(location=(0.0, 0.0, 5.0), rotation=(0.0, 0.0, 0.0),
                            resolution=(24, 24))
    cam.data.type, cam.data.ortho_scale = "ORTHO", 2.4
    mat = node_material(bpy, "Matte", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.5, 0.3, 1.0))
    scenes.add_plane(size=2.0, material=mat)
    if kind == "SUN":
        light = scenes.add_light("Light", "SUN", (0, 0, 3),
                                 rotation=(math.radians(30), math.radians(-20), 0.0))
        light.data.angle, light.data.energy = 0.0, 2.0
    elif kind == "AREA":
        light = scenes.add_light("Light", "AREA", (0.2, 0.1, 1.5),
                                 rotation=(math.radians(10), 0.0, 0.0))
        light.data.size, light.data.energy = 0.001, 30.0
    else:
        light = scenes.add_light("Light", kind, (0.3, -0.2, 1.5))
        light.data.shadow_soft_size, light.data.energy = 0.0, 50.0
        if kind == "SPOT":
            light.data.spot_size, light.data.spot_blend = math.radians(150), 0.0
    light.data.color = (1.0, 0.9, 0.7)
    return bpy.context.scene, mat


@pytest.mark.parametrize("kind", ["SUN", "POINT", "SPOT", "AREA", "POINT-unnormalized",
                                  "SUN-unnormalized", "AREA-unnormalized"])
def test_match_cycles_renders_as_cycles_diffuse(bpy_clean, kind):
    """Cycles' Diffuse BSDF under one light, then the converted classic material (per pixel)
    under the converted light: the same EXR values. A plane lit by a sun (radiance constant:
    c S cos(30 deg) cos(20 deg) / pi) and by a point, spot and 1 mm area light 1.5 above it
    (radiance falling off with distance and angle across the plane)."""
    bpy = bpy_clean
    kind, _, unnormalized = kind.partition("-")
    scene, mat = _matte_scene(bpy, kind)
    if unnormalized:  # Normalize off: Cycles' power is per unit size (4 for a point light)
        data = bpy.data.lights["Light"]
        if not hasattr(data, "normalize"):
            pytest.skip(f"bpy {bpy.app.version_string} lights have no Normalize")
        data.normalize = False
        if kind == "SUN":  # x the disc's solid angle 2 pi (1 - cos 0.1 deg) = 9.57e-6
            data.angle, data.energy = math.radians(0.2), 2.0e5
        elif kind == "AREA":  # x the area 2e-6
            data.shape, data.size, data.size_y = "RECTANGLE", 0.002, 0.001
            data.energy = 1.5e7
    cycles = measure.render_exr(scene, engine="cycles", samples=SAMPLES)
    assert not mat.classic_shading.use
    bpy.ops.classic_shading.convert_scene(convention="CYCLES")
    assert mat.classic_shading.use and mat.classic_shading.mode == "PIXEL"
    classic = measure.render_exr(scene, engine="cycles", samples=SAMPLES)
    covered = (cycles[..., 3] > 0.999) & (classic[..., 3] > 0.999)
    assert covered.sum() >= 18 * 18
    a = cycles[covered][:, :3].astype(np.float64)
    b = classic[covered][:, :3].astype(np.float64)
    assert a.min() > 0.01  # lit everywhere (the spot's cone covers the plane)
    rel = float(np.max(np.abs(a - b) / a))
    print(f"\n{kind}{' Normalize off' if unnormalized else ''} (bpy {bpy.app.version_string}): "
          f"Cycles {a.min():.4f}..{a.max():.4f}, classic - Cycles: max relative {rel:.2e}")
    # by hand as well: (0.8, 0.5, 0.3)(1, 0.9, 0.7) 2 cos30 cos20 / pi
    if kind == "SUN" and not unnormalized:
        k = 2.0 * math.cos(math.radians(30)) * math.cos(math.radians(20)) / math.pi
        assert a[0] == approx((0.8 * k, 0.45 * k, 0.21 * k), rel=1e-5)
    finite = kind == "AREA" or (kind == "SUN" and unnormalized)
    assert rel <= (FINITE_SOURCE_REL_TOL if finite else MATCH_REL_TOL)


def _render_with_world(scene, color, strength, samples=SAMPLES):
    """render_exr's settings, but a uniform world of ``color`` x ``strength``."""
    import os
    import tempfile

    render_setup.configure(scene, "cycles", None, samples)
    bg = next(n for n in scene.world.node_tree.nodes if n.bl_idname == "ShaderNodeBackground")
    bg.inputs["Color"].default_value = tuple(color) + (1.0,)
    bg.inputs["Strength"].default_value = strength
    fd, path = tempfile.mkstemp(suffix=".exr")
    os.close(fd)
    try:
        render_setup.render_to(scene, path)
        return measure.read_exr(path)
    finally:
        os.remove(path)


def test_match_cycles_uniform_world_is_the_ambient(bpy_clean):
    """A uniform world W lights an unoccluded Diffuse BSDF of colour k_d with k_d W (the
    cosine-weighted hemisphere integrates to 1): (0.8, 0.5, 0.3)(0.3, 0.6, 0.9) 0.5 =
    (0.12, 0.15, 0.135). The conversion puts W into GL_LIGHT_MODEL_AMBIENT and k_a = k_d."""
    bpy = bpy_clean
    scene, mat = _matte_scene(bpy, "SUN")
    bpy.data.objects.remove(bpy.data.objects["Light"])
    cycles = _render_with_world(scene, (0.3, 0.6, 0.9), 0.5)
    bpy.ops.classic_shading.convert_scene(convention="CYCLES")
    assert rgba(scene.classic_shading, "ambient") == approx((0.15, 0.3, 0.45, 1.0))
    classic = _render_with_world(scene, (0.3, 0.6, 0.9), 0.5)
    covered = (cycles[..., 3] > 0.999) & (classic[..., 3] > 0.999)
    a = cycles[covered][:, :3].astype(np.float64)
    b = classic[covered][:, :3].astype(np.float64)
    assert a == approx(np.broadcast_to((0.12, 0.15, 0.135), a.shape), rel=1e-5)
    assert float(np.max(np.abs(a - b) / a)) <= MATCH_REL_TOL


def _textured_principled(bpy, image, metallic=0.25, interpolation="Closest", uv_node=True):
    mat = node_material(bpy, "Painted", **{"Base Color": (0.3, 0.3, 0.3, 1.0),
                                           "Metallic": metallic, "Roughness": 0.6})
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image, tex.interpolation, tex.extension = image, interpolation, "EXTEND"
    principled = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    tree.links.new(tex.outputs["Color"], principled.inputs["Base Color"])
    if uv_node:
        uv = tree.nodes.new("ShaderNodeUVMap")
        uv.uv_map = "UVMap"
        tree.links.new(uv.outputs["UV"], tex.inputs["Vector"])
    return mat


def test_an_image_texture_on_base_color_is_kept_as_the_texture(bpy_clean):
    bpy = bpy_clean
    image = scenes.code_image()
    mat = _textured_principled(bpy, image)
    warnings = []
    d, _ = convert.material_classic_values(mat, warnings=warnings)
    # base colour white: k_d = 1 x (1 - 0.25) = 0.75; k_a = k_d (ambient factor 1);
    # k_s = (1 - 0.25) 0.04 + 0.25 x 1 = 0.28 (white, not the socket's 0.3)
    assert d["diffuse"] == approx((0.75, 0.75, 0.75, 1.0)) and d["ambient"] == d["diffuse"]
    assert d["specular"] == approx((0.28, 0.28, 0.28, 1.0))
    assert d["texture"] == {"use": True, "image": image, "uv_map": "UVMap",
                            "env_mode": "MODULATE", "format": "RGB", "filter": "NEAREST",
                            "wrap": "CLAMP_TO_EDGE"}
    assert len(warnings) == 1 and "kept as the classic texture, MODULATE, UV map UVMap" in \
        warnings[0] and "its own value is used" not in warnings[0]
    convert.convert_materials([mat])
    t = mat.classic_shading.texture
    assert (t.use, t.image, t.uv_map, t.env_mode, t.filter, t.wrap) == \
        (True, image, "UVMap", "MODULATE", "NEAREST", "CLAMP_TO_EDGE")


def test_a_texture_through_a_mapping_is_not_taken(bpy_clean):
    bpy = bpy_clean
    mat = _textured_principled(bpy, scenes.code_image(), uv_node=False)
    tree = mat.node_tree
    tex = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeTexImage")
    mapping = tree.nodes.new("ShaderNodeMapping")
    tree.links.new(mapping.outputs[0], tex.inputs["Vector"])
    warnings = []
    d, _ = convert.material_classic_values(mat, warnings=warnings)
    assert "texture" not in d and "Base Color is linked; its own value is used" in warnings[0]


def test_a_converted_textured_scene_renders_its_texture(bpy_clean):
    """Converted, then rendered by Cycles: the texture's pixels against the float64
    reference (at Cycles' sample point, off triangle edges and texel boundaries)."""
    bpy = bpy_clean
    scene = scenes.fragment_scene("PIXEL", resolution=(64, 48))
    for obj in [o for o in bpy.data.objects if o.name.startswith("Grid ") and o.name != "Grid 0"]:
        bpy.data.objects.remove(obj)
    grid = bpy.data.objects["Grid 0"]
    grid.location = (0.0, 0.0, 0.0)
    scene.camera.location = (0.0, -3.5, 0.0)
    mat = _textured_principled(bpy, bpy.data.images["Codes"], interpolation="Linear")
    grid.data.materials[0] = mat
    bpy.ops.classic_shading.convert_materials(scope="ALL")
    assert mat.classic_shading.texture.use and mat.classic_shading.use
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    from fragment_checks import off_texel_boundaries, sample_point_tolerance

    sel = m.off_edges & at_sample.mask & off_texel_boundaries(scene, at_sample)
    err = np.abs(m.image[..., :3] - at_sample.color)[sel]
    spread = np.ptp(at_sample.color[sel], axis=0).max()  # the texture shows: not flat grey
    print(f"\nconverted textured Principled: {sel.sum()} px, max {err.max():.3g}, "
          f"colour spread {spread:.3g}")
    assert sel.sum() > 300 and err.max() <= sample_point_tolerance("PIXEL") and spread > 0.3


# --- version 3 and issue 23's "nothing dropped in silence", on materials as Blender's glTF
# importer sets them up (scenes/gltf_made.py writes the .gltf; bpy's own importer reads it) ----

def _imported(bpy, tmp_path, materials, colors=False):
    from scenes import gltf_made

    path = gltf_made.write(str(tmp_path / "made.gltf"), materials, colors=colors)
    bpy.ops.import_scene.gltf(filepath=path)
    return {m["name"]: bpy.data.materials[m["name"]] for m in materials}


def _converted(mat):
    warnings = []
    values, _ = convert.material_classic_values(mat, warnings=warnings)
    return values, warnings


DIELECTRIC = {"metallicFactor": 0.0, "roughnessFactor": 0.5}


def test_gltf_alpha_modes_become_the_alpha_test_and_blending(bpy_clean, tmp_path):
    from scenes import gltf_made

    codes = gltf_made.cutout_codes()
    mats = _imported(bpy_clean, tmp_path, [
        {"name": "Leaf", "alphaMode": "MASK", "alphaCutoff": 0.3,
         "pbrMetallicRoughness": dict(DIELECTRIC), "images": {"baseColorTexture": codes}},
        {"name": "Glass", "alphaMode": "BLEND",
         "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=[0.6, 0.8, 0.9, 0.4])},
        {"name": "Decal", "alphaMode": "BLEND", "images": {"baseColorTexture": codes},
         "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=[1.0, 1.0, 1.0, 0.75])},
        {"name": "Opaque", "images": {"baseColorTexture": codes},
         "pbrMetallicRoughness": dict(DIELECTRIC)}])
    leaf, warnings = _converted(mats["Leaf"])
    # MASK: the importer's 1 - (alpha < cutoff): kept where alpha >= cutoff, GL_GEQUAL
    assert leaf["alpha"] == {"test": True, "func": "GEQUAL", "ref": approx(0.3),
                             "blend": False}
    assert leaf["texture"]["format"] == "RGBA" and leaf["diffuse"][3] == 1.0
    assert sum("Alpha" in w for w in warnings) == 1 and "alpha mode MASK" in warnings[0]
    glass, warnings = _converted(mats["Glass"])
    assert glass["alpha"] == {"test": False, "blend": True} and "texture" not in glass
    assert glass["diffuse"] == approx((0.6, 0.8, 0.9, 0.4))
    assert any("Alpha is 0.4 (render method Blended): kept as blending" in w for w in warnings)
    decal, warnings = _converted(mats["Decal"])  # the importer's alpha factor: diffuse alpha
    assert decal["alpha"] == {"test": False, "blend": True}
    assert decal["texture"]["format"] == "RGBA" and decal["diffuse"][3] == approx(0.75)
    opaque, warnings = _converted(mats["Opaque"])  # OPAQUE: the image's alpha is not used
    assert opaque["alpha"] == {"test": False, "blend": False}
    assert opaque["texture"]["format"] == "RGB" and not any("Alpha" in w for w in warnings)
    # and made classic: the settings land on the material, its tree is a cut-out
    convert.convert_materials(list(mats.values()))
    alpha = mats["Leaf"].classic_shading.alpha
    assert (alpha.test, alpha.func, alpha.ref, alpha.blend) == (True, "GEQUAL", approx(0.3),
                                                                False)
    assert mats["Glass"].classic_shading.alpha.blend
    assert not mats["Opaque"].classic_shading.alpha.test


def test_alpha_clips_and_the_legacy_alpha_clip_blend_mode(bpy_clean):
    """A Math Greater Than (what Blender 4.2 makes of a legacy Blend Mode Alpha Clip:
    ``blend_method`` CLIP cannot be set any more, it reads back HASHED), Less Than or Round
    on the Alpha is the alpha test it computes; an unclipped image alpha is blended; an
    image's alpha that is not the Base Color's image is left out, and said so."""
    bpy = bpy_clean
    image = scenes.code_image()
    for op, func, ref in (("GREATER_THAN", "GREATER", 0.6), ("LESS_THAN", "LESS", 0.6),
                          ("ROUND", "GEQUAL", 0.5)):
        mat = _textured_principled(bpy, image)
        tree = mat.node_tree
        tex = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeTexImage")
        principled = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
        clip = tree.nodes.new("ShaderNodeMath")
        clip.operation = op
        clip.inputs[1].default_value = 0.6
        tree.links.new(tex.outputs["Alpha"], clip.inputs[0])
        tree.links.new(clip.outputs[0], principled.inputs["Alpha"])
        values, warnings = _converted(mat)
        assert values["alpha"] == {"test": True, "func": func, "ref": approx(ref),
                                   "blend": False}, op
        assert values["texture"]["format"] == "RGBA"
    mat = _textured_principled(bpy, image)
    tree = mat.node_tree
    tex = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeTexImage")
    principled = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    tree.links.new(tex.outputs["Alpha"], principled.inputs["Alpha"])
    mat.blend_method = "CLIP"
    assert mat.blend_method == "HASHED"  # 4.2+: no Alpha Clip blend mode to read
    values, warnings = _converted(mat)
    assert values["alpha"] == {"test": False, "blend": True}
    assert values["texture"]["format"] == "RGBA"
    assert any("the image 'Codes''s alpha (render method Dithered): kept as blending" in w
               for w in warnings)
    other = tree.nodes.new("ShaderNodeTexImage")
    other.image = bpy.data.images.new("Other", 2, 2, alpha=True)
    tree.links.new(other.outputs["Alpha"], principled.inputs["Alpha"])
    values, warnings = _converted(mat)
    assert values["alpha"] == {"test": False, "blend": False}
    assert values["texture"]["format"] == "RGB"
    assert sum("Alpha" in w for w in warnings) == 1
    assert any("the alpha of the image 'Other', which is not the Base Color's image" in w
               for w in warnings)


# Each input OpenGL 2.1 has no term for, as the glTF importer sets it up: (material, the
# words that must name it once, the words saying what is kept)
NAMED = [
    ("Mapped", "Normal is Normal Map, of the image", "kept instead: the mesh's own normals"),
    ("Mapped", "Roughness is linked; its own value is used", "a roughness map"),
    ("Mapped", "Metallic is linked; its own value is used", "a metallic map"),
    ("Mapped", "Emission Color is linked", "left out (black)"),
    ("Mapped", "Occlusion is", "kept instead: the ambient term, unoccluded"),
    ("Layers", "Coat Weight 0.5", "kept instead: the base layer alone"),
    ("Layers", "Sheen Weight", "kept instead: nothing (left out)"),
    ("Layers", "transmission 0.3", "diffuse weight (1 - t) = 0.7"),
    ("Layers", "Anisotropic 0.4", "kept instead: the isotropic Blinn-Phong highlight"),
    ("Layers", "Volume is Volume Absorption", "kept instead: the surface alone"),
    ("Bumped", "Normal is Bump", "kept instead: the mesh's own normals"),
    ("Bumped", "Displacement is Displacement", "kept instead: the mesh as it is"),
    ("Bumped", "Subsurface Weight 0.2", "kept instead: the Lambert diffuse term"),
    ("Bumped", "Thin Film Thickness 300", "kept instead: nothing (left out)"),
]


def _dropped_scene(bpy, tmp_path):
    from scenes import gltf_made

    codes = gltf_made.cutout_codes()
    mats = _imported(bpy, tmp_path, [
        {"name": "Mapped", "emissiveFactor": [1.0, 1.0, 1.0],
         "pbrMetallicRoughness": dict(DIELECTRIC), "images": {
             "normalTexture": codes, "metallicRoughnessTexture": codes,
             "emissiveTexture": codes, "occlusionTexture": codes}},
        {"name": "Layers", "pbrMetallicRoughness": dict(DIELECTRIC), "extensions": {
            "KHR_materials_clearcoat": {"clearcoatFactor": 0.5},
            "KHR_materials_sheen": {"sheenColorFactor": [0.5, 0.2, 0.1]},
            "KHR_materials_transmission": {"transmissionFactor": 0.3},
            "KHR_materials_volume": {"thicknessFactor": 0.2},
            "KHR_materials_anisotropy": {"anisotropyStrength": 0.4}}}])
    bumped = node_material(bpy, "Bumped", **{"Subsurface Weight": 0.2,
                                             "Thin Film Thickness": 300.0})
    tree = bumped.node_tree
    principled = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeBsdfPrincipled")
    bump, height = tree.nodes.new("ShaderNodeBump"), tree.nodes.new("ShaderNodeTexNoise")
    tree.links.new(height.outputs[0], bump.inputs["Height"])
    tree.links.new(bump.outputs[0], principled.inputs["Normal"])
    displace = tree.nodes.new("ShaderNodeDisplacement")
    tree.links.new(height.outputs[0], displace.inputs["Height"])
    out = next(n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial")
    tree.links.new(displace.outputs[0], out.inputs["Displacement"])
    scenes.add_plane("Bumped", location=(0.0, 0.0, -3.0), material=bumped)
    mats["Bumped"] = bumped
    return mats


def test_every_input_without_an_opengl_term_is_named_once_with_what_is_kept(bpy_clean,
                                                                            tmp_path):
    mats = _dropped_scene(bpy_clean, tmp_path)
    for name, mat in mats.items():
        _, warnings = _converted(mat)
        print(f"\n{name}:\n  " + "\n  ".join(warnings))
        for material, words, kept in NAMED:
            if material != name:
                continue
            hits = [w for w in warnings if words in w]
            assert len(hits) == 1, (words, warnings)
            assert kept in hits[0] and hits[0].startswith(f"{name}: "), hits[0]
        assert len(set(warnings)) == len(warnings)  # nothing said twice
    values, _ = _converted(mats["Mapped"])
    assert values["emission"] == (0.0, 0.0, 0.0, 1.0)  # not the socket's own white


def test_the_conversion_reports_name_them_in_the_operator_and_render_py(bpy_clean, tmp_path,
                                                                        capfd):
    """The operator's report (Blender prints it in the background) and render.py --convert's
    output each name every one of them once."""
    import pathlib
    import subprocess
    import sys

    bpy = bpy_clean
    _dropped_scene(bpy, tmp_path)
    scenes.add_camera()
    blend = tmp_path / "dropped.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    capfd.readouterr()
    bpy.ops.classic_shading.convert_scene()
    reported = capfd.readouterr().out
    root = pathlib.Path(__file__).parents[2]
    run = subprocess.run([sys.executable, str(root / "scripts" / "render.py"), str(blend),
                          "--convert", "--resolution", "16", "16", "--output",
                          str(tmp_path / "out.exr")], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    for text, prefix in ((reported, "Warning: "), (run.stderr, "render.py: warning: ")):
        for material, words, kept in NAMED:
            lines = [line for line in text.splitlines()
                     if line.startswith(f"{prefix}{material}: ") and words in line]
            assert len(lines) == 1 and kept in lines[0], (prefix, words, text[-3000:])


def _leaf_over_a_wall(bpy, tmp_path, leaf, colors=False):
    """A glTF quad "Leaf" (the glTF material ``leaf`` with an RGBA cut-out texture on Base
    Color; ``colors``: COLOR_0) imported before an opaque wall, lit by a sun, converted by
    convert_scene; returns (the imported materials, the scene)."""
    from scenes import gltf_made

    scenes.clear()
    mats = _imported(bpy, tmp_path, [dict(leaf, name="Leaf", images={
        "baseColorTexture": gltf_made.cutout_codes()})], colors=colors)
    wall = node_material(bpy, "Wall", **{"Base Color": (0.2, 0.6, 0.3, 1.0)})
    scenes.add_plane("Wall", location=(0.0, 2.0, 0.0), size=4.0, rotation=(math.pi / 2, 0, 0),
                     material=wall)
    scenes.add_camera(location=(0.0, -2.0, 0.0), resolution=(64, 64))
    scenes.add_light("Key", "SUN", (0.0, -3.0, 2.0), rotation=(1.2, 0.0, 0.3))
    bpy.ops.classic_shading.convert_scene()
    return mats, bpy.context.scene


def _against_the_reference(scene):
    """Cycles against the float64 reference at Cycles' sample point, off triangle edges,
    texel boundaries and cut edges: (the reference, pixels compared, those seen through a
    cut, the differences there)."""
    from fragment_checks import layers_agree, off_texel_boundaries

    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & \
        off_texel_boundaries(scene, at_sample) & layers_agree(scene, at_sample)
    cut = sel & (at_sample.layers[..., 1] >= 0)
    return at_sample, sel, cut, np.abs(m.image[..., :3] - at_sample.color)[sel]


def test_a_converted_gltf_cut_out_renders_as_the_reference(bpy_clean, tmp_path):
    """A glTF MASK material with an RGBA texture, converted and rendered by Cycles through
    the classic tree over an opaque plane: the cut texels show the plane (against the float64
    reference at Cycles' sample point, off edges, texel boundaries and cut edges)."""
    mats, scene = _leaf_over_a_wall(bpy_clean, tmp_path, {
        "alphaMode": "MASK", "alphaCutoff": 0.5, "pbrMetallicRoughness": dict(DIELECTRIC)})
    assert mats["Leaf"].classic_shading.alpha.test
    at_sample, sel, cut, err = _against_the_reference(scene)
    print(f"\nconverted glTF cut-out: {int(sel.sum())} px, {int(cut.sum())} cut, max "
          f"{err.max():.3g}")
    assert cut.sum() > 100 and (sel & ~cut).sum() > 100
    from fragment_checks import sample_point_tolerance

    assert err.max() <= sample_point_tolerance("PIXEL")


# --- Base Color as Blender's glTF importer builds it: baseColorTexture x COLOR_0 x
# baseColorFactor (its Mix and Math Multiply nodes; the factor nodes left out where 1) ------

TINT = [0.5, 0.25, 1.0]


def test_gltf_texture_times_factor_is_the_texture_and_the_factor_in_the_diffuse(bpy_clean,
                                                                                tmp_path):
    from scenes import gltf_made

    codes = gltf_made.cutout_codes()
    mats = _imported(bpy_clean, tmp_path, [
        {"name": "Plain", "pbrMetallicRoughness": dict(DIELECTRIC),
         "images": {"baseColorTexture": codes}},
        {"name": "Tinted", "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=TINT + [1]),
         "images": {"baseColorTexture": codes}},
        {"name": "TintedMetal", "pbrMetallicRoughness": {"baseColorFactor": TINT + [1],
                                                         "roughnessFactor": 0.5},
         "images": {"baseColorTexture": codes}},
        {"name": "Glowing", "emissiveFactor": [0.5, 0.2, 0.1],
         "pbrMetallicRoughness": dict(DIELECTRIC)},
        {"name": "GlowMap", "emissiveFactor": [0.5, 0.2, 0.1],
         "pbrMetallicRoughness": dict(DIELECTRIC), "images": {"emissiveTexture": codes}}])
    plain, _ = _converted(mats["Plain"])
    # the image alone: k_d = 1 x (1 - 0) = 1, k_s = F0 = 0.04
    assert plain["diffuse"] == approx((1.0, 1.0, 1.0, 1.0)) and "color_material" not in plain
    assert plain["specular"] == approx((0.04, 0.04, 0.04, 1.0))
    assert plain["texture"]["env_mode"] == "MODULATE" and plain["texture"]["format"] == "RGB"
    tinted, warnings = _converted(mats["Tinted"])
    # the importer's Mix (Multiply, factor 1) of the image and (0.5, 0.25, 1): GL_MODULATE
    # multiplies the lit colour by the texel, so k_d = k_a = (0.5, 0.25, 1) x (1 - 0)
    node = mats["Tinted"].node_tree.nodes["Principled BSDF"].inputs["Base Color"].links[0]
    assert node.from_node.bl_idname == "ShaderNodeMix"  # the setup under test
    assert tinted["diffuse"] == approx((0.5, 0.25, 1.0, 1.0)) and \
        tinted["ambient"] == tinted["diffuse"]
    assert tinted["specular"] == approx((0.04, 0.04, 0.04, 1.0))
    assert sum("Base Color" in w for w in warnings) == 1
    assert any("Base Color is the image" in w and "x (0.5, 0.25, 1)" in w and
               "kept as the classic texture, MODULATE" in w for w in warnings)
    assert not any("its own value is used" in w for w in warnings)
    metal, warnings = _converted(mats["TintedMetal"])
    # glTF's metallic 1 (its default): k_d = 0, k_s = m b = the factor, textured by MODULATE
    # under GL_SINGLE_COLOR (a metal's reflection is its base colour), which the message says
    assert metal["diffuse"] == approx((0.0, 0.0, 0.0, 1.0))
    assert metal["specular"] == approx((0.5, 0.25, 1.0, 1.0)) and "texture" in metal
    assert any("the specular is textured too under GL_SINGLE_COLOR" in w for w in warnings)
    glowing, warnings = _converted(mats["Glowing"])  # no texture: the factor, exact
    assert glowing["emission"] == approx((0.5, 0.2, 0.1, 1.0)) and not warnings
    glow_map, warnings = _converted(mats["GlowMap"])  # texture x factor: one colour in GL
    assert glow_map["emission"] == (0.0, 0.0, 0.0, 1.0)
    assert [w for w in warnings if "Emission" in w] == [
        w for w in warnings if "of the image" in w and "left out (black)" in w] != []


def test_gltf_color_0_is_color_material(bpy_clean, tmp_path):
    """COLOR_0 (a Color Attribute node naming no attribute on 4.2, an Attribute node naming
    "Color" on 5.3) becomes colour material naming the mesh's attribute: AMBIENT_AND_DIFFUSE
    (the Principled's diffuse and, through k_a = k_d, its world ambient follow the base
    colour); DIFFUSE with ambient factor 0; SPECULAR on a metal. The weights colour material
    cannot carry are named."""
    from scenes import gltf_made

    codes = gltf_made.cutout_codes()
    mats = _imported(bpy_clean, tmp_path, [
        {"name": "Painted", "pbrMetallicRoughness": dict(DIELECTRIC)},
        {"name": "Dimmed", "pbrMetallicRoughness": dict(DIELECTRIC,
                                                        baseColorFactor=[0.8, 0.8, 0.8, 1])},
        {"name": "Leafy", "alphaMode": "MASK", "alphaCutoff": 0.3,
         "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=TINT + [0.8]),
         "images": {"baseColorTexture": codes}},
        {"name": "Chrome", "pbrMetallicRoughness": {"roughnessFactor": 0.5}},
        {"name": "Smoked", "alphaMode": "BLEND",
         "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=[1, 1, 1, 0.5])}],
        colors=True)
    want = {"use": True, "attribute": "Color", "mode": "AMBIENT_AND_DIFFUSE"}
    painted, warnings = _converted(mats["Painted"])
    # base colour = COLOR_0 x 1: k_d = k_a = 1 x (1 - 0): glColor itself, exact; nothing left out
    assert painted["color_material"] == want and "texture" not in painted
    assert painted["diffuse"] == approx((1.0, 1.0, 1.0, 1.0))
    assert [w for w in warnings if "Base Color" in w] == [
        w for w in warnings if "kept as colour material AMBIENT_AND_DIFFUSE" in w and
        "left out" not in w] != []
    dimmed, warnings = _converted(mats["Dimmed"])
    # COLOR_0 x 0.8: GL puts glColor itself in k_d and k_a; the 0.8 is kept in the
    # material's own colours and named as left out
    assert dimmed["color_material"] == want and dimmed["diffuse"] == approx((0.8, 0.8, 0.8, 1))
    assert any("the diffuse weight (0.8, 0.8, 0.8) on it" in w and
               "the ambient weight (0.8, 0.8, 0.8) on it" in w for w in warnings)
    diffuse_only, _ = convert.material_classic_values(mats["Dimmed"], ambient_factor=0.0)
    assert diffuse_only["color_material"] == dict(want, mode="DIFFUSE")  # k_a = 0: exact
    leafy, warnings = _converted(mats["Leafy"])
    # texture x COLOR_0 x (0.5, 0.25, 1, 0.8), MASK 0.3: MODULATE RGBA of glColor's alpha by
    # the texel's, tested GEQUAL 0.3 / 0.8 = 0.375 (alpha x 0.8 >= 0.3)
    assert leafy["color_material"] == want
    assert leafy["texture"]["format"] == "RGBA" and leafy["texture"]["env_mode"] == "MODULATE"
    assert leafy["alpha"] == {"test": True, "func": "GEQUAL", "ref": approx(0.3 / 0.8),
                              "blend": False}
    assert any("folded into the reference (0.3 / 0.8)" in w for w in warnings)
    chrome, warnings = _converted(mats["Chrome"])
    # metallic 1 (glTF's default): no diffuse, k_s = COLOR_0 x 1: SPECULAR, exact
    assert chrome["color_material"] == dict(want, mode="SPECULAR")
    assert chrome["specular"] == approx((1.0, 1.0, 1.0, 1.0))
    assert any("colour material SPECULAR" in w and "left out" not in w for w in warnings)
    smoked, warnings = _converted(mats["Smoked"])
    # BLEND: alpha = COLOR_0's alpha x 0.5, where GL's lit alpha is glColor's alone
    assert smoked["alpha"] == {"test": False, "blend": True} and smoked["color_material"] == want
    assert any("kept as blending" in w and "the factor 0.5 on it is left out" in w
               for w in warnings)


def test_a_color_attribute_color_material_cannot_name_is_said(bpy_clean, tmp_path):
    """A colour attribute node naming an attribute the mesh lacks: no colour material (the
    update would refuse it), said with the mesh and the attribute; a Mix that is not a
    product (Mix at factor 0.5) is not read as one."""
    mats = _imported(bpy_clean, tmp_path, [
        {"name": "Missing", "pbrMetallicRoughness": dict(DIELECTRIC)},
        {"name": "Blended", "pbrMetallicRoughness": dict(DIELECTRIC,
                                                         baseColorFactor=[0.5, 0.5, 0.5, 1])}],
        colors=True)
    node = mats["Missing"].node_tree.nodes["Principled BSDF"].inputs["Base Color"].links[0]
    attribute = node.from_node
    if attribute.bl_idname == "ShaderNodeVertexColor":
        attribute.layer_name = "Paint"
    else:
        attribute.attribute_name = "Paint"
    values, warnings = _converted(mats["Missing"])
    assert "color_material" not in values
    assert any("'Paint' is not an attribute of the mesh (its colour attributes: Color)" in w
               and "left out (no colour material" in w for w in warnings)
    mix = mats["Blended"].node_tree.nodes["Principled BSDF"].inputs["Base Color"].links[0]
    mix.from_node.inputs[0].default_value = 0.5  # the Mix's Factor
    values, warnings = _converted(mats["Blended"])
    assert "color_material" not in values
    assert any("Base Color is linked; its own value is used" in w for w in warnings)


@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD", "FLAT"])
def test_a_converted_gltf_color_0_cut_out_renders_as_the_reference(bpy_clean, tmp_path, mode):
    """glTF's texture x COLOR_0 x factor, MASK (the importer's Mix Vertex Color, Color
    Factor, Mix Vertex Alpha, Alpha Factor and clip), converted and rendered by Cycles over
    an opaque plane, against the float64 reference at Cycles' sample point (off edges,
    texel boundaries and cut edges): the vertex colours, the texture and what is cut show."""
    from fragment_checks import sample_point_tolerance

    mats, scene = _leaf_over_a_wall(bpy_clean, tmp_path, {
        "alphaMode": "MASK", "alphaCutoff": 0.2,
        "pbrMetallicRoughness": dict(DIELECTRIC, baseColorFactor=[1, 1, 1, 0.8])}, colors=True)
    cs = mats["Leaf"].classic_shading
    assert cs.color_material.use and cs.texture.use and cs.alpha.test
    assert cs.alpha.ref == approx(0.2 / 0.8)
    cs.mode = mode
    bpy_clean.ops.classic_shading.update_materials()
    at_sample, sel, cut, err = _against_the_reference(scene)
    leaf = sel & ~cut & (at_sample.triangle < 2)  # the leaf's own quad, drawn
    spread = np.ptp(at_sample.color[leaf], axis=0).max()
    print(f"\nconverted glTF COLOR_0 cut-out, {mode}: {int(sel.sum())} px, {int(cut.sum())} "
          f"cut, max {err.max():.3g}, colour spread on the leaf {spread:.3g}")
    assert cut.sum() > 100 and leaf.sum() > 100 and spread > 0.2
    assert err.max() <= sample_point_tolerance(mode)
