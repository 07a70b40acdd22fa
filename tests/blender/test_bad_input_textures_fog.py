"""Bad input to version 2 (issue 14's point 7): each message names the object and the value;
the export writes nothing (no lighting file, no PNG), the import applies nothing."""

import json

import pytest

from classic_shading.addon.files import gl_io
from classic_shading.addon.lighting.state import Fog, LightingState, StateError
from scenes import v2


def refused_export(bpy, tmp_path, *fragments):
    """The export operator refuses with a message holding every fragment; no file made."""
    target = tmp_path / "out.json"
    with pytest.raises(RuntimeError) as info:
        bpy.ops.export_scene.classic_gl_lighting(filepath=str(target))
    message = str(info.value)
    print("\n" + message)
    assert "Nothing written" in message
    for fragment in fragments:
        assert fragment in message, message
    assert list(tmp_path.iterdir()) == []  # neither the lighting file nor a PNG nor a temp
    return message


@pytest.fixture
def painted(bpy_clean):
    v2.textured_scene(color_material="DIFFUSE")
    return bpy_clean


def test_missing_image_file(painted, tmp_path):
    image = painted.data.images.new("Gone", 4, 4)
    image.source = "FILE"
    image.filepath = str(tmp_path / "elsewhere" / "gone.png")
    painted.data.materials["Painted"].classic_shading.texture.image = image
    refused_export(painted, tmp_path, "Painted: texture image 'Gone' = (0, 0) has no pixels: "
                                      "its file is missing or empty", "gone.png")


def test_image_of_no_pixels(painted, tmp_path):
    empty = tmp_path.parent / f"{tmp_path.name}_empty.png"
    empty.write_bytes(b"")
    image = painted.data.images.load(str(empty))
    painted.data.materials["Painted"].classic_shading.texture.image = image
    refused_export(painted, tmp_path, "Painted: texture image", "= (0, 0) has no pixels")


def test_no_image_chosen(painted, tmp_path):
    painted.data.materials["Painted"].classic_shading.texture.image = None
    refused_export(painted, tmp_path, "Painted: texture.image = None is not set")


def test_uv_map_that_does_not_exist(painted, tmp_path):
    painted.data.materials["Painted"].classic_shading.texture.uv_map = "Nope"
    refused_export(painted, tmp_path, "Board (material Painted): texture.uv_map = 'Nope' is not "
                                      "a UV map of the mesh (its UV maps: UVMap)")


def test_active_uv_map_of_a_mesh_without_one(painted, tmp_path):
    mesh = painted.data.objects["Board"].data
    mesh.uv_layers.remove(mesh.uv_layers["UVMap"])
    painted.data.materials["Painted"].classic_shading.texture.uv_map = ""
    refused_export(painted, tmp_path, "Board (material Painted): texture.uv_map = '' names the "
                                      "active UV map, but the mesh has no UV map")


@pytest.mark.parametrize("kind, domain, name, fragment", [
    (None, None, "Missing", "color_material.attribute = 'Missing' is not an attribute of the "
                            "mesh (its colour attributes: Col)"),
    ("FLOAT", "POINT", "Weights", "color_material.attribute = 'Weights' is a FLOAT attribute, "
                                  "not a colour"),
    ("FLOAT_COLOR", "FACE", "FaceCol", "color_material.attribute = 'FaceCol' is on the FACE "
                                       "domain; a vertex colour is per point or per face corner"),
])
def test_color_attribute_missing_or_of_the_wrong_kind(painted, tmp_path, kind, domain, name,
                                                       fragment):
    mesh = painted.data.objects["Board"].data
    if kind is not None:
        mesh.attributes.new(name, kind, domain)
    painted.data.materials["Painted"].classic_shading.color_material.attribute = name
    refused_export(painted, tmp_path, "Board (material Painted): " + fragment)


def test_fog_end_equals_start(painted, tmp_path):
    f = painted.context.scene.classic_shading.fog
    f.use, f.mode, f.start, f.end = True, "LINEAR", 3.0, 3.0
    refused_export(painted, tmp_path, "fog: end = 3.0 equals start")


@pytest.mark.parametrize("key", ["density", "start", "end"])
def test_fog_nan(painted, tmp_path, key):
    f = painted.context.scene.classic_shading.fog
    f.use, f.mode = True, "LINEAR"
    setattr(f, key, float("nan"))
    refused_export(painted, tmp_path, f"fog: {key} = nan is not finite")


def test_nan_in_the_texture_environment_color(painted, tmp_path):
    t = painted.data.materials["Painted"].classic_shading.texture
    t.env_color = (0.5, float("nan"), 0.5, 1.0)
    refused_export(painted, tmp_path, "Painted: texture.env_color[1] = nan is not finite")


def test_negative_fog_density_in_the_state():
    """Blender's property stops at 0; a hand-made state is checked the same."""
    with pytest.raises(StateError, match=r"fog: density = -0.5 is negative"):
        LightingState(fog=Fog(density=-0.5)).validate()


# --- import: nothing applied ---------------------------------------------------------------

def _snapshot(bpy):
    scene = bpy.context.scene
    f = scene.classic_shading.fog
    out = {"fog": (f.use, f.mode, f.density, f.start, f.end, tuple(f.color)),
           "images": sorted(i.name for i in bpy.data.images),
           "collections": sorted(c.name for c in bpy.data.collections),
           "lights": {o.name: (tuple(o.location), tuple(o.data.classic_shading.diffuse),
                               o.light_linking.receiver_collection and
                               o.light_linking.receiver_collection.name)
                      for o in bpy.data.objects if o.type == "LIGHT"}}
    for mat in bpy.data.materials:
        t, cm = mat.classic_shading.texture, mat.classic_shading.color_material
        out[mat.name] = (t.use, t.image and t.image.name, t.env_mode, cm.use, cm.attribute,
                         tuple(mat.classic_shading.diffuse))
    return out


def _exported(bpy, tmp_path):
    path = tmp_path / "good.json"
    gl_io.export_file(bpy.context.scene, str(path))
    return path, json.loads(path.read_text())


def _edit_painted(doc, **texture):
    painted = next(m for m in doc["materials"] if m["name"] == "Painted")
    painted["texture"].update(texture)
    return doc


@pytest.mark.parametrize("label, edit, fragment", [
    ("missing PNG", lambda d, p: _edit_painted(d, image="nothere.png"),
     "texture.image = 'nothere.png' cannot be read: No such file or directory"),
    ("not a PNG", lambda d, p: (p.write_bytes(b"not a png at all"), d)[1],
     "is not a PNG file (no PNG signature)"),
    ("truncated PNG", lambda d, p: (p.write_bytes(p.read_bytes()[:60]), d)[1],
     "truncated"),
    ("path outside the folder", lambda d, p: _edit_painted(d, image="../x.png"),
     "texture.image = '../x.png' is not a path relative to the lighting file, inside its folder"),
    ("absolute path", lambda d, p: _edit_painted(d, image="/etc/x.png"),
     "is not a path relative to the lighting file"),
    ("bad environment", lambda d, p: _edit_painted(d, env_mode="SUBTRACT"),
     "texture.env_mode = 'SUBTRACT' is not one of MODULATE, REPLACE, DECAL, ADD, BLEND"),
    ("NaN-like environment colour", lambda d, p: _edit_painted(d, env_color=[0, 0, "x", 1]),
     "texture.env_color[2] = 'x' is not a number"),
    ("fog end == start", lambda d, p: (d["fog"].update(mode="LINEAR", start=2, end=2), d)[1],
     "fog.end = 2.0 equals fog.start"),
    ("negative fog density", lambda d, p: (d["fog"].update(density=-1), d)[1],
     "fog.density = -1 is below 0"),
    ("unknown fog distance", lambda d, p: (d["fog"].update(distance="FRAGMENT_DEPTH"), d)[1],
     "fog.distance = 'FRAGMENT_DEPTH' is not one of EYE_PLANE_ABSOLUTE, EYE_RADIAL"),
    ("colour material mode", lambda d, p: (d["materials"][0]["color_material"].update(
        mode="SHININESS"), d)[1], "color_material.mode = 'SHININESS' is not one of"),
    ("unknown light of an object", lambda d, p: (d["objects"][0].update(lights=["Moon"]), d)[1],
     "objects[0] (Far).lights[0] = 'Moon' is not one of the file's lights"),
    ("v2 key in a v1 file", lambda d, p: (d.update(version=1), d)[1],
     "is a version-2 key in a version-1 file"),
])
def test_bad_v2_files_change_nothing(painted, tmp_path, label, edit, fragment):
    painted.context.scene.classic_shading.fog.use = True
    path, doc = _exported(painted, tmp_path)
    png = tmp_path / "good.Checker.png"
    doc = edit(doc, png)
    path.write_text(json.dumps(doc))
    # the scene moves away from the file, so that an applied file would show
    painted.context.scene.classic_shading.fog.use = False
    painted.data.materials["Painted"].classic_shading.texture.env_mode = "ADD"
    before = _snapshot(painted)
    with pytest.raises(RuntimeError) as info:
        painted.ops.import_scene.classic_gl_lighting(filepath=str(path))
    message = str(info.value)
    print(f"\n{label}: {message}")
    assert "Nothing changed" in message and fragment in message, message
    assert _snapshot(painted) == before


# --- version 3: alpha ------------------------------------------------------------------------

def test_a_nan_alpha_reference_is_refused_naming_the_material(painted, tmp_path):
    """Blender's property holds a NaN that Python gives it; the state refuses it, nothing is
    written."""
    alpha = painted.data.materials["Painted"].classic_shading.alpha
    alpha.test, alpha.func, alpha.ref = True, "GREATER", float("nan")
    refused_export(painted, tmp_path, "Painted: alpha_test.ref = nan is not finite")


def test_an_alpha_reference_outside_0_1_is_clamped_as_opengl_does(painted, tmp_path):
    """Not an error: glAlphaFunc clamps ref to [0, 1]; so does the property (an infinity
    too), and the export writes what OpenGL keeps."""
    alpha = painted.data.materials["Painted"].classic_shading.alpha
    alpha.test, alpha.func = True, "GREATER"
    for value, kept in ((float("inf"), 1.0), (-3.0, 0.0), (7.5, 1.0)):
        alpha.ref = value
        assert alpha.ref == kept
        doc = gl_io.export_file(painted.context.scene, str(tmp_path / "clamped.json"))
        assert next(m for m in doc["materials"] if m["name"] == "Painted")["alpha_test"] == \
            {"func": "GREATER", "ref": kept}


def _alpha_of_painted(doc, **keys):
    painted = next(m for m in doc["materials"] if m["name"] == "Painted")
    painted.update(keys)
    doc["version"] = 3
    return doc


@pytest.mark.parametrize("label, keys, fragment", [
    ("unknown alpha function", {"alpha_test": {"func": "GREATER_THAN", "ref": 0.5}},
     "materials[0] (Painted).alpha_test.func = 'GREATER_THAN' is not one of NEVER, LESS, "
     "EQUAL, LEQUAL, GREATER, NOTEQUAL, GEQUAL, ALWAYS"),
    ("alpha reference not a number", {"alpha_test": {"func": "LESS", "ref": "half"}},
     "materials[0] (Painted).alpha_test.ref = 'half' is not a number"),
    ("unknown alpha key", {"alpha_test": {"func": "LESS", "ref": 0.5, "cutoff": 0.5}},
     "materials[0] (Painted).alpha_test.cutoff = 0.5 is not a key of this format"),
    ("unsupported blend factor", {"blend": {"src": "ONE", "dst": "ONE"}},
     "materials[0] (Painted).blend.src = 'ONE' is not supported (only "
     "glBlendFunc(SRC_ALPHA, ONE_MINUS_SRC_ALPHA))"),
    ("blend not an object", {"blend": True},
     "materials[0] (Painted).blend = True is not an object"),
])
def test_bad_v3_files_change_nothing(painted, tmp_path, label, keys, fragment):
    path, doc = _exported(painted, tmp_path)
    path.write_text(json.dumps(_alpha_of_painted(doc, **keys)))
    alpha = painted.data.materials["Painted"].classic_shading.alpha
    before = (alpha.test, alpha.func, alpha.ref, alpha.blend, _snapshot(painted))
    with pytest.raises(RuntimeError) as info:
        painted.ops.import_scene.classic_gl_lighting(filepath=str(path))
    message = str(info.value)
    print(f"\n{label}: {message}")
    assert "Nothing changed" in message and fragment in message, message
    assert (alpha.test, alpha.func, alpha.ref, alpha.blend, _snapshot(painted)) == before


def test_a_v3_key_in_a_v2_file_changes_nothing(painted, tmp_path):
    path, doc = _exported(painted, tmp_path)
    doc = _alpha_of_painted(doc, blend={})
    doc["version"] = 2
    path.write_text(json.dumps(doc))
    with pytest.raises(RuntimeError, match=r"materials\[0\] \(Painted\)\.blend = \{.*\} is a "
                                           r"version-3 key in a version-2 file"):
        painted.ops.import_scene.classic_gl_lighting(filepath=str(path))
    assert not painted.data.materials["Painted"].classic_shading.alpha.blend
