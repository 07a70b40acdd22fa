"""Per-object lights (light linking as OpenGL's glEnable(GL_LIGHTi) per draw call) in the
classic trees, Cycles against the float64 reference, in every mode.

Two spheres share one classic material; the Point light's receiver collection excludes the
right one. Per-pixel and flat trees switch the Point by an Object attribute the extension
sets on each object (``fragment_nodes.unlit_property``); Gouraud's modifier lights each
object with the lights that reach it. Compared at Cycles' sample point, off triangle edges.
"""

import pytest

from classic_shading.addon.lighting.metrics import figures
from classic_shading.addon.trees import fragment_nodes
from harness import measure
from pixel_checks import sample_point_tolerance
from scenes import builders as scenes
from tolerances import FLOAT32_FLOOR


def _scene(mode):
    import bpy

    scene = scenes.three_lights_scene(resolution=(128, 64))
    scene.camera.location = (0.0, -7.0, 0.0)
    mat = bpy.data.materials["Shiny"]
    mat.classic_shading.mode = mode
    mat.classic_shading.flat_rule = "PROVOKING"
    bpy.data.objects.remove(bpy.data.objects["Sphere"])
    scenes.add_sphere("Sphere", location=(-1.3, 0.0, 0.0), segments=10, rings=6, material=mat)
    right = scenes.add_sphere("Right", location=(1.3, 0.0, 0.0), segments=10, rings=6,
                              material=mat)
    links = bpy.data.collections.new("Point receivers")
    links.objects.link(right)
    links.collection_objects[0].light_linking.link_state = "EXCLUDE"
    bpy.data.objects["Point"].light_linking.receiver_collection = links
    return scene


@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD", "FLAT"])
def test_a_light_linked_away_from_one_object(bpy_clean, mode):
    import bpy

    scene = _scene(mode)
    bpy.ops.classic_shading.update_materials()
    right = bpy.data.objects["Right"]
    assert right.get(fragment_nodes.unlit_property("Point")) == 1.0
    assert fragment_nodes.unlit_property("Point") not in bpy.data.objects["Sphere"]
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = m.covered & at_sample.mask & (at_sample.interior() if mode == "PIXEL" else
                                        at_sample.triangle_interior() & m.off_edges)
    got = figures(m.image, at_sample.color, sel)
    # the control: the reference with every light on every object is far off on the right
    bpy.data.objects["Point"].light_linking.receiver_collection = None
    unlinked = figures(m.image, measure.reference_of(scene, measure.cycles_sample_offset()).color,
                       sel)
    print(f"\n{mode}, Point linked away from 'Right' (bpy {bpy.app.version_string}): at "
          f"Cycles' sample point, {'interior' if mode == 'PIXEL' else 'off edges'}: {got}; "
          f"against every light everywhere: {unlinked.max_abs:.3g}")
    assert got.pixels > 1000
    # per-pixel: the sphere's own tolerance at the sample point (5.x's compact normals)
    tol = sample_point_tolerance() if mode == "PIXEL" else 4 * FLOAT32_FLOOR
    assert got.max_abs <= tol, got
    assert unlinked.max_abs > 0.05


def test_the_switch_works_in_a_saved_file_without_the_extension(bpy_clean, tmp_path):
    """The per-pixel switch is an Object attribute of a plain custom property: a fresh
    process without the extension, auto-exec off, renders the same image."""
    import bpy

    from fresh_process import here_and_fresh

    scene = _scene("PIXEL")
    bpy.ops.classic_shading.update_materials()
    diff, _ = here_and_fresh(scene, tmp_path)
    print(f"\nlight linked away, per-pixel switch, fresh process without the extension: "
          f"max difference {diff:.3g}")
    assert diff <= 1e-6
