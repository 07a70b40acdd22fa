"""What the export tests share (tests/blender/test_export.py, test_drop.py): a valid
lighting document, a bad file beside a scene and a snapshot of everything a refused import
must leave as it was."""

from scenes import builders as scenes


def bad_file_beside_a_scene(bpy, tmp_path, text):
    """The classic three-lights scene, and ``text`` written to bad.json: its path and the
    scene's snapshot, which refusing the file must leave as it is."""
    scenes.three_lights_scene()
    bpy.ops.classic_shading.update_materials()
    path = tmp_path / "bad.json"
    path.write_text(text)
    return path, scene_snapshot(bpy)


def scene_snapshot(bpy):
    out = {}
    for obj in bpy.data.objects:
        entry = [tuple(obj.matrix_world.col[3])]
        if obj.type == "LIGHT":
            cs = obj.data.classic_shading
            entry += [tuple(cs.diffuse), cs.linear_attenuation, obj.data.type]
        out[obj.name] = entry
    for mat in bpy.data.materials:
        cs = mat.classic_shading
        out["mat:" + mat.name] = (tuple(cs.diffuse), cs.shininess, cs.mode, cs.use)
    out["scene"] = tuple(bpy.context.scene.classic_shading.ambient)
    return out


def valid_document():
    return {"schema": "classic-shading.gl-lighting", "version": 1, "frame": "world",
            "axes": "blender", "camera": None, "light_model": {},
            "lights": [{"name": "L", "type": "POINT", "ambient": [0, 0, 0, 1],
                        "diffuse": [1, 1, 1, 1], "specular": [1, 1, 1, 1],
                        "position": [0, -3, 1, 1]}],
            "materials": [{"name": "Shiny"}]}
