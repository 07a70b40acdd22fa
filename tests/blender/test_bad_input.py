"""Bad input: an error that names the object and the value, and nothing changed."""

import math

import pytest

from classic_shading.addon.lighting.state import Light, LightingState, Material, StateError
from scenes import builders as scenes


def tree_snapshot(bpy):
    out = {}
    for mat in bpy.data.materials:
        if mat.node_tree is not None:
            out[mat.name] = sorted((n.name, n.bl_idname) for n in mat.node_tree.nodes)
    return out


@pytest.fixture
def built(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    return bpy_clean


def expect_refusal(bpy, *fragments):
    before = tree_snapshot(bpy)
    with pytest.raises(RuntimeError) as info:
        bpy.ops.classic_shading.update_materials()
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, message
    assert tree_snapshot(bpy) == before
    return message


def test_nan_color_is_refused(built):
    built.data.lights["Point"].classic_shading.diffuse = (float("nan"), 0.5, 0.5, 1.0)
    print(expect_refusal(built, "Point", "diffuse[0]", "nan"))


def test_negative_attenuation_is_refused(built):
    # the property's own minimum stops it in the interface; stored data can still hold it
    built.data.lights["Spot"].classic_shading["linear_attenuation"] = -1.0
    print(expect_refusal(built, "Spot", "linear_attenuation", "-1.0"))


def test_negative_shininess_is_refused(built):
    built.data.materials["Shiny"].classic_shading["shininess"] = -1.0
    print(expect_refusal(built, "Shiny", "shininess", "-1.0"))


@pytest.mark.parametrize("value", [math.inf, math.nan])
def test_non_finite_position_is_refused(built, value):
    # Blender stores an infinite location as FLT_MAX: refused as too far, NaN as not finite
    built.data.objects["Point"].location = (value, 0.0, 0.0)
    print(expect_refusal(built, "Point", "position[0]"))


def test_a_new_material_is_not_made_classic_when_refused(built):
    mat = scenes.add_material("Fresh")
    built.data.objects["Sphere"].data.materials.append(mat)
    built.data.lights["Sun"].classic_shading.specular = (math.inf, 0, 0, 1)  # stored as FLT_MAX
    expect_refusal(built, "Sun", "specular[0]", "3.4028")
    assert not mat.classic_shading.use


@pytest.mark.parametrize("light, fragment", [
    (Light("Cone", "SPOT", spot_cutoff=120.0), "Cone: spot_cutoff = 120.0"),
    (Light("Dim", "POINT", linear_attenuation=-0.5), "Dim: linear_attenuation = -0.5"),
    (Light("Void", "POINT", diffuse=None), "Void: diffuse = None"),
    (Light("Odd", "AREA"), "Odd: type = 'AREA'"),
    (Light("Lost", "SPOT", spot_direction=(0.0, 0.0, 0.0)), "Lost: spot_direction"),
    (Light("Wild", "POINT", position=(0.0, float("nan"), 0.0)), "Wild: position[1] = nan"),
])
def test_state_validation_names_light_and_value(light, fragment):
    with pytest.raises(StateError) as info:
        LightingState([light], [Material("M")]).validate()
    assert fragment in str(info.value), str(info.value)


@pytest.mark.parametrize("material, fragment", [
    (Material("Rough", shininess=-1.0), "Rough: shininess = -1.0"),
    (Material("Odd", specular_model="COOK_TORRANCE"), "Odd: specular_model"),
    (Material("Half", diffuse=(1.0, 0.5)), "Half: diffuse = (1.0, 0.5) has 2 components"),
])
def test_state_validation_names_material_and_value(material, fragment):
    with pytest.raises(StateError) as info:
        LightingState([], [material]).validate()
    assert fragment in str(info.value), str(info.value)
