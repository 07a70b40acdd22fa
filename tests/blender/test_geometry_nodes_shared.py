"""The Classic Shading modifier's lights are shared Geometry Nodes groups: each light's part
(its terms' weights) built once per light and kind of material, every light's part summed in
one group, so that a modifier tree is a handful of nodes whatever the number of lights; a
light's colour changed rebuilds the sum in place and leaves the parts as they were. Checked
against the numpy bake (``check_against_numpy``: TOL32)."""

import math

import pytest

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.trees import light_groups
from mesh_references import check_against_numpy
from scenes import builders as scenes


def gn_groups(bpy, prefix):
    return {g[light_groups.OWNER_KEY]: (g.as_pointer(), sorted(n.as_pointer() for n in g.nodes))
            for g in bpy.data.node_groups if g.bl_idname == "GeometryNodeTree"
            and (g.get(light_groups.OWNER_KEY) or "").startswith(prefix)}


def scene_with(bpy, extra_lights):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    for i in range(extra_lights):
        a = 2 * math.pi * i / max(extra_lights, 1)
        scenes.add_light(f"P{i}", "POINT", (3 * math.cos(a), 3 * math.sin(a), 1.5),
                         diffuse=(0.1, 0.08, 0.05, 1.0), specular=(0.1, 0.1, 0.1, 1.0),
                         linear_attenuation=0.1)
    bpy.ops.classic_shading.update_materials()
    obj = bpy.data.objects["Sphere"]
    return scene, obj, obj.modifiers[shading_modifier.MODIFIER].node_group


@pytest.mark.parametrize("extra", [0, 6])
def test_a_tree_is_a_handful_of_nodes_and_each_light_a_group(bpy_clean, extra):
    bpy = bpy_clean
    scene, obj, tree = scene_with(bpy, extra)
    lights = [o for o in bpy.data.objects if o.type == "LIGHT"]
    parts = gn_groups(bpy, "gn light part|")
    assert len(parts) == len(lights), sorted(parts)  # one kind of material: one each
    assert len(gn_groups(bpy, "gn lights|")) == 1
    # the same handful with 3 lights or 9 (inline, 9 lights made hundreds)
    assert len(tree.nodes) <= 45, len(tree.nodes)
    check_against_numpy(bpy, obj, f"{len(lights)} lights as shared groups")


def test_a_light_color_rebuilds_its_sum_in_place_and_no_part(bpy_clean):
    bpy = bpy_clean
    scene, obj, tree = scene_with(bpy, 2)
    parts, sums = gn_groups(bpy, "gn light part|"), gn_groups(bpy, "gn lights|")
    # dimmer: the material's clamp stays as it was
    bpy.data.lights["P1"].classic_shading.diffuse = (0.05, 0.04, 0.02, 1.0)
    bpy.ops.classic_shading.update_materials()
    assert gn_groups(bpy, "gn light part|") == parts  # the parts hold no colour
    now = gn_groups(bpy, "gn lights|")
    assert now.keys() == sums.keys()
    assert all(now[k][0] == sums[k][0] and now[k][1] != sums[k][1] for k in sums)
    check_against_numpy(bpy, obj, "a light's colour changed")


def test_groups_nothing_uses_are_removed(bpy_clean):
    bpy = bpy_clean
    scene, obj, tree = scene_with(bpy, 2)
    assert gn_groups(bpy, "gn ")
    bpy.data.materials["Shiny"].classic_shading.mode = "PIXEL"
    bpy.ops.classic_shading.update_materials()
    assert shading_modifier.ours(obj)  # (its one job left: the per-pixel normals)
    assert not gn_groups(bpy, "gn "), sorted(gn_groups(bpy, "gn "))
