"""The validator of version 2's state (texture, fog, colour material, light linking's object
entries), pure: every refusal with its whole message, and the limits that must pass.

The expectations come from docs/gl-lighting-json.md (texture: `image`, `uv_map`, the enums
`env_mode`, `filter`, `wrap`, `format`, `env_color` RGBA; fog: the enums `mode` and
`distance`, `density` >= 0, LINEAR `end` != `start` compared as the float32 values glFogf
receives, `color` RGBA; `color_material` `attribute` and `mode`; an object's `lights` and
`materials` name the state's) and the message form of StateError, "OWNER: KEY = VALUE WHY". No bpy:
tests/blender/test_bad_input_textures_fog.py checks the same through Blender's export and import;
this file is what scripts/mutation.py runs against the mutants of these checks.
"""

import math
import struct

import numpy as np
import pytest

from classic_shading.addon.lighting import state as st
from classic_shading.addon.lighting.state import (
    AlphaTest,
    Blend,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    Material,
    ObjectLights,
    StateError,
    Texture,
)


def _refused(check, message, *args):
    with pytest.raises(StateError) as info:
        check(*args)
    assert str(info.value) == message
    return info.value


# --- texture -----------------------------------------------------------------------------------

@pytest.mark.parametrize("kw,key,value,message", [
    (dict(image=""), "texture.image", "", "M: texture.image = '' must name an image"),
    (dict(image=None), "texture.image", None, "M: texture.image = None must name an image"),
    (dict(image=3), "texture.image", 3, "M: texture.image = 3 must name an image"),
    (dict(uv_map=None), "texture.uv_map", None,
     "M: texture.uv_map = None must be a UV map's name"),
    (dict(uv_map=0), "texture.uv_map", 0, "M: texture.uv_map = 0 must be a UV map's name"),
    (dict(env_mode="SUBTRACT"), "texture.env_mode", "SUBTRACT",
     "M: texture.env_mode = 'SUBTRACT' is not one of MODULATE, REPLACE, DECAL, ADD, BLEND"),
    (dict(env_mode="modulate"), "texture.env_mode", "modulate",  # the state's enums: upper case
     "M: texture.env_mode = 'modulate' is not one of MODULATE, REPLACE, DECAL, ADD, BLEND"),
    (dict(env_color=(0, 0, 0)), "texture.env_color", (0, 0, 0),
     "M: texture.env_color = (0, 0, 0) has 3 components, not 4"),
    (dict(env_color=(0.5, float("nan"), 0.5, 1.0)), "texture.env_color[1]", float("nan"),
     "M: texture.env_color[1] = nan is not finite"),
    (dict(env_color=(0, 0, "x", 1)), "texture.env_color[2]", "x",
     "M: texture.env_color[2] = 'x' is not a number"),
    (dict(env_color=(0, 0, 0, 2e30)), "texture.env_color[3]", 2e30,
     "M: texture.env_color[3] = 2e+30 is beyond +-1e+30"),
    (dict(filter="MIPMAP"), "texture.filter", "MIPMAP",
     "M: texture.filter = 'MIPMAP' is not one of NEAREST, LINEAR"),
    (dict(wrap="MIRRORED_REPEAT"), "texture.wrap", "MIRRORED_REPEAT",
     "M: texture.wrap = 'MIRRORED_REPEAT' is not one of REPEAT, CLAMP_TO_EDGE"),
    (dict(format="LUMINANCE"), "texture.format", "LUMINANCE",
     "M: texture.format = 'LUMINANCE' is not one of RGB, RGBA"),
    (dict(format=None), "texture.format", None,
     "M: texture.format = None is not one of RGB, RGBA"),
    # texels: an (height, width, 4) array (the Texture docstring), None = not read yet
    (dict(texels=[[[0, 0, 0, 1]]]), "texture.texels", "list",
     "M: texture.texels = 'list' is not an (height, width, 4) array"),
    (dict(texels=np.zeros((2, 2))), "texture.texels", (2, 2),
     "M: texture.texels = (2, 2) is not an (height, width, 4) array"),
    (dict(texels=np.zeros((2, 2, 4, 1))), "texture.texels", (2, 2, 4, 1),
     "M: texture.texels = (2, 2, 4, 1) is not an (height, width, 4) array"),
    (dict(texels=np.zeros((2, 2, 3))), "texture.texels", (2, 2, 3),
     "M: texture.texels = (2, 2, 3) is not an (height, width, 4) array"),
    (dict(texels=np.zeros((2, 2, 5))), "texture.texels", (2, 2, 5),
     "M: texture.texels = (2, 2, 5) is not an (height, width, 4) array"),
    # no pixels: width x height, as the image is named in Blender's messages (gather.py)
    (dict(texels=np.zeros((0, 3, 4))), "texture 'Checker'", "3x0",
     "M: texture 'Checker' = '3x0' has no pixels"),
    (dict(texels=np.zeros((3, 0, 4))), "texture 'Checker'", "0x3",
     "M: texture 'Checker' = '0x3' has no pixels"),
    (dict(texels=np.zeros((0, 0, 4))), "texture 'Checker'", "0x0",
     "M: texture 'Checker' = '0x0' has no pixels"),
])
def test_a_bad_texture_is_refused_naming_the_material_key_and_value(kw, key, value, message):
    t = Texture(**{"image": "Checker", **kw})
    e = _refused(st.validate_texture, message, "M", t)
    assert e.owner == "M" and e.key == key
    assert e.value == value or (isinstance(value, float) and math.isnan(e.value))


@pytest.mark.parametrize("kw", [
    dict(),
    dict(uv_map=""), dict(uv_map="UVMap"), dict(image="a.png"),
    *[dict(env_mode=m) for m in ("MODULATE", "REPLACE", "DECAL", "ADD", "BLEND")],
    *[dict(filter=m) for m in ("NEAREST", "LINEAR")],
    *[dict(wrap=m) for m in ("REPEAT", "CLAMP_TO_EDGE")],
    *[dict(format=m) for m in ("RGB", "RGBA")],
    dict(env_color=(1e30, -1e30, 0, 1)), dict(env_color=(1.0000000150474662e+30, 0, 0, 0)),
    dict(texels=None),
    dict(texels=np.zeros((1, 1, 4))),  # the smallest image
    dict(texels=np.zeros((1, 7, 4), np.float32)), dict(texels=np.zeros((7, 1, 4))),
])
def test_a_good_texture_passes(kw):
    assert st.validate_texture("M", Texture(**{"image": "Checker", **kw})) is None


def test_the_texture_is_checked_as_part_of_its_material_and_state():
    bad = Material("Painted", texture=Texture("Checker", wrap="CLAMP"))
    message = "Painted: texture.wrap = 'CLAMP' is not one of REPEAT, CLAMP_TO_EDGE"
    _refused(st.validate_material, message, bad)
    _refused(LightingState(materials=[bad]).validate, message)
    good = LightingState(materials=[Material("Painted", texture=Texture("Checker"))])
    assert good.validate() is good


# --- fog -------------------------------------------------------------------------------------

@pytest.mark.parametrize("kw,key,value,message", [
    (dict(mode="LINEAR_SQUARED"), "mode", "LINEAR_SQUARED",
     "fog: mode = 'LINEAR_SQUARED' is not one of LINEAR, EXP, EXP2"),
    (dict(mode="exp"), "mode", "exp", "fog: mode = 'exp' is not one of LINEAR, EXP, EXP2"),
    (dict(mode=None), "mode", None, "fog: mode = None is not one of LINEAR, EXP, EXP2"),
    (dict(distance="FRAGMENT_DEPTH"), "distance", "FRAGMENT_DEPTH",
     "fog: distance = 'FRAGMENT_DEPTH' is not one of EYE_PLANE_ABSOLUTE, EYE_RADIAL"),
    (dict(density=float("nan")), "density", float("nan"), "fog: density = nan is not finite"),
    (dict(start=float("nan")), "start", float("nan"), "fog: start = nan is not finite"),
    (dict(end=float("nan")), "end", float("nan"), "fog: end = nan is not finite"),
    (dict(end=float("-inf")), "end", float("-inf"), "fog: end = -inf is not finite"),
    (dict(density="1"), "density", "1", "fog: density = '1' is not a number"),
    (dict(start=None), "start", None, "fog: start = None is not a number"),
    (dict(end=True), "end", True, "fog: end = True is not a number"),
    (dict(density=-0.5), "density", -0.5, "fog: density = -0.5 is negative"),
    (dict(density=-1e-300), "density", -1e-300, "fog: density = -1e-300 is negative"),
    # beyond what glFogf can take (float32), as the importer refuses them (gl_import._fog)
    (dict(density=3.5e38), "density", 3.5e38,
     "fog: density = 3.5e+38 is beyond +-3.4e+38 (glFogf takes a float32)"),
    (dict(start=-3.5e38), "start", -3.5e38,
     "fog: start = -3.5e+38 is beyond +-3.4e+38 (glFogf takes a float32)"),
    (dict(end=1e39), "end", 1e39, "fog: end = 1e+39 is beyond +-3.4e+38 (glFogf takes a float32)"),
    (dict(end=-1e39, start=-2e39), "start", -2e39,
     "fog: start = -2e+39 is beyond +-3.4e+38 (glFogf takes a float32)"),
    # LINEAR divides by end - start, in float32
    (dict(mode="LINEAR", start=3.0, end=3.0), "end", 3.0,
     "fog: end = 3.0 equals start (LINEAR fog divides by end - start)"),
    (dict(mode="LINEAR", start=-2, end=-2), "end", -2,
     "fog: end = -2 equals start (LINEAR fog divides by end - start)"),
    (dict(mode="LINEAR", start=0.0, end=-0.0), "end", -0.0,
     "fog: end = -0.0 equals start (LINEAR fog divides by end - start)"),
    (dict(mode="LINEAR", start=1.0, end=1.0 + 1e-12), "end", 1.0 + 1e-12,  # one float32
     "fog: end = 1.000000000001 equals start (LINEAR fog divides by end - start)"),
    (dict(mode="LINEAR", start=1e-50, end=0.0), "end", 0.0,  # both 0 in float32
     "fog: end = 0.0 equals start (LINEAR fog divides by end - start)"),
    (dict(color=(0, 0, 0)), "color", (0, 0, 0), "fog: color = (0, 0, 0) has 3 components, not 4"),
    (dict(color=(0, float("inf"), 0, 0)), "color[1]", float("inf"),
     "fog: color[1] = inf is not finite"),
    (dict(color=(0, 0, -2e30, 0)), "color[2]", -2e30, "fog: color[2] = -2e+30 is beyond +-1e+30"),
    (dict(color=None), "color", None, "fog: color = None is not a list of 4 numbers"),
])
def test_a_bad_fog_is_refused_naming_the_key_and_value(kw, key, value, message):
    e = _refused(st.validate_fog, message, Fog(**kw))
    assert e.owner == "fog" and e.key == key
    assert e.value == value or (isinstance(value, float) and math.isnan(e.value))
    _refused(LightingState(fog=Fog(**kw)).validate, message)


@pytest.mark.parametrize("kw", [
    dict(),
    *[dict(mode=m) for m in ("LINEAR", "EXP", "EXP2")],
    *[dict(distance=d) for d in ("EYE_PLANE_ABSOLUTE", "EYE_RADIAL")],
    dict(density=0.0), dict(density=-0.0), dict(density=0), dict(density=3.4e38),
    dict(mode="EXP2", density=1e-300),
    # only LINEAR divides by end - start
    dict(mode="EXP", start=2.0, end=2.0), dict(mode="EXP2", start=2.0, end=2.0),
    dict(mode="LINEAR", start=0, end=1), dict(mode="LINEAR", start=5.0, end=-5.0),
    dict(mode="LINEAR", start=1.0, end=1.0 + 2.0 ** -23),  # the next float32 after 1
    dict(mode="LINEAR", start=-3.4e38, end=3.4e38), dict(mode="LINEAR", start=3.4e38, end=0),
    dict(mode="LINEAR", start=1e-44, end=0.0),  # a float32 subnormal is not 0
    dict(color=(1e30, -1e30, 0.5, 1)), dict(color=[0, 0, 0, 0]),
])
def test_a_good_fog_passes(kw):
    assert st.validate_fog(Fog(**kw)) is None
    state = LightingState(fog=Fog(**kw))
    assert state.validate() is state


def test_float32_rounds_as_glfogf_receives():
    def reference(x):  # numpy's float32, not struct
        return float(np.float32(x))

    for x in (0.0, -0.0, 1.0, 0.1, -0.1, 1.0 + 1e-12, 1.0 + 2.0 ** -23, 1e-44, 1e-50, -1e-50,
              3.4e38, -3.4e38, 2, "2.5"):
        got = st._float32(x)
        assert type(got) is float
        assert got == reference(float(x)) and math.copysign(1, got) == math.copysign(1, float(x))
    assert st._float32(0.1) != 0.1 and st._float32(0.5) == 0.5
    assert st._float32(3.4e38) == struct.unpack("f", struct.pack("f", 3.4e38))[0] < math.inf


# --- colour material -------------------------------------------------------------------------

@pytest.mark.parametrize("attribute,mode,key,message", [
    ("", "DIFFUSE", "color_material.attribute",
     "Painted: color_material.attribute = '' must name a colour attribute of the mesh"),
    (None, "DIFFUSE", "color_material.attribute",
     "Painted: color_material.attribute = None must name a colour attribute of the mesh"),
    (7, "DIFFUSE", "color_material.attribute",
     "Painted: color_material.attribute = 7 must name a colour attribute of the mesh"),
    ("Col", "SHININESS", "color_material.mode",
     "Painted: color_material.mode = 'SHININESS' is not one of AMBIENT_AND_DIFFUSE, AMBIENT, "
     "DIFFUSE, SPECULAR, EMISSION"),
])
def test_a_bad_color_material_is_refused(attribute, mode, key, message):
    m = Material("Painted", color_material=ColorMaterial(attribute, mode))
    e = _refused(st.validate_material, message, m)
    assert e.owner == "Painted" and e.key == key


@pytest.mark.parametrize("mode", ["AMBIENT_AND_DIFFUSE", "AMBIENT", "DIFFUSE", "SPECULAR",
                                  "EMISSION"])
def test_each_color_material_mode_passes(mode):
    assert st.validate_material(Material("Painted", color_material=ColorMaterial("Col", mode))) \
        is None
    assert st.validate_material(Material("Painted", color_material=ColorMaterial("Col"))) is None


def test_a_material_names_itself_in_its_textures_message():
    _refused(st.validate_material, "<unnamed material>: name = '' must be a non-empty string",
             Material("", texture=Texture("")))
    _refused(st.validate_material, "Painted: texture.image = '' must name an image",
             Material("Painted", texture=Texture("")))


# --- version 3: the alpha test and blending ---------------------------------------------------

FUNCS = "NEVER, LESS, EQUAL, LEQUAL, GREATER, NOTEQUAL, GEQUAL, ALWAYS"


@pytest.mark.parametrize("alpha_test,blend,key,message", [
    (AlphaTest("GREATER_THAN", 0.5), None, "alpha_test.func",
     f"Glass: alpha_test.func = 'GREATER_THAN' is not one of {FUNCS}"),
    (AlphaTest("greater", 0.5), None, "alpha_test.func",  # the state's enums: upper case
     f"Glass: alpha_test.func = 'greater' is not one of {FUNCS}"),
    (AlphaTest(None, 0.5), None, "alpha_test.func",
     f"Glass: alpha_test.func = None is not one of {FUNCS}"),
    (AlphaTest("GREATER", float("nan")), None, "alpha_test.ref",
     "Glass: alpha_test.ref = nan is not finite"),
    (AlphaTest("GREATER", float("inf")), None, "alpha_test.ref",
     "Glass: alpha_test.ref = inf is not finite"),
    (AlphaTest("GREATER", "0.5"), None, "alpha_test.ref",
     "Glass: alpha_test.ref = '0.5' is not a number"),
    (AlphaTest("GREATER", None), None, "alpha_test.ref",
     "Glass: alpha_test.ref = None is not a number"),
    (None, Blend("ONE", "ONE_MINUS_SRC_ALPHA"), "blend.src",
     "Glass: blend.src = 'ONE' is not supported (only glBlendFunc(SRC_ALPHA, "
     "ONE_MINUS_SRC_ALPHA))"),
    (None, Blend("SRC_ALPHA", "ONE"), "blend.dst",
     "Glass: blend.dst = 'ONE' is not supported (only glBlendFunc(SRC_ALPHA, "
     "ONE_MINUS_SRC_ALPHA))"),
])
def test_bad_alpha_is_refused_naming_the_material_key_and_value(alpha_test, blend, key,
                                                                  message):
    e = _refused(st.validate_material, message,
                 Material("Glass", alpha_test=alpha_test, blend=blend))
    assert e.owner == "Glass" and e.key == key
    _refused(LightingState(materials=[Material("Glass", alpha_test=alpha_test, blend=blend)])
             .validate, message)


@pytest.mark.parametrize("func", FUNCS.split(", "))
@pytest.mark.parametrize("ref", [0.0, 0.5, 1.0, -3.0, 7.5])  # outside [0, 1]: GL clamps it
def test_every_alpha_function_and_any_finite_reference_passes(func, ref):
    m = Material("Leaf", alpha_test=AlphaTest(func, ref), blend=Blend())
    assert st.validate_material(m) is None
    assert m.translucent and not Material("Opaque").translucent


# --- light linking: the objects a light does not reach ---------------------------------------

def _linked(*objects):
    return LightingState([Light("Sun"), Light("Lamp")], [Material("M"), Material("N")],
                         objects=list(objects))


@pytest.mark.parametrize("objects,message", [
    ((ObjectLights(""),), "<object>: name = '' must be a non-empty name used by one object entry"),
    ((ObjectLights(None),),
     "<object>: name = None must be a non-empty name used by one object entry"),
    ((ObjectLights(5),), "5: name = 5 must be a non-empty name used by one object entry"),
    ((ObjectLights("Far", ("Sun",)), ObjectLights("Far")),
     "Far: name = 'Far' must be a non-empty name used by one object entry"),
    ((ObjectLights("Far", ("Sun", "Moon")),), "Far: lights = 'Moon' is not a light of the state"),
    ((ObjectLights("Far", ("Sun",), ("M", "Q")),),
     "Far: materials = 'Q' is not a material of the state"),
    ((ObjectLights("Near", (), ("N",)), ObjectLights("Far", ("Lamp",), ("Sun",))),
     "Far: materials = 'Sun' is not a material of the state"),  # a light's name is no material
    ((ObjectLights("Far", ("M",)),), "Far: lights = 'M' is not a light of the state"),
])
def test_a_bad_object_entry_is_refused(objects, message):
    _refused(_linked(*objects).validate, message)


def test_object_entries_that_pass_and_the_lights_they_get():
    state = _linked(ObjectLights("Far", ("Lamp",), ("M", "N")), ObjectLights("Dark"),
                    ObjectLights("Near", ("Sun", "Lamp")))
    assert state.validate() is state
    assert [light.name for light in state.lights_reaching("Far")] == ["Lamp"]
    assert state.lights_reaching("Dark") == []
    # in the state's order, not the entry's
    assert [light.name for light in state.lights_reaching("Near")] == ["Sun", "Lamp"]
    everything = state.lights_reaching("Unlisted")
    assert [light.name for light in everything] == ["Sun", "Lamp"]
    assert everything is not state.lights  # a copy: the caller may change it
    assert _linked().lights_reaching("Far") == state.lights


def test_the_state_checks_its_fog_and_lights_before_its_objects():
    state = LightingState([Light("A", spot_exponent=-1)], fog=Fog(density=-1),
                          objects=[ObjectLights("Far", ("Moon",))])
    _refused(state.validate, "A: spot_exponent = -1 is negative")
    state.lights = [Light("A")]
    _refused(state.validate, "fog: density = -1 is negative")
    state.fog = Fog()
    _refused(state.validate, "Far: lights = 'Moon' is not a light of the state")
