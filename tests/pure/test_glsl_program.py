"""The program form's sources without a GL (lighting/glsl_program.py, glsl_backend.py): the
interface they declare, what they leave out, the mode's #define, the light limit, literals,
and a document read back into the state it was made from (document_state.py). What they
draw is held against the reference in Mesa (tests/opengl/test_glsl_program_mesa.py) and Chromium
(tests/opengl/test_html_page.py); that they compile in every mode, here too where Mesa is."""

import math
import re

import gl_offscreen

import numpy as np
import pytest

import needs
from classic_shading.addon.lighting import (
    document_state,
    gl_export,
    gl_import,
    gl_writers,
    glsl_program as gp,
)
from classic_shading.addon.lighting.glsl_backend import literal, prune
from classic_shading.addon.lighting.state import (
    AlphaTest,
    Blend,
    Camera,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    LightModel,
    Material,
    ObjectLights,
    Texture,
)


def camera():
    M = ((1.0, 0.0, 0.0, 0.0), (0.0, 0.0, -1.0, -5.0), (0.0, 1.0, 0.0, 0.0),
         (0.0, 0.0, 0.0, 1.0))
    return Camera("Camera", M, (-0.36, 0.36, -0.36, 0.36), (32, 32))


def plain_state(**model):
    return LightingState(
        [Light("Lamp", "POINT", position=(1.0, -2.0, 1.0), linear_attenuation=0.2)],
        [Material("Matte", mode="GOURAUD")], LightModel(**model), camera())


def full_state(**model):
    """Every feature at once: three light types (a cutoff-90 spot of exponent 0), Phong,
    texture, colour material, fog, alpha test and blending, light linking."""
    lights = [Light("Sun", "DIRECTIONAL", direction=(0.3, -1.0, 0.5)),
              Light("Point", "POINT", position=(1.0, -2.0, 1.0), linear_attenuation=0.2),
              Light("Spot", "SPOT", position=(-1.0, -2.0, 2.0), spot_direction=(0.3, 1.0, -0.7),
                    spot_cutoff=90.0, spot_exponent=0.0)]
    materials = [
        Material("Shiny", specular=(0.5, 0.5, 0.5, 1.0), shininess=20.0, mode="PIXEL"),
        Material("Painted", specular=(0.5, 0.5, 0.5, 1.0), shininess=20.0,
                 specular_model="PHONG", mode="GOURAUD",
                 texture=Texture("img", env_mode="DECAL"),
                 color_material=ColorMaterial("Col", "DIFFUSE"),
                 alpha_test=AlphaTest("GREATER", 0.3)),
        Material("Glass", mode="FLAT", blend=Blend())]
    return LightingState(lights, materials, LightModel(**model), camera(),
                         fog=Fog("EXP2", 0.1, color=(0.5, 0.5, 0.6, 1.0)),
                         objects=[ObjectLights("A", ("Sun",), ("Shiny",))])


def test_literals_are_the_float32_a_shader_compiles():
    assert literal(0.2) == "0.2" and literal(2.0) == "2.0" and literal(-0.5) == "-0.5"
    assert literal(1e-30) == "1e-30" and literal(1e60) == "1e+37"  # kept inside CONST_LIMIT
    assert literal(1e-60) == "0.0"  # what float32 holds of it
    assert literal((1.0, 0.25, 3.0)) == "vec3(1.0, 0.25, 3.0)"
    assert all(re.fullmatch(r"-?\d+\.\d+(e[-+]\d+)?|-?\d+(\.\d+)?e[-+]\d+", literal(x))
               for x in (1.0, 0.1, 1e30, 3e-8, 12345678.0))


def test_prune_keeps_only_what_is_read():
    lines = ["    float m0_0 = a;", "    float m0_1 = m0_0 * 2.0;", "    float m0_2 = b;",
             "    out = m0_1;"]
    assert prune(lines, "m0_") == [lines[0], lines[1], lines[3]]


@pytest.mark.parametrize("version", gp.VERSIONS)
def test_the_interface(version):
    p = gp.program(full_state(two_side=True, color_control="SEPARATE_SPECULAR_COLOR"), version)
    head = "#version 300 es\n" if version == "300es" else "#version 120\n"
    assert p.vertex.startswith(head) and p.fragment.startswith(head)
    word = "in" if version == "300es" else "attribute"
    for name, typ in (("classic_position", "vec3"), ("classic_normal", "vec3"),
                      ("classic_texcoord", "vec2"), ("classic_color", "vec4")):
        assert f"{word} {typ} {name};" in p.vertex
    for name in ("classic_model_matrix", "classic_view_matrix", "classic_projection_matrix"):
        assert f"uniform mat4 {name};" in p.vertex
    assert "uniform int classic_material;" in p.fragment
    assert "sampler2D classic_texture;" in p.fragment
    assert "uniform bool classic_light_enabled[3];" in p.fragment and p.switched == ["Point",
                                                                                     "Spot"]
    assert ("attribute vec3 classic_provoking_position;" in p.vertex) == (version == "120")
    assert ("flat in vec4 classic_lit_flat_front;" in p.fragment) == (version == "300es")
    assert "gl_FrontFacing" in p.fragment and "discard" in p.fragment
    assert p.materials == ["Shiny", "Painted", "Glass"] and p.lights == ["Sun", "Point", "Spot"]
    out = "out vec4 classic_frag_color;" if version == "300es" else "gl_FragColor ="
    assert out in p.fragment


def test_the_mode_define_goes_after_version():
    p = gp.program(plain_state())
    vertex, fragment = p.sources("flat")
    assert vertex.split("\n")[:2] == ["#version 120", "#define CLASSIC_FLAT"]
    assert fragment.split("\n")[1] == "#define CLASSIC_FLAT"
    assert p.sources(None) == (p.vertex, p.fragment)
    with pytest.raises(ValueError, match="'SMOOTH' is not one of pixel, gouraud, flat"):
        p.sources("smooth")


def test_what_the_scene_does_not_need_is_left_out():
    """No fog, no texture, no colour material, no light linking, one light: none of their
    code or declarations; a light that gives nothing is not in the program at all."""
    state = plain_state()
    state.lights.append(Light("Dark", "POINT", ambient=(0.0, 0.0, 0.0, 1.0),
                              diffuse=(0.0, 0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0, 1.0)))
    p = gp.program(state)
    text = p.vertex + p.fragment
    for absent in ("exp(", "classic_texture", "classic_texcoord", "classic_color",
                   "classic_light_enabled", "discard", "Dark", "pow(", "classic_lit_back",
                   "_specular"):
        assert absent not in text, absent
    assert p.lights == ["Lamp"]


def pixel_block(fragment, k):
    """Material ``k``'s code per pixel in a fragment shader."""
    return re.split(r"\n#el(?:se|if)", fragment.split(f"if (classic_material == {k})")[1])[0]


def test_every_specular_model_and_viewer_is_its_own_code():
    """A Phong material reflects (2 (n.l) n - l), a Blinn-Phong one does not; the local
    viewer per pixel looks back along the ray (the camera's axis when the projection is
    orthographic), the infinite one takes the camera's axis alone."""
    near = gp.program(full_state(local_viewer=True)).fragment
    assert "2.0 *" not in pixel_block(near, 0) and "2.0 *" in pixel_block(near, 1)
    assert "classic_projection_matrix[3][3] != 0.0" in pixel_block(near, 0)
    far = gp.program(full_state(local_viewer=False)).fragment
    assert "classic_projection_matrix" not in far and "classic_eye_axis" in pixel_block(far, 0)


def test_more_lights_than_the_uniform_array_holds_are_refused():
    state = plain_state()
    state.lights = [Light(f"L{i}", "POINT", position=(float(i), -2.0, 1.0)) for i in range(9)]
    with pytest.raises(gp.ProgramError, match=r"export: lights = 9 is more than the program "
                                              r"form's 8 \(its light switches are a uniform "
                                              r"bool\[8\]"):
        gp.program(state)
    assert len(gp.program(state, lights=[f"L{i}" for i in range(8)]).lights) == 8
    with pytest.raises(gp.ProgramError, match="glsl = '330' is not one of 120, 300es"):
        gp.program(plain_state(), "330")


def test_bad_state_is_refused_naming_the_value():
    state = plain_state()
    state.lights[0].linear_attenuation = math.nan
    with pytest.raises(ValueError, match="Lamp: linear_attenuation = nan is not finite"):
        gp.program(state)


def test_a_document_reads_back_into_its_state():
    """document_state.state_of, on the document of a state (world and eye frames, Blender's
    and OpenGL's axes), gives the state's lighting back in the document's axes, to the
    float32 the file holds."""
    state = full_state(two_side=True)
    for frame, axes in (("world", "blender"), ("eye", "blender"), ("world", "gl")):
        doc = gl_import.parse(gl_writers.to_json(gl_export.document(state, frame, axes)))
        back = document_state.state_of(doc)
        want = gp.in_axes(state, axes)
        for a, b in zip(back.lights, want.lights):
            assert a.name == b.name and a.type == b.type
            key = "direction" if a.type == "DIRECTIONAL" else "position"
            got, exp = np.asarray(getattr(a, key)), np.asarray(getattr(b, key))
            if a.type == "DIRECTIONAL":
                got, exp = got / np.linalg.norm(got), exp / np.linalg.norm(exp)
            assert np.allclose(got, exp, rtol=0, atol=1e-6), (frame, axes, key, got, exp)
        assert [m.name for m in back.materials] == [m.name for m in state.materials]
        assert back.materials[1].specular_model == "PHONG"
        assert back.materials[1].texture.env_mode == "DECAL"
        assert back.fog.mode == "EXP2" and back.objects[0].lights == ("Sun",)
        assert np.allclose(np.asarray(back.camera.matrix_world),
                           np.asarray(want.camera.matrix_world), rtol=0, atol=1e-6)
        assert np.allclose(back.camera.frame, state.camera.frame, rtol=0, atol=1e-6)


OK, WHY = gl_offscreen.available()


@needs.mark(OK, needs.MESA, WHY)
@pytest.mark.parametrize("version", gp.VERSIONS)
@pytest.mark.parametrize("model", [{}, {"two_side": True, "local_viewer": True,
                                        "color_control": "SEPARATE_SPECULAR_COLOR"}])
def test_the_sources_compile_and_link_in_every_mode(version, model):
    import _gl_program_replay as gl_program_replay

    p = gp.program(full_state(**model), version)
    with gl_offscreen.Offscreen(4, 4) as gl:
        for mode in (None,) + gp.MODES:
            gl_program_replay.build(gl, *p.sources(mode))
        two = gp.with_mode(gp.with_mode(p.vertex, "PIXEL"), "FLAT")
        with pytest.raises(gl_program_replay.ProgramBuildError, match="define at most one"):
            gl_program_replay.build(gl, two, p.fragment)
