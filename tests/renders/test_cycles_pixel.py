"""Per-pixel mode in Cycles against the float64 reference renderer.

Cycles with 1 sample and a Box filter of 0.01 samples each pixel a fixed 0.0005 px from its
centre (1/2048 px, read off a calibration render). Against pixel-centre rays that offset
times the image gradient is the whole error; against rays through Cycles' own sample point
what is left is float32 arithmetic in the nodes.
"""

import math

import pytest

from pixel_checks import check
from scenes import builders as scenes


def test_three_light_types_match_the_reference(bpy_clean):
    scene = scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    check(scene, "sun + point + spot, shiny sphere", claim="cycles.pixel")


def test_moved_lights_are_followed_without_rebuilding(bpy_clean):
    scene = scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    tree = bpy_clean.data.materials["Shiny"].node_tree
    names_before = sorted(n.name for n in tree.nodes)
    objs = bpy_clean.data.objects
    objs["Point"].location = (-1.5, -2.0, -1.0)
    objs["Spot"].location = (1.0, -3.0, 2.5)
    objs["Spot"].rotation_euler = (math.radians(50), 0.0, math.radians(20))
    objs["Spot"].data.spot_size = math.radians(70)
    objs["Sun"].rotation_euler = (math.radians(-30), math.radians(45), 0.0)
    objs["Camera"].location = (0.5, -6.0, 0.3)
    check(scene, "after moving lights and camera")
    assert sorted(n.name for n in tree.nodes) == names_before  # drivers, not a rebuild


def test_changed_classic_settings_are_followed(bpy_clean):
    scene = scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    bpy_clean.data.lights["Point"].classic_shading.diffuse = (0.1, 0.9, 0.2, 1.0)
    bpy_clean.data.materials["Shiny"].classic_shading.shininess = 5.0
    m = check(scene, "after changing classic settings")
    assert m.image[..., 1][m.covered].mean() > 0.2


@pytest.mark.parametrize("two_side", [False, True])
def test_back_faces_one_and_two_sided(bpy_clean, two_side):
    scenes.clear()
    scenes.add_camera(location=(0.0, -4.0, 0.0), resolution=(32, 32))
    mat = scenes.add_material("Matte", use=True, diffuse=(0.9, 0.6, 0.3, 1.0),
                              specular=(0.5, 0.5, 0.5, 1.0), shininess=8.0)
    # a plane facing away from the camera (+Y), the light on the camera's side
    scenes.add_plane(rotation=(math.radians(-90), 0.0, 0.0), material=mat, size=1.5)
    scenes.add_light("Lamp", "POINT", (0.5, -2.0, 0.8))
    scene = bpy_clean.context.scene
    scene.classic_shading.two_side = two_side
    scene.classic_shading.local_viewer = True
    bpy_clean.ops.classic_shading.update_materials()
    m = check(scene, f"back face, two_side={two_side}")
    lit = m.image[..., 0][m.covered].mean()
    assert (lit > 0.3) if two_side else (lit < 0.25)


def test_infinite_viewer_and_separate_specular(bpy_clean):
    scene = scenes.three_lights_scene()
    scene.classic_shading.local_viewer = False
    scene.classic_shading.color_control = "SEPARATE_SPECULAR_COLOR"
    scene.classic_shading.ambient = (0.4, 0.4, 0.4, 1.0)
    bpy_clean.ops.classic_shading.update_materials()
    check(scene, "infinite viewer, separate specular")
