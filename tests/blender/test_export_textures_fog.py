"""Version 2 of the lighting file: textures (PNG beside the file), colour material, fog and
per-object lights in the JSON, C and GLSL forms; the import reads them back exactly."""

import json
import subprocess

import numpy as np
import pytest

import needs
from classic_shading.addon.files import gl_io
from classic_shading.addon.lighting import gl_import, gl_writers, png_codes
from scenes import v2

FOG = {"mode": "LINEAR", "start": 4.0, "end": 9.0, "color": (0.7, 0.7, 0.8, 1.0),
       "distance": "EYE_RADIAL"}


def _scene():
    return v2.textured_scene(env_mode="BLEND", color_material="AMBIENT_AND_DIFFUSE", fog=FOG)


def test_document_carries_version_2(bpy_clean, tmp_path):
    _scene()
    doc = gl_io.export_file(bpy_clean.context.scene, str(tmp_path / "a.json"))
    assert doc["version"] == 2
    painted = next(m for m in doc["materials"] if m["name"] == "Painted")
    assert painted["texture"] == {"image": "a.Checker.png", "uv_map": "UVMap",
                                  "env_mode": "BLEND", "env_color": [0.1, 0.6, 0.9, 1.0],
                                  "filter": "NEAREST", "wrap": "REPEAT", "format": "RGBA"}
    assert painted["color_material"] == {"mode": "AMBIENT_AND_DIFFUSE", "attribute": "Col"}
    plain = next(m for m in doc["materials"] if m["name"] == "Plain")
    assert "texture" not in plain and "color_material" not in plain
    assert doc["fog"] == {"mode": "LINEAR", "density": 1.0, "start": 4.0, "end": 9.0,
                          "color": [0.7, 0.7, 0.8, 1.0], "distance": "EYE_RADIAL"}
    assert doc["objects"] == [{"name": "Far", "materials": ["Plain"], "lights": ["Sky"]}]
    # the PNG holds the image's codes exactly, rows flipped as PNG wants them
    data = (tmp_path / "a.Checker.png").read_bytes()
    assert (png_codes.decode(data) == v2.checker_codes()).all()


def test_version_is_1_without_a_version_2_key(bpy_clean):
    scene = _scene()
    mat = bpy_clean.data.materials["Painted"].classic_shading
    mat.texture.use = mat.color_material.use = False
    scene.classic_shading.fog.use = False
    bpy_clean.data.objects["Key"].light_linking.receiver_collection = None
    _, doc = gl_io.export_text(scene)
    assert doc["version"] == 1
    assert not {"fog", "objects"} & set(doc)
    assert all("texture" not in m and "color_material" not in m for m in doc["materials"])


def _reset(bpy):
    """Undo every version-2 setting of _scene() (and drop its image)."""
    scene = bpy.context.scene
    mat = bpy.data.materials["Painted"].classic_shading
    mat.texture.use = mat.color_material.use = False
    mat.texture.image = None
    bpy.data.images.remove(bpy.data.images["Checker"])
    scene.classic_shading.fog.use = False
    bpy.data.objects["Key"].light_linking.receiver_collection = None


@pytest.mark.parametrize("frame, axes", [("world", "blender"), ("eye", "gl")])
def test_round_trip_export_import_export(bpy_clean, tmp_path, frame, axes):
    scene = _scene()
    path = tmp_path / "scene.json"
    gl_io.export_file(scene, str(path), frame=frame, axes=axes)
    first, png = path.read_text(), (tmp_path / "scene.Checker.png").read_bytes()
    _reset(bpy_clean)
    _, cleared = gl_io.export_text(scene, frame=frame, axes=axes)
    assert cleared["version"] == 1  # the reset really removed every version-2 setting
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    image = bpy_clean.data.materials["Painted"].classic_shading.texture.image
    assert image.name == "Checker"
    assert (png_codes.codes_of(gl_io.gather_mod.texels_of(image)) == v2.checker_codes()).all()
    gl_io.export_file(scene, str(path), frame=frame, axes=axes)
    a, b = json.loads(first), json.loads(path.read_text())
    # the lights' directions go through a float32 rotation in Blender: 1 ulp (as for v1,
    # tests/blender/test_export.py); everything else, version 2's keys all included, is exact
    for la, lb in zip(a["lights"], b["lights"]):
        for key in ("position", "spot_direction"):
            assert np.allclose(la.pop(key), lb.pop(key), rtol=0, atol=3e-7), key
    assert a == b
    assert (tmp_path / "scene.Checker.png").read_bytes() == png
    # which lights reach which object, as Blender sees it after the import
    g = gl_io.gather_mod.gather(scene)
    assert [light.name for light in g.state.lights_reaching("Far")] == ["Sky"]
    assert [light.name for light in g.state.lights_reaching("Board")] == ["Key", "Sky"]


def test_import_into_the_same_scene_reuses_the_image(bpy_clean, tmp_path):
    scene = _scene()
    path = tmp_path / "s.json"
    gl_io.export_file(scene, str(path))
    before = len(bpy_clean.data.images)
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    assert len(bpy_clean.data.images) == before  # same name, same codes: the same image
    assert bpy_clean.data.materials["Painted"].classic_shading.texture.image.name == "Checker"


def test_png_codec_against_blender(bpy_clean, tmp_path):
    """Our PNG writer read by Blender's loader, and a PNG Blender writes (with its own row
    filters and compression) read by ours: the same codes both ways."""
    codes = v2.checker_codes(13, 7)  # odd sizes: no row padding hides
    ours = tmp_path / "ours.png"
    ours.write_bytes(png_codes.encode(codes))
    image = bpy_clean.data.images.load(str(ours))
    assert (png_codes.codes_of(gl_io.gather_mod.texels_of(image)) == codes).all()
    made = v2.add_image("Made", codes)
    made.filepath_raw = str(tmp_path / "blender.png")
    made.file_format = "PNG"
    made.save()
    assert (png_codes.decode((tmp_path / "blender.png").read_bytes()) == codes).all()


def _compile(tmp_path, source):
    needs.check(needs.has_c_compiler(), needs.C_COMPILER)
    path = tmp_path / "state.c"
    path.write_text(source)
    return subprocess.run(["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", str(path),
                           "-o", str(tmp_path / "state.o")], capture_output=True, text=True)


def test_c_form_compiles_and_makes_the_calls(bpy_clean, tmp_path):
    scene = _scene()
    text, _ = gl_io.export_text(scene, form="c")
    r = _compile(tmp_path, text)
    assert r.returncode == 0, r.stderr
    for call in ("glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, 8, 4, 0, GL_RGBA, GL_UNSIGNED_BYTE, "
                 "classic_shading_texels_0);",
                 "glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_BLEND);",
                 "glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);",
                 "glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);",
                 "glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);",
                 "glEnable(GL_COLOR_MATERIAL);", "glFogi(GL_FOG_MODE, GL_LINEAR);",
                 "glFogi(GL_FOG_DISTANCE_MODE_NV, GL_EYE_RADIAL_NV);", "glEnable(GL_FOG);",
                 'if (strcmp(name, "Far") == 0) { glDisable(GL_LIGHT0); glEnable(GL_LIGHT1);'):
        assert call in text, call
    # the texels in the C form are the image's codes, bottom row first
    opening = "classic_shading_texels_0[128] = {"
    start = text.index(opening) + len(opening)
    values = [int(x) for x in text[start:text.index("};", start)].replace(",", " ").split()]
    assert values == list(v2.checker_codes().reshape(-1))


def test_c_form_without_texels_is_refused(bpy_clean):
    scene = _scene()
    _, doc = gl_io.export_text(scene)
    with pytest.raises(gl_io.StateError, match="Painted: texture.image = 'Checker.png' has no "
                                               "texels"):
        gl_writers.to_c(doc)


def test_glsl_form_declares_the_version_2_state(bpy_clean):
    text, _ = gl_io.export_text(_scene(), form="glsl")
    for line in ("const bool classic_fog = true;", "const int classic_fog_mode = CLASSIC_LINEAR;",
                 "const bool classic_fog_radial = true;",
                 "const int classic_material_Painted_env_mode = CLASSIC_BLEND;",
                 "const int classic_material_Painted_color_material = 0;",
                 "const bool classic_object_Far_lights[2] = bool[2](false, true);",
                 "vec4 classic_shading_texture_env(", "vec4 classic_shading_fragment("):
        assert line in text, line


def test_parse_fills_version_2_defaults_and_reads_version_1():
    doc = {"schema": "classic-shading.gl-lighting", "version": 2, "frame": "world",
           "axes": "blender", "light_model": {}, "lights": [], "materials": [
               {"name": "M", "texture": {"image": "t.png"},
                "color_material": {"attribute": "Col"}}], "fog": {}}
    parsed = gl_import.parse(json.dumps(doc))
    assert parsed["materials"][0]["texture"] == {
        "image": "t.png", "uv_map": "", "env_mode": "MODULATE", "env_color": [0, 0, 0, 0],
        "filter": "LINEAR", "wrap": "REPEAT", "format": "RGBA"}
    assert parsed["materials"][0]["color_material"]["mode"] == "AMBIENT_AND_DIFFUSE"
    assert parsed["fog"] == {"mode": "EXP", "density": 1.0, "start": 0.0, "end": 1.0,
                             "color": [0, 0, 0, 0], "distance": "EYE_PLANE_ABSOLUTE"}
    doc["version"] = 1
    with pytest.raises(gl_import.GLFileError, match="version-2 key in a version-1 file"):
        gl_import.parse(json.dumps(doc))


def test_texture_float_image_is_written_as_codes_with_a_warning(bpy_clean, tmp_path):
    scene = _scene()
    image = bpy_clean.data.images.new("Float", 2, 2, alpha=True, float_buffer=True)
    image.pixels.foreach_set(np.array([0.5, 1.5, -1.0, 1.0] * 4, np.float32))
    bpy_clean.data.materials["Painted"].classic_shading.texture.image = image
    doc = gl_io.export_file(scene, str(tmp_path / "f.json"))
    assert any("Float: a float image; written as 8-bit codes" in w for w in doc["warnings"])
    codes = png_codes.decode((tmp_path / "f.Float.png").read_bytes())
    assert (codes == [128, 255, 0, 255]).all()


GLSL_MAIN = """
uniform sampler2D classic_texture_Painted;
varying vec3 P; varying vec3 N; varying vec2 uv;
void main() {
    vec4 pri; vec3 sec;
    classic_shading_colors(P, normalize(N), classic_material_Painted, pri, sec);
    vec4 t = classic_shading_texture_env(pri, texture2D(classic_texture_Painted, uv),
        classic_material_Painted_env_mode, classic_material_Painted_rgb,
        classic_material_Painted_env_color);
    gl_FragColor = classic_shading_fragment(t, sec, P) + vec4(0.0 * classic_fog_density);
}
"""


def test_glsl_form_compiles_in_mesa(bpy_clean):
    """The GLSL form, with a fragment shader that uses its version-2 functions, compiles as
    GLSL 1.20 in Mesa (compiled, not run: the replay is what runs the state)."""
    text, _ = gl_io.export_text(_scene(), form="glsl")
    _compiles_in_mesa(text + GLSL_MAIN)


def _compiles_in_mesa(source):
    """``source`` compiles as a GLSL 1.20 fragment shader in Mesa (skipped without it)."""
    import gl_offscreen

    ok, why = gl_offscreen.available()
    needs.check(ok, needs.MESA, why)
    with gl_offscreen.Offscreen(4, 4) as gl:
        GL = gl.GL
        shader = GL.glCreateShader(GL.GL_FRAGMENT_SHADER)
        GL.glShaderSource(shader, "#version 120\n" + source)
        GL.glCompileShader(shader)
        log = GL.glGetShaderInfoLog(shader)
        assert GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS) == 1, log
        GL.glDeleteShader(shader)


def test_import_of_light_links_replaces_its_own_collection_and_names_a_users(bpy_clean,
                                                                            tmp_path):
    scene = _scene()
    path = tmp_path / "links.json"
    gl_io.export_file(scene, str(path))
    key = bpy_clean.data.objects["Key"]
    user = key.light_linking.receiver_collection  # the scene's own "Key receivers"
    warnings = gl_io.import_file(scene, str(path))
    assert any("Key: its receiver collection 'Key receivers' is replaced" in w for w in warnings)
    made = key.light_linking.receiver_collection
    assert made is not user and made.name == "Key light links"
    assert [o.name for o in made.objects] == ["Far"]
    assert [link.light_linking.link_state for link in made.collection_objects] == ["EXCLUDE"]
    assert bpy_clean.data.objects["Sky"].light_linking.receiver_collection is None
    count = len(bpy_clean.data.collections)
    warnings = gl_io.import_file(scene, str(path))  # again: its own collection, replaced
    assert not any("replaced" in w for w in warnings)
    assert len(bpy_clean.data.collections) == count
    doc = json.loads(path.read_text())
    doc["objects"][0]["name"] = "Nowhere"
    path.write_text(json.dumps(doc))
    warnings = gl_io.import_file(scene, str(path))
    assert any("Nowhere: no object of this name in the scene" in w for w in warnings)
    assert key.light_linking.receiver_collection is None  # the file: Key reaches every object


# --- version 3: the alpha test and blending --------------------------------------------------

def _alpha_scene():
    return v2.textured_scene(env_mode="MODULATE", alpha_test=("GEQUAL", 0.5), blend=True,
                             wall=True)


def test_document_carries_version_3_only_with_alpha(bpy_clean, tmp_path):
    scene = _alpha_scene()
    doc = gl_io.export_file(scene, str(tmp_path / "a.json"))
    assert doc["version"] == 3
    painted = next(m for m in doc["materials"] if m["name"] == "Painted")
    assert painted["alpha_test"] == {"func": "GEQUAL", "ref": 0.5}
    assert painted["blend"] == {"src": "SRC_ALPHA", "dst": "ONE_MINUS_SRC_ALPHA"}
    assert any("Painted: blended" in w and "back to front" in w for w in doc["warnings"])
    wall = next(m for m in doc["materials"] if m["name"] == "Wall")
    assert "alpha_test" not in wall and "blend" not in wall
    alpha = bpy_clean.data.materials["Painted"].classic_shading.alpha
    alpha.test = False
    assert gl_io.export_text(scene)[1]["version"] == 3  # blending alone is version 3
    alpha.blend = False
    assert gl_io.export_text(scene)[1]["version"] == 2  # the texture remains: version 2


def test_round_trip_of_alpha_export_import_export(bpy_clean, tmp_path):
    scene = _alpha_scene()
    path = tmp_path / "alpha.json"
    gl_io.export_file(scene, str(path))
    first = json.loads(path.read_text())
    alpha = bpy_clean.data.materials["Painted"].classic_shading.alpha
    alpha.test, alpha.func, alpha.ref, alpha.blend = False, "ALWAYS", 0.0, False
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    assert (alpha.test, alpha.func, alpha.ref, alpha.blend) == (True, "GEQUAL", 0.5, True)
    gl_io.export_file(scene, str(path))
    again = json.loads(path.read_text())
    assert [m.get("alpha_test") for m in again["materials"]] == \
        [m.get("alpha_test") for m in first["materials"]]
    assert [m.get("blend") for m in again["materials"]] == \
        [m.get("blend") for m in first["materials"]]
    # a version-2 file switches alpha off again (absent: off, as OpenGL starts)
    alpha.blend = alpha.test = False
    gl_io.export_file(scene, str(tmp_path / "v2.json"))
    alpha.blend = alpha.test = True
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(tmp_path / "v2.json"))
    assert not alpha.test and not alpha.blend


def test_c_form_sets_alpha_per_material_and_compiles(bpy_clean, tmp_path):
    text, _ = gl_io.export_text(_alpha_scene(), form="c")
    r = _compile(tmp_path, text)
    assert r.returncode == 0, r.stderr
    painted = text[text.index("void classic_shading_material_Painted(void)"):]
    painted = painted[:painted.index("\n}")]
    for call in ("glAlphaFunc(GL_GEQUAL, 0.5f);", "glEnable(GL_ALPHA_TEST);",
                 "glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);", "glEnable(GL_BLEND);",
                 "glDepthMask(GL_FALSE);"):
        assert call in painted, call
    wall = text[text.index("void classic_shading_material_Wall(void)"):]
    wall = wall[:wall.index("\n}")]
    for call in ("glDisable(GL_ALPHA_TEST);", "glDisable(GL_BLEND);", "glDepthMask(GL_TRUE);"):
        assert call in wall, call
    assert "back to front" in text


def test_glsl_form_declares_alpha_and_compiles_in_mesa(bpy_clean):
    text, _ = gl_io.export_text(_alpha_scene(), form="glsl")
    for line in ("const int classic_material_Painted_alpha_func = CLASSIC_GEQUAL;",
                 "const float classic_material_Painted_alpha_ref = 0.5;",
                 "const bool classic_material_Painted_blend = true;",
                 "const int classic_material_Wall_alpha_func = CLASSIC_ALWAYS;",
                 "const bool classic_material_Wall_blend = false;",
                 "bool classic_shading_alpha_test(float a, int func, float ref)"):
        assert line in text, line
    _compiles_in_mesa(text + GLSL_MAIN.replace("    gl_FragColor = ", """\
    vec4 c = classic_shading_fragment(t, sec, P);
    if (!classic_shading_alpha_test(c.a, classic_material_Painted_alpha_func,
                                    classic_material_Painted_alpha_ref)) discard;
    gl_FragColor = """))


def test_parse_fills_version_3_defaults_and_refuses_them_in_older_files():
    doc = {"schema": "classic-shading.gl-lighting", "version": 3, "frame": "world",
           "axes": "blender", "light_model": {}, "lights": [], "materials": [
               {"name": "M", "alpha_test": {}, "blend": {}},
               {"name": "N", "alpha_test": {"func": "LESS", "ref": 7.5}}]}
    parsed = gl_import.parse(json.dumps(doc))
    assert parsed["materials"][0]["alpha_test"] == {"func": "ALWAYS", "ref": 0.0}
    assert parsed["materials"][0]["blend"] == {"src": "SRC_ALPHA", "dst": "ONE_MINUS_SRC_ALPHA"}
    assert parsed["materials"][1]["alpha_test"] == {"func": "LESS", "ref": 7.5}  # GL clamps it
    for version in (1, 2):
        doc["version"] = version
        with pytest.raises(gl_import.GLFileError,
                           match=rf"materials\[0\] \(M\)\.alpha_test = .* is a version-3 key "
                                 rf"in a version-{version} file \(write version 3\)"):
            gl_import.parse(json.dumps(doc))
    doc["version"] = 4
    with pytest.raises(gl_import.GLFileError, match="version = 4 is not 1, 2 or 3"):
        gl_import.parse(json.dumps(doc))
