"""Drag and drop: a lighting .json dropped on the 3D viewport imports it through Blender's
FileHandler, with the same checks as File > Import > OpenGL Lighting."""

import json
import types

import pytest

from classic_shading.addon.interface import io_operators
from export_files import bad_file_beside_a_scene, scene_snapshot, valid_document
from scenes import builders as scenes

FH = io_operators.CLASSIC_SHADING_FH_gl_lighting


def test_the_file_handler_is_registered_for_json_and_the_importer(registered):
    bpy = registered
    assert FH.is_registered
    assert getattr(bpy.types, FH.bl_idname) is FH  # Blender knows it by its bl_idname
    assert FH.bl_file_extensions == ".json"
    assert FH.bl_import_operator == "import_scene.classic_gl_lighting"
    assert hasattr(bpy.ops.import_scene, "classic_gl_lighting")
    props = {p.identifier for p in
             bpy.ops.import_scene.classic_gl_lighting.get_rna_type().properties}
    assert {"filepath", "directory", "files"} <= props  # what a drop fills in


@pytest.mark.parametrize("area, accepted", [
    ("VIEW_3D", True), ("OUTLINER", False), ("NODE_EDITOR", False), ("PROPERTIES", False),
    (None, False)])
def test_poll_drop_takes_the_3d_viewport_only(area, accepted):
    context = types.SimpleNamespace(area=None if area is None
                                    else types.SimpleNamespace(type=area))
    assert FH.poll_drop(context) is accepted


def _drop(bpy, path, split=False):
    """Call the importer as Blender's drop does: the path set, executed (the popup's OK)."""
    if split:  # the file browser's and a multi-file drop's form: folder + names
        return bpy.ops.import_scene.classic_gl_lighting(
            "EXEC_DEFAULT", directory=str(path.parent), files=[{"name": path.name}])
    return bpy.ops.import_scene.classic_gl_lighting("EXEC_DEFAULT", filepath=str(path))


@pytest.mark.parametrize("split", [False, True], ids=["filepath", "directory+files"])
def test_a_dropped_file_is_imported(bpy_clean, tmp_path, split):
    scenes.three_lights_scene()
    doc = valid_document()
    doc["lights"][0]["diffuse"] = [0.25, 0.5, 0.75, 1.0]
    doc["materials"][0].update(shininess=17.0)
    path = tmp_path / "dropped.json"
    path.write_text(json.dumps(doc))
    assert _drop(bpy_clean, path, split) == {"FINISHED"}
    light = bpy_clean.data.objects["L"]
    assert light.type == "LIGHT" and tuple(light.location) == (0.0, -3.0, 1.0)
    assert tuple(light.data.classic_shading.diffuse) == (0.25, 0.5, 0.75, 1.0)
    assert bpy_clean.data.materials["Shiny"].classic_shading.shininess == 17.0
    assert bpy_clean.data.materials["Shiny"].node_tree is not None  # trees built


@pytest.mark.parametrize("text, fragment", [
    ("glLightfv(GL_LIGHT0, GL_DIFFUSE, white);", "is not JSON"),
    (json.dumps({**valid_document(), "version": 4}), "version = 4"),
])
def test_a_dropped_bad_file_is_refused_and_changes_nothing(bpy_clean, tmp_path, text,
                                                           fragment):
    path, before = bad_file_beside_a_scene(bpy_clean, tmp_path, text)
    with pytest.raises(RuntimeError) as info:
        _drop(bpy_clean, path)
    assert "Nothing changed" in str(info.value) and fragment in str(info.value)
    assert scene_snapshot(bpy_clean) == before


def test_a_dropped_directory_is_refused(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    before = scene_snapshot(bpy_clean)
    with pytest.raises(RuntimeError, match="is a directory, not a lighting file"):
        bpy_clean.ops.import_scene.classic_gl_lighting("EXEC_DEFAULT", filepath=str(tmp_path))
    assert scene_snapshot(bpy_clean) == before


def test_of_two_dropped_files_a_bad_one_stops_both(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    good, bad = tmp_path / "a_good.json", tmp_path / "b_bad.json"
    good.write_text(json.dumps(valid_document()))
    bad.write_text("{")
    before = scene_snapshot(bpy_clean)
    with pytest.raises(RuntimeError, match="b_bad.json"):
        bpy_clean.ops.import_scene.classic_gl_lighting(
            "EXEC_DEFAULT", directory=str(tmp_path),
            files=[{"name": good.name}, {"name": bad.name}])
    assert scene_snapshot(bpy_clean) == before
