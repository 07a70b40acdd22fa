"""Pruning of issue 14's features: a tree without a texture, colour material or fog holds none
of their nodes; fog that changes nothing (density 0, or LINEAR fog starting beyond the far
clip plane) is left out; each feature adds only its own nodes. The counts are printed for
the README (generated nodes, frames left out)."""

import math

import pytest

from classic_shading.addon.trees import fragment_nodes
from classic_shading.node_groups.node_backend import generated
from scenes import builders as scenes

FEATURE_NODES = {"ShaderNodeTexImage", "ShaderNodeUVMap"}
FEATURE_ATTRIBUTES = {"Col", fragment_nodes.FACE_COLOR}  # besides the bake's own attributes
FEATURE_GROUPS = {"Classic Texture Modulate", "Classic Texture Decal", "Classic Texture Blend",
                  "Classic Texture Add", "Classic Linear Fog", "Classic Exp Fog",
                  "Classic Exp2 Fog", "Classic Fog"}


def _scene(bpy, mode):
    scenes.clear()
    scenes.add_camera(resolution=(32, 32))
    mat = scenes.add_material("Matte", use=True, mode=mode, diffuse=(0.7, 0.5, 0.3, 1.0),
                              ambient=(0.0, 0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0, 1.0))
    obj = scenes.add_sphere(material=mat, segments=8, rings=4)
    obj.data.uv_layers.new(name="UVMap")
    obj.data.color_attributes.new("Col", "FLOAT_COLOR", "POINT")
    scenes.add_light("Sun", "SUN", (0, 0, 5), rotation=(math.radians(40), 0.3, 0.0),
                     specular=(0.0, 0.0, 0.0, 1.0))
    bpy.context.scene.classic_shading.ambient = (0.0, 0.0, 0.0, 1.0)
    return mat


def _nodes(mat):
    nodes = [n for n in mat.node_tree.nodes
             if generated(n) and n.bl_idname != "NodeFrame"]
    kinds = sorted(n.bl_idname for n in nodes if n.bl_idname in FEATURE_NODES or (
        n.bl_idname == "ShaderNodeAttribute" and (n.attribute_name in FEATURE_ATTRIBUTES
                                                  or n.attribute_type == "OBJECT")))
    groups = sorted(n.node_tree.name for n in nodes if n.bl_idname == "ShaderNodeGroup"
                    and n.node_tree.name in FEATURE_GROUPS)
    return len(nodes), kinds, groups


def _update(bpy):
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}


@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD", "FLAT"])
def test_each_feature_adds_only_its_nodes(bpy_clean, mode):
    bpy = bpy_clean
    mat = _scene(bpy, mode)
    _update(bpy)
    base = _nodes(mat)
    assert base[1:] == ([], []), base  # nothing of issue 14 without its features
    fog = bpy.context.scene.classic_shading.fog
    counts = {"none": base[0]}

    fog.use, fog.mode, fog.density = True, "EXP", 0.0  # changes nothing: left out
    _update(bpy)
    assert _nodes(mat) == base
    far = bpy.context.scene.camera.data.clip_end
    fog.mode, fog.start, fog.end = "LINEAR", 2 * far, 3 * far  # beyond the far clip plane
    _update(bpy)
    assert _nodes(mat) == base
    fog.start, fog.end = 2.0, 20.0
    _update(bpy)
    n, kinds, groups = _nodes(mat)
    assert kinds == [] and groups == ["Classic Fog", "Classic Linear Fog"]
    counts["linear fog"] = n
    fog.mode, fog.density = "EXP2", 0.1
    _update(bpy)
    counts["exp2 fog"] = _nodes(mat)[0]
    fog.use = False

    t = mat.classic_shading.texture
    t.use, t.image, t.uv_map = True, scenes.code_image(), "UVMap"
    _update(bpy)
    n, kinds, groups = _nodes(mat)
    assert kinds == ["ShaderNodeTexImage", "ShaderNodeUVMap"] and \
        groups == ["Classic Texture Modulate"], (kinds, groups)
    counts["texture (MODULATE, UV map)"] = n
    t.env_mode = "REPLACE"  # the texel is the colour: no group at all
    _update(bpy)
    assert _nodes(mat)[2] == []
    counts["texture (REPLACE)"] = _nodes(mat)[0]
    t.use = False

    cm = mat.classic_shading.color_material
    cm.use, cm.attribute = True, "Col"
    _update(bpy)
    n, kinds, groups = _nodes(mat)
    # per-pixel reads the attribute; flat reads the face colour the modifier stores; Gouraud's
    # colours come lit from the modifier: its tree is unchanged
    want = {"PIXEL": ["ShaderNodeAttribute"], "FLAT": ["ShaderNodeAttribute"],
            "GOURAUD": []}[mode]
    assert kinds == want and groups == []
    counts["colour material"] = n
    cm.use = False
    _update(bpy)
    assert _nodes(mat) == base
    print(f"\n{mode}: generated nodes (frames not counted): {counts}")


def test_lights_are_switched_per_object_only_where_they_differ(bpy_clean):
    bpy = bpy_clean
    mat = _scene(bpy, "PIXEL")
    other = scenes.add_sphere("Other", location=(2.0, 0.0, 0.0), material=mat, segments=8,
                              rings=4)
    _update(bpy)
    switches = [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeAttribute"
                and n.attribute_type == "OBJECT"]
    assert switches == []
    links = bpy.data.collections.new("Sun receivers")
    links.objects.link(other)
    links.collection_objects[0].light_linking.link_state = "EXCLUDE"
    bpy.data.objects["Sun"].light_linking.receiver_collection = links
    _update(bpy)
    switches = [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeAttribute"
                and n.attribute_type == "OBJECT"]
    assert [(n.attribute_type, n.attribute_name) for n in switches] == \
        [("OBJECT", fragment_nodes.unlit_property("Sun"))]
    assert other[fragment_nodes.unlit_property("Sun")] == 1.0
    # every object that uses the material excluded alike: no switch, the light is left out
    links.objects.link(bpy.data.objects["Sphere"])
    links.collection_objects[1].light_linking.link_state = "EXCLUDE"
    _update(bpy)
    assert [n for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeAttribute"
            and n.attribute_type == "OBJECT"] == []
    assert not any(n.bl_idname == "ShaderNodeGroup" and n.node_tree.name == "Classic Diffuse"
                   for n in mat.node_tree.nodes)
    # linking removed: the switch properties go too
    bpy.data.objects["Sun"].light_linking.receiver_collection = None
    _update(bpy)
    assert fragment_nodes.unlit_property("Sun") not in other


@pytest.mark.parametrize("mode", ["PIXEL", "FLAT"])
def test_every_term_renders_as_the_pruned_tree(bpy_clean, mode):
    """"Show Every Term" keeps every clamp of the texture, colour sum and fog: the same
    image as the pruned tree (within 2e-6, as tests/renders/test_pruning.py holds the lighting)."""
    import numpy as np

    from harness import measure

    bpy = bpy_clean
    scene = scenes.fragment_scene(mode, resolution=(100, 40))
    f = scene.classic_shading.fog
    f.use, f.mode, f.density = True, "EXP2", 0.1
    _update(bpy)
    pruned = measure.render_exr(scene)
    for mat in bpy.data.materials:
        mat.classic_shading.full_tree = True
    _update(bpy)
    full = measure.render_exr(scene)
    d = np.abs(full - pruned).max()
    print(f"\n{mode}: every term against pruned, textures + colour material + fog: {d:.3g}")
    assert d <= 2e-6 and pruned[..., :3].max() > 0.3
