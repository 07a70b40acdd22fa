"""The OpenGL lighting export and import: the format, the forms, errors and round trips."""

import json
import math
import os
import subprocess
import tomllib

import numpy as np
import pytest

import needs
from classic_shading.addon.files import gl_io
from classic_shading.addon.lighting import gl_export, gl_import, gl_writers
from export_files import bad_file_beside_a_scene, scene_snapshot, valid_document
from scenes import builders as scenes

with open(os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(
    __file__)))), "blender_manifest.toml"), "rb") as _f:
    MANIFEST_VERSION = tomllib.load(_f)["version"]  # the one place the version is written


def export(scene, **options):
    text, doc = gl_io.export_text(scene, **options)
    return doc


@pytest.fixture
def three(bpy_clean):
    scene = scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    return scene


def test_document_follows_the_specification(three, bpy_clean):
    doc = export(three)
    assert doc["schema"] == "classic-shading.gl-lighting" and doc["version"] == 1
    assert doc["generator"].startswith(f"classic_shading {MANIFEST_VERSION}, ")
    assert "Blender" in doc["generator"]
    assert set(doc) == {"schema", "version", "generator", "frame", "axes", "camera",
                        "light_model", "lights", "materials", "warnings"}
    lights = {e["name"]: e for e in doc["lights"]}
    assert [e["gl_light"] for e in doc["lights"]] == [0, 1, 2]
    sun, point, spot = lights["Sun"], lights["Point"], lights["Spot"]
    # w = 0: a direction pointing TOWARDS the light (the sun shines along its local -Z)
    M = np.array(bpy_clean.data.objects["Sun"].matrix_world)
    assert sun["position"][3] == 0.0
    assert np.allclose(sun["position"][:3], M[:3, 2] / np.linalg.norm(M[:3, 2]), atol=1e-6, rtol=0)
    assert (sun["spot_cutoff"], sun["spot_exponent"]) == (180.0, 0.0)
    assert (sun["constant_attenuation"], sun["linear_attenuation"],
            sun["quadratic_attenuation"]) == (1.0, 0.0, 0.0)
    assert point["position"] == [2.0, -2.5, 1.5, 1.0]
    # Blender's float32 property: within half its spacing of 0.05
    assert np.isclose(point["linear_attenuation"], 0.05, rtol=0,
                      atol=np.spacing(np.float32(0.05)) / 2) and point["spot_cutoff"] == 180.0
    # non-spot lights: OpenGL's default (0, 0, -1) in eye space = the camera's view direction
    cam = np.array(bpy_clean.data.objects["Camera"].matrix_world)
    assert np.allclose(point["spot_direction"], -cam[:3, 2], atol=1e-6, rtol=0)
    # Blender's spot size is the full cone: the cutoff is half of it
    assert np.isclose(spot["spot_cutoff"], 25.0, atol=1e-4, rtol=0) and spot["spot_exponent"] == 8.0
    Ms = np.array(bpy_clean.data.objects["Spot"].matrix_world)
    assert np.allclose(spot["spot_direction"], -Ms[:3, 2] / np.linalg.norm(Ms[:3, 2]),
                       atol=1e-6, rtol=0)
    V = np.array(doc["camera"]["view_matrix"])
    assert np.allclose(V @ cam, np.eye(4), atol=1e-6, rtol=0)
    assert doc["camera"]["resolution"] == [64, 64]
    P = np.array(doc["camera"]["projection_matrix"])
    ndc = P @ V @ np.array([0.0, 0.0, 0.0, 1.0])
    assert np.allclose(ndc[:2] / ndc[3], 0.0, atol=1e-6, rtol=0)  # the sphere's centre is centred
    mat = doc["materials"][0]
    assert mat["name"] == "Shiny" and mat["shade_model"] == "SMOOTH" and mat["mode"] == "pixel"
    assert any("per-pixel" in w for w in doc["warnings"])
    assert doc["light_model"] == {"ambient": [0.2, 0.2, 0.2, 1.0], "local_viewer": True,
                                  "two_side": False, "color_control": "SINGLE_COLOR"}


def test_eye_frame_and_gl_axes(three):
    world = export(three)
    eye = export(three, frame="eye")
    gl = export(three, axes="gl")
    V = np.array(world["camera"]["view_matrix"])
    for w, e, g in zip(world["lights"], eye["lights"], gl["lights"]):
        assert np.allclose(V @ np.array(w["position"]), e["position"], atol=1e-5, rtol=0)
        x, y, z, h = w["position"]
        assert np.allclose(g["position"], [x, z, -y, h], atol=1e-6, rtol=0)
    # the GL-axes view matrix maps GL-axes world points to the same eye points
    Vg = np.array(gl["camera"]["view_matrix"])
    p = np.array([0.3, -0.2, 0.9, 1.0])
    assert np.allclose(V @ p, Vg @ np.array([p[0], p[2], -p[1], 1.0]), atol=1e-6, rtol=0)
    # spot direction of a point light in the eye frame: OpenGL's default exactly
    point = next(e for e in eye["lights"] if e["name"] == "Point")
    assert np.allclose(point["spot_direction"], [0, 0, -1], atol=1e-6, rtol=0)


def test_only_what_reaches_the_render(three, bpy_clean):
    bpy = bpy_clean
    scenes.add_light("Hidden", "POINT", (0, -3, 0)).hide_render = True
    scenes.add_light("Dark", "POINT", (0, -3, 0), ambient=(0, 0, 0, 1), diffuse=(0, 0, 0, 1),
                     specular=(0, 0, 0, 1))
    scenes.add_light("Panel", "AREA", (0, -3, 2))
    unused = scenes.add_material("Unused", use=True)
    hidden_obj = scenes.add_sphere("Ghost", material=unused)
    hidden_obj.hide_render = True
    doc = export(three)
    names = [e["name"] for e in doc["lights"]]
    assert "Hidden" not in names and "Dark" not in names
    assert [m["name"] for m in doc["materials"]] == ["Shiny"]
    text = "\n".join(doc["warnings"])
    assert "Hidden: is hidden or disabled for rendering; left out" in text
    assert "Dark: gives no classic material anything" in text
    panel = next(e for e in doc["lights"] if e["name"] == "Panel")
    assert (panel["type"], panel["spot_cutoff"], panel["spot_exponent"]) == ("SPOT", 90.0, 1.0)
    assert "Panel: an Area light is exported as a SPOT with cutoff 90" in text
    del bpy


def test_no_camera(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.data.objects.remove(bpy_clean.data.objects["Camera"])
    doc = export(bpy_clean.context.scene)
    assert doc["camera"] is None
    with pytest.raises(gl_export.ExportError, match="needs a scene camera"):
        export(bpy_clean.context.scene, frame="eye")


def test_shininess_beyond_128_and_zero(three, bpy_clean):
    bpy_clean.data.materials["Shiny"].classic_shading.shininess = 500.0
    doc = export(three)
    assert doc["materials"][0]["shininess"] == 500.0
    assert any("shininess 500 is beyond OpenGL's 0..128" in w for w in doc["warnings"])
    c = gl_writers.to_c(doc)
    assert "GL_SHININESS, 128.0f" in c
    bpy_clean.data.materials["Shiny"].classic_shading.shininess = 0.0
    assert any("shininess 0: Mesa departs" in w for w in export(three)["warnings"])


def _compile(tmp_path, source, name="state.c"):
    needs.check(needs.has_c_compiler(), needs.C_COMPILER)  # in CI a missing compiler fails
    path = tmp_path / name
    path.write_text(source)
    r = subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", str(path), "-o",
                        str(tmp_path / "state.o")], capture_output=True, text=True)
    return r


@pytest.mark.parametrize("frame, axes", [("world", "blender"), ("eye", "gl")])
def test_c_form_compiles(three, tmp_path, frame, axes):
    text, doc = gl_io.export_text(three, form="c", frame=frame, axes=axes)
    r = _compile(tmp_path, text)
    assert r.returncode == 0, r.stderr + text
    assert "glEnable(GL_NORMALIZE);" in text and "glClampColor(GL_CLAMP_VERTEX_COLOR" in text
    if frame == "world":
        assert "glLoadMatrixf((const GLfloat[]){" in text
    else:
        assert "glLoadIdentity();" in text
    assert "glLightfv(GL_LIGHT0, GL_POSITION" in text
    assert 'classic_shading_material("Shiny")' not in text and \
        'strcmp(name, "Shiny")' in text


def test_nine_lights_and_the_c_form(three, tmp_path):
    for i in range(6):
        scenes.add_light(f"Extra{i}", "POINT", (i, -3, 1), diffuse=(0.1 * i, 0.1, 0.1, 1))
    doc = export(three)
    assert len(doc["lights"]) == 9 and doc["lights"][8]["gl_light"] is None
    with pytest.raises(gl_export.ExportError, match="is more than OpenGL's 8 lights"):
        gl_io.export_text(three, form="c")
    text, _ = gl_io.export_text(three, form="c", keep_strongest=True)
    assert "GL_LIGHT7" in text and "not among the 8 strongest" in text
    assert _compile(tmp_path, text).returncode == 0


def test_failed_export_writes_nothing(three, bpy_clean, tmp_path):
    target = tmp_path / "state.json"
    target.write_text("previous")
    bpy_clean.data.lights["Point"].classic_shading.diffuse = (math.nan, 0, 0, 1)
    with pytest.raises(RuntimeError, match="Point: diffuse\\[0\\] = nan"):
        bpy_clean.ops.export_scene.classic_gl_lighting(filepath=str(target))
    assert target.read_text() == "previous"
    assert os.listdir(tmp_path) == ["state.json"]


@pytest.mark.parametrize("form, frame, axes", [("JSON", "WORLD", "BLENDER"), ("C", "EYE", "GL"),
                                              ("GLSL", "WORLD", "GL")])
def test_export_operator_writes_what_its_options_name(three, bpy_clean, tmp_path, form, frame,
                                                      axes):
    """Blender's identifiers are upper case, the file format's (and export_gl.py's) lower."""
    path = tmp_path / f"state{gl_io.EXTENSIONS[form.lower()]}"
    assert bpy_clean.ops.export_scene.classic_gl_lighting(
        filepath=str(path), form=form, frame=frame, axes=axes) == {"FINISHED"}
    text, doc = gl_io.export_text(three, form.lower(), frame.lower(), axes.lower())
    assert (doc["frame"], doc["axes"]) == (frame.lower(), axes.lower())
    written = path.read_text()
    strip = [ln for ln in text.splitlines() if "generator" not in ln]
    assert [ln for ln in written.splitlines() if "generator" not in ln] == strip


def _numbers(doc, path=""):
    if isinstance(doc, dict):
        for k, v in doc.items():
            if k != "warnings" and k != "generator":
                yield from _numbers(v, f"{path}.{k}")
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield from _numbers(v, f"{path}[{i}]")
    else:
        yield path, doc


def assert_same_numbers(a, b, tol=3e-7):
    na, nb = dict(_numbers(a)), dict(_numbers(b))
    assert na.keys() == nb.keys()
    for k in na:
        if isinstance(na[k], float):
            assert abs(na[k] - nb[k]) <= tol * max(1.0, abs(na[k])), (k, na[k], nb[k])
        else:
            assert na[k] == nb[k], (k, na[k], nb[k])


@pytest.mark.parametrize("frame, axes", [("world", "blender"), ("eye", "gl")])
def test_round_trip_export_import_export(three, bpy_clean, tmp_path, frame, axes):
    path = tmp_path / "state.json"
    first = gl_io.export_file(three, str(path), frame=frame, axes=axes)
    # move everything away, then import the file back
    for obj in bpy_clean.data.objects:
        if obj.type == "LIGHT":
            obj.location = (9, 9, 9)
            obj.rotation_euler = (1, 2, 3)
            obj.data.classic_shading.diffuse = (0, 1, 0, 1)
    bpy_clean.data.materials["Shiny"].classic_shading.shininess = 3.0
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    again = export(three, frame=frame, axes=axes)
    assert_same_numbers(first, again)  # float32 rotations: directions agree to 3e-7


def test_round_trip_of_a_hand_written_file(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    doc = {
        "schema": "classic-shading.gl-lighting", "version": 1, "frame": "world",
        "axes": "gl", "camera": None,
        "light_model": {"ambient": [0.1, 0.1, 0.1, 1.0], "local_viewer": False,
                        "two_side": True, "color_control": "SEPARATE_SPECULAR_COLOR"},
        "lights": [
            {"name": "Key", "type": "SPOT", "ambient": [0, 0, 0, 1], "diffuse": [1, 0.9, 0.8, 1],
             "specular": [1, 1, 1, 1], "position": [1, 3, 2, 1], "spot_direction": [0, -1, 0],
             "spot_cutoff": 30, "spot_exponent": 4, "constant_attenuation": 1,
             "linear_attenuation": 0.1, "quadratic_attenuation": 0.01},
            {"name": "Sky", "type": "DIRECTIONAL", "ambient": [0.05, 0.05, 0.1, 1],
             "diffuse": [0.2, 0.2, 0.4, 1], "specular": [0, 0, 0, 1], "position": [0, 1, 0, 0]},
        ],
        "materials": [{"name": "Shiny", "ambient": [0.1, 0.1, 0.1, 1],
                       "diffuse": [0.5, 0.5, 0.5, 1], "specular": [0.8, 0.8, 0.8, 1],
                       "emission": [0, 0, 0, 1], "shininess": 32, "shade_model": "FLAT"}],
    }
    path = tmp_path / "hand.json"
    path.write_text(json.dumps(doc))
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path), replace_lights=True)
    scene = bpy_clean.context.scene
    assert sorted(o.name for o in scene.objects if o.type == "LIGHT") == ["Key", "Sky"]
    mat = bpy_clean.data.materials["Shiny"].classic_shading
    assert (mat.mode, mat.flat_rule) == ("FLAT", "PROVOKING")  # a GL program's GL_FLAT
    out = export(scene, axes="gl")
    lights = {e["name"]: e for e in out["lights"]}
    for e in doc["lights"]:
        got = lights[e["name"]]
        for key in ("ambient", "diffuse", "specular", "position"):
            assert np.allclose(got[key], e[key], atol=3e-7, rtol=0), (e["name"], key)
        if e["type"] == "SPOT":
            assert np.allclose(got["spot_direction"], e["spot_direction"], atol=3e-7, rtol=0)
            assert np.isclose(got["spot_cutoff"], e["spot_cutoff"], atol=1e-5, rtol=0)
    assert out["light_model"] == doc["light_model"]
    m = out["materials"][0]
    assert m["shininess"] == 32.0 and m["shade_model"] == "FLAT"


def _with(change):
    doc = valid_document()
    change(doc)
    return json.dumps(doc)


BAD_FILES = [
    ("wrong schema", _with(lambda d: d.update(schema="something.else")), "schema"),
    ("version 4", _with(lambda d: d.update(version=4)), "version = 4"),
    ("v2 key in v1", _with(lambda d: d.update(fog={"mode": "EXP"})), "fog = {"),
    ("missing lights", _with(lambda d: d.pop("lights")), "lights = None is missing"),
    ("missing light key", _with(lambda d: d["lights"][0].pop("diffuse")),
     "lights[0].diffuse = None is missing"),
    ("unknown key", _with(lambda d: d["lights"][0].update(color=[1, 1, 1, 1])),
     "lights[0].color"),
    ("NaN", '{"schema": NaN}', "NaN"),
    ("negative attenuation", _with(lambda d: d["lights"][0].update(linear_attenuation=-1)),
     "lights[0] (L).linear_attenuation = -1 is below 0"),
    ("cutoff 120", _with(lambda d: d["lights"][0].update(
        type="SPOT", spot_cutoff=120, spot_direction=[0, 0, -1])),
     "lights[0] (L).spot_cutoff = 120.0 is outside 0..90 and not 180"),
    ("string colour", _with(lambda d: d["lights"][0].update(diffuse="white")),
     "lights[0] (L).diffuse = 'white' is not a list of 4 numbers"),
    ("not JSON", "glLightfv(GL_LIGHT0, GL_DIFFUSE, white);", "is not JSON"),
    ("eye frame, no camera", _with(lambda d: d.update(frame="eye")), "camera = None is null"),
    ("directional with w=1", _with(lambda d: d["lights"][0].update(type="DIRECTIONAL")),
     "position[3] = 1.0 must be 0 for a DIRECTIONAL light"),
]


@pytest.mark.parametrize("label, text, fragment", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_files_are_refused_and_change_nothing(bpy_clean, tmp_path, label, text, fragment):
    path, before = bad_file_beside_a_scene(bpy_clean, tmp_path, text)
    with pytest.raises(RuntimeError) as info:
        bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path), replace_lights=True)
    print(f"\n{label}: {info.value}")
    assert fragment in str(info.value)
    assert scene_snapshot(bpy_clean) == before


def test_huge_file_is_refused_unread(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    path = tmp_path / "huge.json"
    with open(path, "wb") as f:
        f.seek(gl_import.MAX_BYTES + 10)
        f.write(b"}")
    before = scene_snapshot(bpy_clean)
    with pytest.raises(RuntimeError, match="is larger than the 16777216 bytes"):
        bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    assert scene_snapshot(bpy_clean) == before


def test_the_many_objects_render_test_agrees_with_renders(bpy_clean):
    """``gather.render_test`` (every object at once: the view layer and the collections hidden
    from rendering looked up once) says what ``gather.renders`` says of each object."""
    from classic_shading.addon.scene import gather

    bpy = bpy_clean
    scenes.clear()
    scene = bpy.context.scene
    plain = scenes.add_sphere("Plain")
    scenes.add_sphere("Off").hide_render = True
    hidden, excluded, inner = (bpy.data.collections.new(n) for n in ("Hidden", "Out", "Inner"))
    for coll in (hidden, excluded):
        scene.collection.children.link(coll)
    hidden.children.link(inner)
    hidden.hide_render = True
    both = scenes.add_sphere("Both")  # in the scene's collection and in a hidden one
    hidden.objects.link(both)
    for name, coll in (("Away", excluded), ("Nested", inner)):
        obj = bpy.data.objects.new(name, plain.data)
        coll.objects.link(obj)
    layer = bpy.context.view_layer
    layer.layer_collection.children["Out"].exclude = True
    layer.update()
    test = gather.render_test(layer)
    seen = {o.name: (gather.renders(o, layer), test(o)) for o in scene.objects}
    assert all(a == b for a, b in seen.values()), seen
    assert {n for n, (a, _) in seen.items() if a} == {"Plain", "Nested"}, seen
    assert all(gather.render_test(None)(o) == gather.renders(o, None) for o in scene.objects)
