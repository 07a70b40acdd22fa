"""A light's variant (what its shared group computes for a material) is read by name, and the
group identity saved in files keeps the form it had as a plain 8-tuple."""

from classic_shading.addon.lighting.equation import plan_light
from classic_shading.addon.lighting.state import Light, Material
from classic_shading.addon.lighting.tree_keys import (
    LightVariant,
    identity,
    inputs_of,
    outputs_of,
    variant,
)


def _spot_and_phong(shininess):
    light = Light(name="Key", type="SPOT", spot_cutoff=30.0, linear_attenuation=0.5,
                  ambient=(0.1, 0.1, 0.1, 1.0))
    material = Material(name="m", specular=(1.0, 1.0, 1.0, 1.0), shininess=shininess,
                        specular_model="PHONG")
    return light, material, plan_light(light, material)


def test_fields_say_what_the_group_computes():
    light, material, plan = _spot_and_phong(200.0)  # above OpenGL's 128: the stable form
    var = variant(plan, material, True, False, (1.0, 1.0, 1.0), (1.0, 1.0, 1.0),
                  (1.0, 1.0, 1.0))
    assert isinstance(var, LightVariant)
    assert (var.ambient, var.diffuse, var.lobe, var.attenuated, var.cone, var.separate,
            var.full) == (True, True, "PHONG sharp", True, True, True, False)
    assert var.folded == (True, False, False)  # I_a 1 stands for the light's 0.1: folded
    assert [name for name, _ in inputs_of(light, var)] == ["P", "n", "v", "k_a", "k_d", "k_s",
                                                            "n_shiny"]
    assert [name for name, _ in outputs_of(var)] == ["color", "specular"]


def test_the_saved_identity_is_the_plain_tuple_s():
    light, material, plan = _spot_and_phong(0.0)
    var = variant(plan, material, False, False, (0.1, 0.1, 0.1), (1.0, 1.0, 1.0),
                  (1.0, 1.0, 1.0))
    assert var.lobe == "gate" and [n for n, _ in outputs_of(var)] == ["color"]
    assert identity(light, var) == \
        "light part|Key|(True, True, 'gate', True, True, False, False, (False, False, False))"
