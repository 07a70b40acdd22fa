"""The look scene rendered to a PNG by Blender and its pixels read back (tests/opengl/test_look.py,
test_gl_replay_cycles_textures_fog.py)."""

import numpy as np

from harness import render_setup


def render_look_png(bpy, scene, tmp_path):
    """``scene`` made classic and rendered by Cycles to an 8-bit PNG through the OpenGL look
    (over Standard, which the look must undo): its bytes, rows from the top."""
    scene.view_settings.view_transform = "Standard"  # what the look must undo
    scene.classic_shading.opengl_look = True
    bpy.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles", exr=False)
    render_setup.render_to(scene, str(tmp_path / "blender.png"))
    return read_png_bytes(bpy, tmp_path / "blender.png")


def read_png_bytes(bpy, path):
    image = bpy.data.images.load(str(path))
    image.colorspace_settings.name = "Non-Color"
    w, h = image.size
    px = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(px)
    bpy.data.images.remove(image)
    return np.round(px.reshape(h, w, 4)[::-1] * 255.0)  # Blender's rows start at the bottom
