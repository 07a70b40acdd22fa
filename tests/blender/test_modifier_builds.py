"""The modifier's tree is built at most once per change of the classic settings, and the numpy
bake never runs where the modifier is current.

Counted by wrapping the functions that do the work (``shading_modifier.build_tree``, the
numpy bake's ``bake.prepare``, ``bake.plan`` and ``bake.light_points``) while the extension's
own handlers run as they do in a background render (the automatic refresh runs at once on
every depsgraph update and frame change). Moving a light or the camera and changing the
frame must build nothing, bake nothing and keep the same tree datablock with the same
nodes; the colours still follow (Blender evaluates the tree), checked against the float64
transcription of the specification (test_refused_per_object.reference_colours, TOL32).
"""

import numpy as np
import pytest

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import bake
from mesh_references import TOL32, reference_colors
from scenes import builders as scenes


@pytest.fixture
def counted(bpy_clean, monkeypatch):
    calls = {"build": 0, "prepare": 0, "plan": 0, "light_points": 0}

    def counting(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(shading_modifier, "build_tree",
                        counting("build", shading_modifier.build_tree))
    for name in ("prepare", "plan", "light_points"):
        monkeypatch.setattr(bake, name, counting(name, getattr(bake, name)))
    return bpy_clean, calls


def colors(bpy, obj):
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    out = np.empty(len(mesh.vertices) * 4, np.float32)
    mesh.attributes[bake.GOURAUD].data.foreach_get("color", out)
    return out.reshape(-1, 4)[:, :3]


def test_moves_and_frames_build_nothing_a_setting_builds_once(counted):
    bpy, calls = counted
    scenes.coarse_sphere_scene("GOURAUD")
    for name in calls:  # (built by the refreshes of the scene's making: its first sphere is
        calls[name] = 0  # per-pixel, its modifier stores the normals)
    scene = bpy.context.scene
    point, camera = bpy.data.objects["Point"], bpy.data.objects["Camera"]
    point.location = (2.0, -2.5, 1.5)
    point.keyframe_insert("location", frame=1)
    point.location = (-2.0, -2.5, 0.5)
    point.keyframe_insert("location", frame=5)
    scene.frame_set(1)
    bpy.ops.classic_shading.update_materials()
    sphere = bpy.data.objects["Sphere"]
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    pointer, nodes = tree.as_pointer(), len(tree.nodes)
    assert calls["build"] == 1 and calls["light_points"] == 0, calls
    for name in calls:
        calls[name] = 0

    first = colors(bpy, sphere).copy()
    point.location.x += 0.7  # a light moved in a script
    bpy.context.view_layer.update()
    camera.location.x += 0.3  # the camera (local viewer: v changes)
    camera.rotation_euler[2] += 0.05
    bpy.context.view_layer.update()
    scene.frame_set(5)  # the animation moves the light again
    moved = colors(bpy, sphere)
    assert calls == {"build": 0, "prepare": 0, "plan": 0, "light_points": 0}, calls
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    assert (tree.as_pointer(), len(tree.nodes)) == (pointer, nodes)
    assert np.abs(moved - first).max() > 0.01  # the colours followed
    assert float(np.abs(moved - reference_colors(bpy, sphere)).max()) <= TOL32

    bpy.data.materials["Shiny"].classic_shading.shininess = 12.0  # a classic setting
    bpy.context.view_layer.update()
    scene.frame_set(4)  # and a frame change after it: nothing more to build
    assert calls["build"] == 1 and calls["light_points"] == 0, calls
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    assert tree.as_pointer() == pointer  # rebuilt in place: the same datablock
    assert float(np.abs(colors(bpy, sphere) - reference_colors(bpy, sphere)).max()) <= TOL32

