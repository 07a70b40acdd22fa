"""A saved file renders the same in a fresh process with the extension absent, auto-exec off."""


import numpy as np

from figures import hold
from fresh_process import here_and_fresh, render_fresh
from harness import measure, render_setup
from scenes import builders as scenes


def test_saved_file_renders_identically_without_the_extension(bpy_clean, tmp_path):
    bpy = bpy_clean
    scene = scenes.three_lights_scene()
    bpy.ops.classic_shading.update_materials()
    diff, _ = here_and_fresh(scene, tmp_path)
    print(f"\nsame file, fresh process, no extension, auto-exec off: max difference {diff:.3g}")
    hold("saved.fresh", diff, 1e-6, "a saved per-pixel file rendered in a fresh process with the "
         "extension absent and auto-exec off, against the render made with it: max difference")


def test_saved_file_follows_a_moved_light_without_the_extension(bpy_clean, tmp_path):
    bpy = bpy_clean
    scene = scenes.three_lights_scene()
    bpy.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles")
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    there = render_fresh(blend, tmp_path / "moved.exr", move="-1.0,-2.5,-1.5")
    bpy.data.objects["Point"].location = (-1.0, -2.5, -1.5)
    bpy.context.view_layer.update()
    ref = measure.reference_of(scene)
    covered = ref.interior() & (there[..., 3] > 0.999)
    err = float(np.abs(there[..., :3] - ref.color)[covered].max())
    print(f"\nmoved light in a fresh process without the extension: interior max {err:.3g}")
    hold("saved.fresh.moved_light", err, 3e-4, "the same file with a light moved there "
         "(drivers, no Python), against the float64 reference: interior max abs error "
         "(Cycles' sample offset x the slope)")


def test_saved_alpha_renders_identically_without_the_extension(bpy_clean, tmp_path):
    """Version 3's cut-outs and blends are native nodes (a Transparent BSDF mixed by the
    coverage; Gouraud and flat's vertex alpha stored by the modifier): one board per mode,
    cut by its vertex colour's alpha and blended, over an opaque wall."""
    bpy = bpy_clean
    from scenes import v2

    scene = v2.textured_scene(resolution=(64, 64), mode="GOURAUD", wall=True, blend=True,
                              texture=False, color_material="DIFFUSE",
                              alpha_test=("LESS", 0.75))
    board = bpy.data.objects["Board"]
    for mode, dx in (("PIXEL", -2.5), ("FLAT", 2.5)):  # the board's twins in the other modes
        twin = board.copy()
        twin.data = board.data.copy()
        twin.location.x += dx
        mat = board.active_material.copy()
        mat.name, mat.classic_shading.mode = f"Painted {mode}", mode
        twin.material_slots[0].material = mat
        scene.collection.objects.link(twin)
    scene.camera.data.lens = 25.0
    bpy.ops.classic_shading.update_materials()
    diff, here = here_and_fresh(scene, tmp_path)
    ref = measure.reference_of(scene)
    through = ref.mask & (ref.layers[..., 1] >= 0)  # the wall seen through the boards
    print(f"\nalpha in every mode, same file, fresh process, no extension: max difference "
          f"{diff:.3g}; {int(through.sum())} px see the wall through a board")
    assert through.sum() > 300
    assert diff <= 1e-6
