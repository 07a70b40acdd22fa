"""A saved file on a render farm: a fresh process per frame (as Flamenco runs
``blender -b file.blend -f N``), auto-exec off and on, the extension absent or present.

Per-pixel and flat trees follow animated lights by themselves (drivers); Gouraud colours
come from the Classic Shading modifier, which reads the lights live: every frame is lit
from that frame, the extension present or not, also in an animation render."""


import numpy as np
import pytest

from classic_shading.addon.trees.material_builder import GOURAUD_LABEL, GOURAUD_NOTE
from farm_frames import error, run_frame
from harness import measure, render_setup
from scenes import builders as scenes


def animated_scene(bpy, mode):
    scene = scenes.coarse_sphere_scene(mode, flat_rule="PROVOKING")
    scene.frame_start, scene.frame_end = 1, 3
    scenes.animate_point_and_sun((1, 3))
    bpy.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles")
    return scene


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["PIXEL", "FLAT", "GOURAUD"])
def test_without_the_extension_frames_follow_the_lights(bpy_clean, tmp_path, mode):
    bpy = bpy_clean
    scene = animated_scene(bpy, mode)
    blend = tmp_path / "farm.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    tol = 3e-4 if mode == "PIXEL" else 1e-4
    seen = []
    for frame, autoexec in ((1, False), (2, False), (3, False), (2, True)):
        out = tmp_path / f"f{frame}_{int(autoexec)}.exr"
        run_frame(blend, frame, out, extension=False, autoexec=autoexec)
        image = measure.read_exr(out)
        err = error(bpy, scene, image, frame, mode)
        seen.append(image)
        print(f"\n{mode}, extension absent, frame {frame}, auto-exec "
              f"{'on' if autoexec else 'off'}: max error {err:.3g}")
        assert err <= tol
    assert np.abs(seen[0] - seen[2]).max() > 0.05  # the frames really differ
    assert np.abs(seen[1] - seen[3]).max() <= 1e-6  # -y and -Y render the same


@pytest.mark.slow
def test_gouraud_rebakes_per_frame_with_the_extension(bpy_clean, tmp_path):
    bpy = bpy_clean
    scene = animated_scene(bpy, "GOURAUD")
    tree = bpy.data.materials["Shiny"].node_tree
    note = next(n for n in tree.nodes if n.bl_idname == "NodeFrame" and n.label == GOURAUD_LABEL)
    assert note.text.as_string() == GOURAUD_NOTE and "modifier" in GOURAUD_NOTE
    scene.frame_set(1)
    blend = tmp_path / "farm.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    for frame in (1, 3):
        out = tmp_path / f"g{frame}.exr"
        run_frame(blend, frame, out, extension=True)
        err = error(bpy, scene, measure.read_exr(out), frame, "GOURAUD")
        print(f"\nGouraud, extension present, fresh process, frame {frame}: max error {err:.3g}")
        assert err <= 1e-4
    # blender -b -a: one process renders every frame
    run_frame(blend, "all", tmp_path / "anim_####", extension=True)
    for frame in (1, 2, 3):
        image = measure.read_exr(tmp_path / f"anim_{frame:04d}.exr")
        err = error(bpy, scene, image, frame, "GOURAUD")
        print(f"Gouraud, animation render, frame {frame}: max error {err:.3g}")
        assert err <= 1e-4
    # without the extension the modifier still lights frame 3 (said in the tree's note)
    out = tmp_path / "absent3.exr"
    run_frame(blend, 3, out, extension=False)
    assert error(bpy, scene, measure.read_exr(out), 3, "GOURAUD") <= 1e-4
