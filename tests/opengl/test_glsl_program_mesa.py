"""The program form (``--form glsl-program``: GLSL 1.20 and GLSL ES 3.00 shaders) run in Mesa
as a GL program runs it (scripts/_gl_program_replay.py), against the float64 reference at the
same pixel centres, off triangle edges and texel boundaries, per mode; Gouraud and flat also
against fixed-function Mesa replaying the same document, in 8 bits. The scenes are the
replay's (tests/opengl/test_gl_replay.py, tests/opengl/test_gl_replay_textures_fog.py); the stiff
cases are in tests/opengl/test_glsl_program_stability.py. Before and after: the GLSL form's
emulation function run the same way on a Phong material and two-sided lighting."""

import json
import math
import subprocess
import sys
from pathlib import Path

import gl_offscreen

import numpy as np
import pytest

import _gl_program_replay as gl_program_replay
import gl_replay
import needs
import program_check as pc
from classic_shading.addon.files import gl_io, gl_program_io
from classic_shading.addon.lighting import gl_writers, glsl_program
from figures import hold
from scenes import builders as scenes, v2
from tolerances import PROGRAM_FLOAT32, PROGRAM_TARGET, PROGRAM_VS_FIXED_CODES

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)
ROOT = Path(__file__).parents[2]
MODES = ("pixel", "gouraud", "flat")


def sphere(mode, **model):
    """The replay's coarse sphere under a Sun, a Point and a Spot, 96 x 96, flat by the
    provoking vertex; ``model``: the scene's light-model settings."""
    scene = scenes.coarse_sphere_scene(mode.upper(), resolution=(96, 96), flat_rule="PROVOKING")
    for key, value in model.items():
        setattr(scene.classic_shading, key, value)
    return scene


def phong(mode):
    scene = sphere(mode)
    __import__("bpy").data.materials["Shiny"].classic_shading.specular_model = "PHONG"
    return scene


def spot_90(mode):
    """The sphere under one spot of cutoff 90 (a half-space) and exponent 0, shininess 0:
    nothing in the program is a power (the GLSL form's pow(0.0, 0.0) and its own)."""
    import bpy

    scene = sphere(mode)
    for name in ("Sun", "Point"):
        bpy.data.objects.remove(bpy.data.objects[name])
    spot = bpy.data.objects["Spot"]
    spot.data.spot_size = math.pi
    spot.data.classic_shading.spot_exponent = 0.0
    bpy.data.materials["Shiny"].classic_shading.shininess = 0.0
    return scene


def back_faces(mode):
    return scenes.back_faces_scene(mode.upper(), two_side=True, resolution=(96, 96))


CASES = {
    "three light types, local viewer": lambda mode: sphere(mode),
    "infinite viewer": lambda mode: sphere(mode, local_viewer=False),
    "two-sided": lambda mode: sphere(mode, two_side=True),
    "separate specular": lambda mode: sphere(mode, color_control="SEPARATE_SPECULAR_COLOR"),
    "Phong": phong,
    "cutoff 90, exponent 0": spot_90,
    "back faces, two-sided": back_faces,
}
# Fixed-function OpenGL computes Blinn-Phong, and Mesa departs from the specification at
# shininess 0 under attenuated and spot lights (tests/mesa_rules.py): not compared there
NOT_FIXED_FUNCTION = {"Phong", "cutoff 90, exponent 0"}
WHAT = {"pixel": "per pixel", "gouraud": "Gouraud", "flat": "flat (the provoking vertex)"}


def check(scene, label, mode, fixed=True, min_pixels=200, claim=None):
    """Each GLSL version's drawing of ``scene`` (its materials in their own mode, ``mode``)
    against the reference, and, Gouraud and flat, against fixed-function Mesa."""
    import bpy

    ref, usable = pc.traced(scene)
    worst = {}
    for version in pc.VERSIONS:
        info = {}
        image, doc = pc.drawn(scene, version, info=info)
        assert np.isfinite(image).all(), (label, version)
        f = pc.error(image, ref, usable)
        print(f"\n{label}, GLSL {version}, {mode} (bpy {bpy.app.version_string}, "
              f"{info['GL_RENDERER']}): {f}")
        assert f.pixels >= min_pixels, (label, version, f.pixels)
        hold(claim or f"program.{mode}.vs_reference", f.worst, PROGRAM_FLOAT32,
             f"the program form ({WHAT[mode]}, GLSL 1.20 and ES 3.00) in Mesa llvmpipe "
             "against the float64 reference, off triangle edges: max difference (target "
             f"{PROGRAM_TARGET:g})")
        worst[version] = (f, image, doc)
        if fixed and mode != "pixel":
            codes, n = pc.against_fixed_function(scene, image, doc, usable)
            print(f"  against fixed-function Mesa: {codes:g} code(s) over {n} px")
            hold(f"program.{mode}.vs_fixed_function", codes, PROGRAM_VS_FIXED_CODES,
                 f"the program form ({WHAT[mode]}) against fixed-function Mesa replaying the "
                 "same file, both in 8 bits: max difference in codes")
    return worst


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("case", list(CASES))
def test_program_draws_what_the_reference_draws(bpy_clean, case, mode):
    check(CASES[case](mode), case, mode, fixed=case not in NOT_FIXED_FUNCTION)


def test_the_cutoff_90_spot_makes_no_power(bpy_clean):
    """A spot of cutoff 90 and exponent 0 under shininess 0: the program evaluates no power
    at all (x^0 is 1 without a pow, so GLSL's undefined pow(0.0, 0.0) is never reached) and
    compares its cone with the exact cos 90 = 0, not float32's cos(radians(90.0))."""
    for version in pc.VERSIONS:
        program, _ = pc.exported(spot_90("pixel"), version)
        assert "pow(" not in program.fragment and "pow(" not in program.vertex
        assert ">= 0.0 ? 1.0 : 0.0" in program.fragment  # the cone: -l.s >= 0


# --- before and after: the GLSL form's emulation function, run as a user would run it ------

EMULATION_VERTEX = """#version 120
attribute vec3 classic_position;
attribute vec3 classic_normal;
uniform mat4 classic_model_matrix;
uniform mat4 classic_view_matrix;
uniform mat4 classic_projection_matrix;
varying vec3 v_position;
varying vec3 v_normal;
void main()
{
    vec4 eye = classic_view_matrix * (classic_model_matrix * vec4(classic_position, 1.0));
    mat3 m = mat3(classic_model_matrix);
    vec3 c = cross(m[1], m[2]) * classic_normal.x + cross(m[2], m[0]) * classic_normal.y
           + cross(m[0], m[1]) * classic_normal.z;
    v_position = eye.xyz;
    v_normal = mat3(classic_view_matrix) * (sign(dot(m[0], cross(m[1], m[2]))) * c);
    gl_Position = classic_projection_matrix * eye;
}
"""


def emulation(doc):
    """The GLSL form of ``doc`` (``--form glsl``) with the fragment shader its header
    suggests: ``classic_shading_lighting`` per fragment, in eye space, with the one
    material's constants; a Program the replay draws."""
    ident = gl_writers.c_identifier(doc["materials"][0]["name"], set())
    fragment = "#version 120\n" + gl_writers.to_glsl(doc) + f"""
varying vec3 v_position;
varying vec3 v_normal;
void main()
{{
    vec3 n = classic_shading_facing(normalize(v_normal), gl_FrontFacing);
    gl_FragColor = classic_shading_lighting(v_position, n, classic_material_{ident});
}}
"""
    return glsl_program.Program(EMULATION_VERTEX, fragment, "120",
                                [m["name"] for m in doc["materials"]], [], [])


@pytest.mark.parametrize("case", ["Phong", "back faces, two-sided", "cutoff 90, exponent 0"])
def test_before_and_after(bpy_clean, case):
    """The GLSL form emulates fixed-function OpenGL: a Phong material's highlight is
    Blinn-Phong's (the control: it must be off); the program form's is the course's. The
    two-sided sheet and the cutoff-90 spot: both right (the GLSL form now has
    ``classic_shading_facing`` and no pow(0.0, 0.0); before this change its back faces were
    lit from the front, 0.96 off)."""
    import bpy

    scene = CASES[case]("pixel")
    ref, usable = pc.traced(scene)
    program, doc = pc.exported(scene, "120")
    w, h = doc["camera"]["resolution"]
    draws = gl_replay.scene_draws(scene, doc)
    before = pc.error(gl_program_replay.replay(doc, emulation(doc), draws, w, h), ref, usable)
    after = pc.error(gl_program_replay.replay(doc, program, draws, w, h), ref, usable)
    print(f"\n{case} (bpy {bpy.app.version_string}): the GLSL form's emulation {before}; "
          f"the program form {after}")
    key = {"Phong": "phong", "back faces, two-sided": "two_sided",
           "cutoff 90, exponent 0": "spot_90"}[case]
    if case == "Phong":
        hold("program.before.phong", before.worst, 0.1, "a Phong material per pixel, the "
             "GLSL form's emulation (Blinn-Phong, as fixed-function OpenGL) against the "
             "reference: max difference (must be off)", relation=">")
    else:
        hold(f"program.before.{key}", before.worst, PROGRAM_FLOAT32,
             f"{case}, per pixel, the GLSL form's emulation against the reference")
    hold(f"program.after.{key}", after.worst, PROGRAM_FLOAT32,
         f"{case}, per pixel, the program form against the reference")


# --- version 2 and 3: textures, colour material, fog, per-object lights, alpha --------------

def textured(mode, **options):
    return v2.textured_scene(**dict({"resolution": (96, 96), "mode": mode.upper()}, **options))


V2_CASES = {  # each with the mode it is drawn in (the three modes in turn)
    "texture MODULATE RGBA": ("pixel", {"env_mode": "MODULATE"}),
    "texture REPLACE RGBA": ("gouraud", {"env_mode": "REPLACE"}),
    "texture DECAL RGBA": ("flat", {"env_mode": "DECAL"}),
    "texture ADD RGBA": ("pixel", {"env_mode": "ADD"}),
    "texture BLEND RGBA": ("gouraud", {"env_mode": "BLEND"}),
    "texture DECAL RGB, clamp to edge": ("flat", {"env_mode": "DECAL", "fmt": "RGB",
                                                  "wrap": "CLAMP_TO_EDGE", "uv_scale": 1.6}),
    "colour material AMBIENT_AND_DIFFUSE": ("pixel", {"color_material": "AMBIENT_AND_DIFFUSE"}),
    "colour material AMBIENT": ("gouraud", {"color_material": "AMBIENT"}),
    "colour material DIFFUSE": ("flat", {"color_material": "DIFFUSE"}),
    "colour material SPECULAR": ("pixel", {"color_material": "SPECULAR"}),
    "colour material EMISSION": ("gouraud", {"color_material": "EMISSION"}),
    "fog LINEAR, eye plane": ("pixel", {"fog": {"mode": "LINEAR", "start": 4.0, "end": 9.0,
                                                "color": (0.6, 0.65, 0.8, 1.0)}}),
    "fog EXP, radial": ("gouraud", {"fog": {"mode": "EXP", "density": 0.12,
                                            "color": (0.6, 0.65, 0.8, 1.0),
                                            "distance": "EYE_RADIAL"}}),
    "fog EXP2, eye plane": ("flat", {"fog": {"mode": "EXP2", "density": 0.15,
                                             "color": (0.6, 0.65, 0.8, 1.0)}}),
    "alpha test GREATER 0.55 over a wall": ("gouraud", {"alpha_test": ("GREATER", 0.55),
                                                        "wall": True}),
    "blend, texture alpha, over a wall": ("pixel", {"blend": True, "wall": True}),
    "blend, vertex alpha, over a wall": ("flat", {"blend": True, "wall": True,
                                                  "texture": False,
                                                  "color_material": "DIFFUSE"}),
}


@pytest.mark.parametrize("case", list(V2_CASES))
def test_textures_color_material_fog_and_alpha(bpy_clean, case):
    mode, options = V2_CASES[case]
    # Mesa's fixed-function fog of a colour sum past 1 and its interpolated radial distance
    # are its own (tests/opengl/test_gl_replay_textures_fog.py): the program is held to the
    # reference there
    fixed = "fog" not in options and options.get("env_mode") != "ADD"
    check(textured(mode, **options), case, mode, fixed=fixed, min_pixels=500)


def test_per_object_lights_switch_a_light_off(bpy_clean):
    """"Far" is drawn with the light "Key" switched off (classic_light_enabled): the
    program draws the reference, and the switch matters (with it on, "Far" is brighter)."""
    scene = textured("pixel")
    worst = check(scene, "per-object lights (Far without Key)", "pixel", fixed=False,
                  min_pixels=500)
    f, image, doc = worst["120"]
    program, _ = pc.exported(scene, "120")
    assert program.switched == ["Key"] and "classic_light_enabled" in program.fragment
    doc["objects"] = []  # every light reaches every object
    w, h = doc["camera"]["resolution"]
    lit_by_all = gl_program_replay.replay(doc, program, gl_replay.scene_draws(scene, doc), w, h)
    assert np.abs(lit_by_all - image).max() > 0.02


# --- the command-line tools and bad input --------------------------------------------------

def test_export_gl_writes_the_program_and_gl_replay_draws_it(bpy_clean, tmp_path):
    """export_gl.py --form glsl-program writes STEM.vert, STEM.frag and STEM.json (and its
    PNG); gl_replay.py --shader draws the JSON through the program made from the file, which
    is what the exported shaders draw (to float32)."""
    import bpy

    scene = textured("gouraud", color_material="DIFFUSE")
    blend = tmp_path / "s.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "export_gl.py"), str(blend),
                          "--output", str(tmp_path / "prog.vert"), "--form", "glsl-program",
                          "--glsl", "300es"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "prog.vert, " in run.stdout and (tmp_path / "prog.Checker.png").exists()
    vertex, fragment = (tmp_path / "prog.vert").read_text(), (tmp_path / "prog.frag").read_text()
    assert vertex.startswith("#version 300 es\n") and fragment.startswith("#version 300 es\n")
    doc = gl_io.read_file(str(tmp_path / "prog.json"))
    assert [m["name"] for m in doc["materials"]] == ["Painted", "Plain"]
    out = tmp_path / "shader.exr"
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "gl_replay.py"), str(blend),
                          str(tmp_path / "prog.json"), "--output", str(out), "--shader",
                          "--glsl", "300es"], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert "GLSL 300es program" in run.stdout, run.stdout
    from harness import measure

    there = measure.read_exr(out)
    program = glsl_program.Program(vertex, fragment, "300es",
                                   [m["name"] for m in doc["materials"]],
                                   [e["name"] for e in doc["lights"]], ["Key"])
    w, h = doc["camera"]["resolution"]
    here = gl_program_replay.replay(doc, program, gl_replay.scene_draws(scene, doc), w, h)
    assert (here[..., 3] > 0).sum() > 1000
    assert np.abs(there - here).max() <= 1e-6


def test_gl_replay_options_need_shader(bpy_clean, tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "scripts" / "gl_replay.py"), "a.blend",
                          "a.json", "--output", str(tmp_path / "o.exr"), "--mode", "flat"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode != 0 and "--mode needs --shader" in run.stderr, run.stderr


def test_more_lights_than_the_program_holds_are_refused(bpy_clean, tmp_path):
    """Nine lights: the program form holds 8 (its light switches are a uniform bool[8]):
    refused with the number and the way out, nothing written; with --keep-strongest, the 8
    strongest."""
    import bpy

    scene = sphere("gouraud")
    for i in range(6):
        scenes.add_light(f"Extra{i}", "POINT", (3.0, -3.0, float(i)),
                         diffuse=(0.05 * (i + 1), 0.1, 0.1, 1.0),
                         specular=(0.0, 0.0, 0.0, 1.0), ambient=(0.0, 0.0, 0.0, 1.0))
    assert len([o for o in bpy.data.objects if o.type == "LIGHT"]) == 9
    path = tmp_path / "nine.vert"
    with pytest.raises(glsl_program.ProgramError, match=r"lights = 9 is more than the program "
                                                        r"form's 8.*keep the 8 strongest"):
        gl_program_io.export_file(scene, str(path), form="glsl-program")
    assert list(tmp_path.iterdir()) == []
    doc = gl_program_io.export_file(scene, str(path), form="glsl-program", keep_strongest=True)
    assert len(doc["lights"]) == 8 and "Extra0" not in [e["name"] for e in doc["lights"]]
    assert "Extra0" not in (tmp_path / "nine.frag").read_text()
    assert json.loads((tmp_path / "nine.json").read_text())["lights"] == doc["lights"]


def test_the_eye_frame_a_glsl_version_elsewhere_and_no_camera_are_refused(bpy_clean,
                                                                           tmp_path):
    from classic_shading.addon.lighting.state import StateError

    scene = sphere("gouraud")
    with pytest.raises(StateError, match="frame = 'eye' is not available for the program"):
        gl_program_io.export_file(scene, str(tmp_path / "p.vert"), form="glsl-program", frame="eye")
    with pytest.raises(StateError, match="WebGL2 takes GLSL ES 3.00"):
        gl_program_io.export_file(scene, str(tmp_path / "p.html"), form="html", glsl="120")
    with pytest.raises(StateError, match="--glsl is for glsl-program"):
        gl_program_io.export_file(scene, str(tmp_path / "p.json"), form="json", glsl="300es")
    import bpy

    bpy.data.objects.remove(scene.camera)
    with pytest.raises(StateError, match="camera = None is missing: the page draws from"):
        gl_program_io.export_file(scene, str(tmp_path / "p.html"), form="html")
    assert list(tmp_path.iterdir()) == []


def test_gl_axes_draw_the_same(bpy_clean):
    """The program in OpenGL's axes (Y up: its constants and the model and view matrices
    turned) draws what the program in Blender's axes draws."""
    from classic_shading.addon.files import gl_program_io
    from classic_shading.addon.lighting import gl_import

    scene = sphere("pixel", two_side=True)
    images = []
    for axes in ("blender", "gl"):
        program, doc, _ = gl_program_io.export_program(scene, "120", axes=axes)
        doc = gl_import.parse(gl_writers.to_json(doc))
        w, h = doc["camera"]["resolution"]
        images.append(gl_program_replay.replay(doc, program, gl_replay.scene_draws(scene, doc),
                                               w, h))
    assert (images[0][..., 3] > 0).sum() > 1000
    assert np.abs(images[0] - images[1]).max() <= 1e-5


def test_the_export_operator_writes_the_program_and_the_page(bpy_clean, tmp_path):
    """File > Export > OpenGL Lighting with Form GLSL Program (GLSL ES 3.00) and HTML Page:
    the files of each, the shaders' version as asked."""
    import bpy

    sphere("gouraud")
    result = bpy.ops.export_scene.classic_gl_lighting(filepath=str(tmp_path / "s.vert"),
                                                      form="GLSL_PROGRAM", glsl="300es")
    assert result == {"FINISHED"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.frag", "s.json", "s.vert"]
    assert (tmp_path / "s.frag").read_text().startswith("#version 300 es\n")
    result = bpy.ops.export_scene.classic_gl_lighting(filepath=str(tmp_path / "s.html"),
                                                      form="HTML")
    assert result == {"FINISHED"} and "#version 300 es" in (tmp_path / "s.html").read_text()
