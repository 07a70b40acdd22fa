"""Issue 14's additions on issue 18's per-material tree keys: a material's tree is rebuilt
when its texture, colour material, the fog or the lights that reach its objects change, and
the rebuilt tree renders the new state as the float64 reference does."""

import dataclasses

import numpy as np

from classic_shading.addon.lighting.state import (
    Camera,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    Material,
    ObjectLights,
    Texture,
)
from classic_shading.addon.lighting.tree_keys import material_key
from fragment_checks import off_texel_boundaries, sample_point_tolerance
from scenes import builders as scenes


def _state(material, **kw):
    lights = [Light("Key", diffuse=(0.8, 0.8, 0.8, 1.0)),
              Light("Fill", type="DIRECTIONAL", diffuse=(0.3, 0.3, 0.3, 1.0))]
    return LightingState(lights=lights, materials=[material], **kw)


def test_the_material_key_sees_every_fragment_setting():
    """Each of issue 14's settings changes the key (the tree is rebuilt for it); the light's
    colours alone do not (issue 18: its shared part is rebuilt instead)."""
    tex = Texture("Codes")
    base = Material("M", specular=(0.5, 0.5, 0.5, 1.0), shininess=10.0, texture=tex)
    cases = {
        "env mode": dataclasses.replace(base, texture=dataclasses.replace(tex, env_mode="ADD")),
        "env colour": dataclasses.replace(base, texture=dataclasses.replace(
            tex, env_mode="BLEND")),
        "filter": dataclasses.replace(base, texture=dataclasses.replace(tex, filter="NEAREST")),
        "wrap": dataclasses.replace(base, texture=dataclasses.replace(tex, wrap="CLAMP_TO_EDGE")),
        "image": dataclasses.replace(base, texture=dataclasses.replace(tex, image="Other")),
        "uv map": dataclasses.replace(base, texture=dataclasses.replace(tex, uv_map="UV2")),
        "format": dataclasses.replace(base, texture=dataclasses.replace(tex, format="RGB")),
        "no texture": dataclasses.replace(base, texture=None),
        "colour material": dataclasses.replace(base, color_material=ColorMaterial("Col")),
        "colour material mode": dataclasses.replace(base, color_material=ColorMaterial(
            "Col", "SPECULAR")),
        "colour attribute": dataclasses.replace(base, color_material=ColorMaterial("Col2")),
    }
    keys = {"base": material_key(_state(base), base)}
    for name, m in cases.items():
        keys[name] = material_key(_state(m), m)
    blend = cases["env colour"]
    keys["env colour 2"] = material_key(_state(blend), dataclasses.replace(
        blend, texture=dataclasses.replace(blend.texture, env_color=(0.5, 0.5, 0.5, 1.0))))
    eye = tuple(tuple(float(i == j) for j in range(4)) for i in range(4))
    camera = Camera("Cam", matrix_world=eye, frame=(-0.5, 0.5, -0.5, 0.5), clip_end=100.0)
    keys["fog"] = material_key(_state(base, camera=camera, fog=Fog(density=0.5)), base)
    keys["fog density"] = material_key(_state(base, camera=camera, fog=Fog(density=0.25)), base)
    keys["fog mode"] = material_key(_state(base, camera=camera, fog=Fog(
        "LINEAR", start=1.0, end=20.0)), base)
    keys["fog pruned"] = material_key(_state(base, camera=camera, fog=Fog(
        "LINEAR", start=200.0, end=300.0)), base)
    # light linking: Key reaches A only; the material drawn on A alone, on B alone, on both
    linked = dict(objects=[ObjectLights("A", ("Key", "Fill"), ("M",)),
                           ObjectLights("B", ("Fill",), ("M",))])
    reach_all = material_key(_state(base, **linked), base, users=("A",))
    keys["reach: B"] = material_key(_state(base, **linked), base, users=("B",))
    keys["reach: A, B (switched)"] = material_key(_state(base, **linked), base,
                                                  users=("A", "B"))
    assert len(set(keys.values())) == len(keys), \
        [n for n in keys if list(keys.values()).count(keys[n]) > 1]
    # the control: a light's colour is the light's shared part's, not the tree's
    brighter = _state(base)
    brighter.lights[0] = dataclasses.replace(brighter.lights[0], diffuse=(0.9, 0.9, 0.9, 1.0))
    assert material_key(brighter, base) == keys["base"]
    # drawn on A alone, which every light reaches: the tree of no light linking
    assert reach_all == keys["base"]


def _labels(mat):
    return {n.label for n in mat.node_tree.nodes}


def test_a_new_texture_environment_rebuilds_that_tree_alone_and_renders_it(bpy_clean):
    """MODULATE changed to ADD in the properties: that tree is rebuilt at once (and no
    other), nothing is left stale, and Cycles renders ADD as the float64 reference does,
    at test_cycles_fragment's tolerance; the reference of MODULATE is far off (the control)."""
    import bpy

    from classic_shading.addon.lighting.metrics import figures
    from classic_shading.addon.refresh import update
    from classic_shading.addon.refresh.update import TREE_KEY
    from harness import measure

    scene = scenes.fragment_scene("PIXEL")
    bpy.ops.classic_shading.update_materials()
    mat = bpy.data.materials["tex MODULATE"]
    before = {m.name: m.node_tree[TREE_KEY] for m in bpy.data.materials if m.node_tree}
    assert "Classic Texture Modulate" in _labels(mat)
    assert update.stale_materials(scene) == []

    mat.classic_shading.texture.env_mode = "ADD"  # the property's update rebuilds it
    after = {m.name: m.node_tree[TREE_KEY] for m in bpy.data.materials if m.node_tree}
    assert after["tex MODULATE"] != before["tex MODULATE"]
    assert {n for n in before if after[n] != before[n]} == {"tex MODULATE"}
    assert "Classic Texture Add" in _labels(mat) and "Classic Texture Modulate" not in _labels(mat)
    assert update.stale_materials(scene) == []

    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    grid = at_sample.triangle // 8 == 0  # Grid 0: the first material, 8 triangles
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & grid & \
        off_texel_boundaries(scene, at_sample)
    got = figures(m.image, at_sample.color, sel)
    mat.classic_shading.texture.env_mode = "MODULATE"  # the control: the old mode's reference
    old = figures(m.image, measure.reference_of(scene, measure.cycles_sample_offset()).color, sel)
    print(f"\nMODULATE -> ADD, rebuilt (bpy {bpy.app.version_string}): {got}; against "
          f"MODULATE's reference {old.max_abs:.3g}")
    assert np.isfinite(m.image).all()
    assert got.pixels > 100
    assert old.max_abs > 100 * sample_point_tolerance("PIXEL")
    assert got.max_abs <= sample_point_tolerance("PIXEL"), got


def test_color_material_feeds_the_shared_sum_per_point(bpy_clean):
    """Colour material makes k_a, k_d, k_s or the emission per-point values: the material's
    colour attribute is linked into the shared ``Classic Lights`` group's input of the
    colours its mode names (the emission into the colour so far), the other inputs hold the
    material's constants; textured and colour-material materials of the same needs share
    that one group (its identity is what each light's part computes, not the values fed)."""
    import bpy

    from classic_shading.addon.lighting.equation import COLOR_MATERIAL_TARGETS

    scenes.fragment_scene("PIXEL")
    bpy.ops.classic_shading.update_materials()
    sums = set()
    for mode, targets in COLOR_MATERIAL_TARGETS.items():
        mat = bpy.data.materials[f"cm {mode}"]
        nodes = [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeGroup"
                 and n.node_tree is not None and n.node_tree.name.startswith("Classic Lights")]
        assert len(nodes) == 1, mode
        node = nodes[0]
        sums.add(node.node_tree.name)
        linked = {s.name for s in node.inputs if s.is_linked}
        wanted = {"k_" + t[0] for t in targets if t != "emission"} | {"P", "n", "v"}
        if "emission" in targets:
            wanted.add("color")
        assert wanted <= linked, (mode, linked)
        constants = {"k_a", "k_d", "k_s"} - wanted
        assert not constants & linked, (mode, linked)
    for mat in bpy.data.materials:
        if mat.name.startswith("tex "):
            sums |= {n.node_tree.name for n in mat.node_tree.nodes
                     if n.bl_idname == "ShaderNodeGroup" and n.node_tree is not None
                     and n.node_tree.name.startswith("Classic Lights")}
    print(f"\nshared sums of the ten materials: {sorted(sums)}")
    assert len(sums) == 1, sums  # the same base colours, shininess and lights
