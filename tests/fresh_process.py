"""A saved file rendered in a fresh Blender with the extension absent and auto-exec off, the
way the saved-file tests do it (tests/renders/test_saved_file.py and the render tests that
check the same of their own scenes)."""

import subprocess
import sys
import textwrap

import numpy as np

from harness import measure

FRESH = textwrap.dedent("""
    import sys
    import bpy
    bpy.context.preferences.filepaths.use_scripts_auto_execute = False
    bpy.ops.wm.open_mainfile(filepath=sys.argv[1], load_ui=False)
    assert not hasattr(bpy.types.Scene, "classic_shading"), "the extension is loaded"
    scene = bpy.context.scene
    if len(sys.argv) > 3:  # move the point light: the drivers must follow
        bpy.data.objects["Point"].location = tuple(float(x) for x in sys.argv[3].split(","))
    scene.render.filepath = sys.argv[2]
    bpy.ops.render.render(write_still=True)
""")


def render_fresh(blend, exr, move=None):
    args = [sys.executable, "-c", FRESH, str(blend), str(exr)] + ([move] if move else [])
    run = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return measure.read_exr(exr)


def here_and_fresh(scene, tmp_path):
    """``scene`` rendered here, then saved and rendered in a fresh process without the
    extension: the largest difference between the two images, and the image rendered here."""
    import bpy

    here = measure.render_exr(scene, str(tmp_path / "here.exr"))
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    there = render_fresh(blend, tmp_path / "there.exr")
    return float(np.abs(here - there).max()), here
