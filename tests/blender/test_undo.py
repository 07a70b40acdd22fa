"""Undo after every operator restores the scene; no data is lost."""

import numpy as np
import pytest

from classic_shading.addon.files import gl_io
from classic_shading.addon.refresh import bake, live
from scenes import builders as scenes


def snapshot(bpy):
    out = {}
    for obj in bpy.data.objects:
        out[obj.name] = tuple(round(x, 6) for x in obj.matrix_world.col[3])
        if obj.type == "MESH":
            mesh = obj.data
            for name in mesh.attributes.keys():
                if name.startswith("classic_shading"):
                    attr = mesh.attributes[name]
                    width = 4 if attr.data_type == "FLOAT_COLOR" else 3
                    v = np.empty(len(attr.data) * width, np.float32)
                    attr.data.foreach_get("color" if width == 4 else "vector", v)
                    out[f"{obj.name}:{name}"] = v.tobytes()
    for light in bpy.data.lights:
        out["light:" + light.name] = (light.type, tuple(light.classic_shading.diffuse))
    for mat in bpy.data.materials:
        cs = mat.classic_shading
        nodes = sorted(n.name for n in mat.node_tree.nodes) if mat.node_tree else []
        out["mat:" + mat.name] = (cs.use, cs.mode, cs.shininess, tuple(nodes))
    out["groups"] = sorted(g.name for g in bpy.data.node_groups)
    return out


@pytest.fixture
def scene_with_history(bpy_clean):
    """The scene, with the automatic refresh held back (in background mode it would do the
    operators' work the moment a setting changes, and undo would have nothing to undo)."""
    with live.suspended():
        scenes.coarse_sphere_scene("GOURAUD")
        bpy_clean.ops.ed.undo_push(message="scene built")
        yield bpy_clean


def undo_restores(bpy, run):
    before = snapshot(bpy)
    run()
    assert snapshot(bpy) != before, "the operator changed nothing: the test proves nothing"
    bpy.ops.ed.undo()
    assert snapshot(bpy) == before


def test_undo_update_materials(scene_with_history):
    bpy = scene_with_history
    undo_restores(bpy, lambda: bpy.ops.classic_shading.update_materials("EXEC_DEFAULT", True))


def test_undo_bake(scene_with_history):
    bpy = scene_with_history
    bpy.ops.classic_shading.update_materials("EXEC_DEFAULT", True)
    bpy.data.objects["Point"].location = (-2.0, -2.0, 0.0)
    bpy.ops.ed.undo_push(message="moved")
    undo_restores(bpy, lambda: bpy.ops.classic_shading.bake_gouraud("EXEC_DEFAULT", True,
                                                                   scope="ALL"))


def test_undo_import(scene_with_history, tmp_path):
    bpy = scene_with_history
    path = tmp_path / "s.json"
    gl_io.export_file(bpy.context.scene, str(path))
    bpy.data.objects["Point"].location = (0.0, -4.0, 0.0)
    bpy.data.materials["Shiny"].classic_shading.shininess = 3.0
    bpy.ops.ed.undo_push(message="changed")
    undo_restores(bpy, lambda: bpy.ops.import_scene.classic_gl_lighting(
        "EXEC_DEFAULT", True, filepath=str(path)))


def test_undo_add_node_groups(scene_with_history):
    bpy = scene_with_history
    undo_restores(bpy, lambda: bpy.ops.classic_shading.add_node_groups("EXEC_DEFAULT", True))


def test_export_changes_nothing(scene_with_history, tmp_path):
    bpy = scene_with_history
    bpy.ops.classic_shading.update_materials()
    before = snapshot(bpy)
    bpy.ops.export_scene.classic_gl_lighting(filepath=str(tmp_path / "x.c"), form="C")
    assert snapshot(bpy) == before
    sphere = bpy.data.objects["Sphere"]  # lit by the Classic Shading modifier
    evaluated = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get())
    assert bake.GOURAUD in evaluated.data.attributes
