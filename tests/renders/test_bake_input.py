"""Baking awkward meshes and objects: clear messages, no NaN in any attribute, nothing lost."""

import numpy as np
import pytest

from classic_shading.addon.refresh import bake
from harness import measure
from scenes import builders as scenes


def attribute_values(mesh, name):
    attr = mesh.attributes[name]
    width = 4 if attr.data_type == "FLOAT_COLOR" else 3
    values = np.empty(len(attr.data) * width, np.float32)
    attr.data.foreach_get("color" if width == 4 else "vector", values)
    return values


def gouraud_scene(bpy):
    scenes.three_lights_scene()
    mat = bpy.data.materials["Shiny"]
    mat.classic_shading.mode = "GOURAUD"
    return mat


def new_mesh_object(bpy, name, verts, faces, mat):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.materials.append(mat)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_zero_area_faces_loose_vertices_and_no_faces(bpy_clean, mode):
    bpy = bpy_clean
    mat = gouraud_scene(bpy)
    mat.classic_shading.mode = mode
    degenerate = new_mesh_object(bpy, "Degenerate", [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0),
                                                     (5, 5, 5)], [(0, 1, 2), (0, 1, 3)], mat)
    points = new_mesh_object(bpy, "Points", [(0, 0, 0), (1, 1, 1)], [], mat)
    for method in ("BLENDER", "AVERAGE", "AREA", "ANGLE"):
        mat.classic_shading.vertex_normals = method
        bpy.ops.classic_shading.update_materials()
        for obj in (degenerate, points):  # lit by the Classic Shading modifier
            mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
            for name in mesh.attributes.keys():
                if name.startswith("classic_shading"):
                    assert np.isfinite(attribute_values(mesh, name)).all(), (obj.name, name)
        mesh = degenerate.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        assert any(n.startswith("classic_shading") for n in mesh.attributes.keys())
    m = measure.measure(bpy.context.scene)
    assert np.isfinite(m.image).all()


def test_text_and_curves_are_skipped_with_a_warning(bpy_clean, capsys):
    bpy = bpy_clean
    mat = gouraud_scene(bpy)
    text = bpy.data.objects.new("Title", bpy.data.curves.new("Title", "FONT"))
    text.data.materials.append(mat)
    bpy.context.scene.collection.objects.link(text)
    curve = bpy.data.objects.new("Wire", bpy.data.curves.new("Wire", "CURVE"))
    curve.data.materials.append(mat)
    bpy.context.scene.collection.objects.link(curve)
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    out = capsys.readouterr().out
    assert "Title: a font object cannot hold flat or Gouraud lighting" in out, out
    assert "Wire: a curve object cannot hold" in out, out
    sphere = bpy.data.objects["Sphere"]  # lit by the Classic Shading modifier
    evaluated = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get())
    assert bake.GOURAUD in evaluated.data.attributes


def snapshot(mesh):
    return {name: attribute_values(mesh, name).tobytes() for name in mesh.attributes.keys()
            if name.startswith("classic_shading")}


def test_shared_mesh_is_refused_by_name(bpy_clean):
    """The numpy bake stores colours on the mesh: a shared one is refused by name (the
    modifier, per object, lights it: tests/renders/test_geometry_nodes.py)."""
    bpy = bpy_clean
    gouraud_scene(bpy)
    mesh = bpy.data.objects["Sphere"].data
    twin = bpy.data.objects.new("Twin", mesh)
    bpy.context.scene.collection.objects.link(twin)
    before = snapshot(mesh)
    with pytest.raises(RuntimeError, match="Sphere: mesh = 'Sphere' is shared by Sphere, Twin"):
        bpy.ops.classic_shading.bake_gouraud(scope="ALL")
    assert snapshot(mesh) == before


def test_topology_changing_modifier_is_refused(bpy_clean):
    """By the numpy bake (a bake lives on the mesh); the modifier lights the subdivided mesh
    (tests/renders/test_geometry_nodes.py)."""
    bpy = bpy_clean
    gouraud_scene(bpy)
    sphere = bpy.data.objects["Sphere"]
    before = snapshot(sphere.data)
    sphere.modifiers.new("Subdivision", "SUBSURF")
    with pytest.raises(RuntimeError, match=r"Sphere: modifiers = \['Subdivision'.*\] change"):
        bpy.ops.classic_shading.bake_gouraud(scope="ALL")
    assert snapshot(sphere.data) == before


def test_deforming_modifier_is_lit_as_it_renders(bpy_clean):
    bpy = bpy_clean
    gouraud_scene(bpy)
    sphere = bpy.data.objects["Sphere"]
    mod = sphere.modifiers.new("Bend", "SIMPLE_DEFORM")
    mod.deform_method, mod.angle = "TWIST", 0.8
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(bpy.context.scene)
    err = np.abs(m.image[..., :3] - m.reference.color)[m.interior].max()
    assert m.interior.sum() > 300 and err <= 3e-4, err


def test_linked_read_only_data_is_refused(bpy_clean, tmp_path, capsys):
    bpy = bpy_clean
    gouraud_scene(bpy)
    library = tmp_path / "library.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(library))
    scenes.three_lights_scene()
    bpy.data.objects.remove(bpy.data.objects["Sphere"])
    with bpy.data.libraries.load(str(library), link=True) as (src, dst):
        dst.objects = ["Sphere"]
    linked = dst.objects[0]
    bpy.context.scene.collection.objects.link(linked)
    local = scenes.add_sphere("Local", location=(1.5, 0.0, 0.0), radius=0.4,
                              material=bpy.data.materials.new("Local"))
    local.material_slots[0].material.classic_shading.mode = "GOURAUD"
    before = snapshot(linked.data), [m.name for m in linked.modifiers]
    capsys.readouterr()
    # refused alone, by name (objects and their linked material); the local sphere is lit
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    out = capsys.readouterr().out
    assert "Sphere: object = 'Sphere' is linked from another file (read-only)" in out, out
    assert "Shiny: library = " in out and "is linked from another file and cannot be " \
        "changed" in out, out
    assert (snapshot(linked.data), [m.name for m in linked.modifiers]) == before
    evaluated = local.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    assert bake.GOURAUD in evaluated.attributes


def test_bake_operator_selected_or_all(bpy_clean):
    bpy = bpy_clean
    gouraud_scene(bpy)
    sphere = bpy.data.objects["Sphere"]
    bpy.ops.classic_shading.update_materials()
    assert bpy.ops.classic_shading.bake_gouraud(scope="ALL") == {"FINISHED"}
    before = attribute_values(sphere.data, bake.GOURAUD)
    bpy.data.objects["Point"].location = (0.0, -3.0, 0.0)
    assert bpy.ops.classic_shading.bake_gouraud(scope="ALL") == {"FINISHED"}
    after = attribute_values(sphere.data, bake.GOURAUD)
    assert np.abs(after - before).max() > 0.01
    for obj in bpy.context.scene.objects:
        obj.select_set(False)
    assert bpy.ops.classic_shading.bake_gouraud(scope="SELECTED") == {"FINISHED"}
