"""The OpenGL look: Blender's saved 8-bit PNG equals what fixed-function OpenGL writes."""

import numpy as np
import pytest

import gl_offscreen  # noqa: F401  (first: it picks PyOpenGL's platform)
import gl_replay
import _scenes as scenes
from classic_shading.addon import gl_io, measure, render_setup
from classic_shading.addon.lighting import gl_import

OK, WHY = gl_offscreen.available()


def read_png_bytes(bpy, path):
    image = bpy.data.images.load(str(path))
    image.colorspace_settings.name = "Non-Color"
    w, h = image.size
    px = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(px)
    bpy.data.images.remove(image)
    return np.round(px.reshape(h, w, 4)[::-1] * 255.0)  # Blender's rows start at the bottom


@pytest.mark.skipif(not OK, reason=f"no OpenGL: {WHY}")
@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_opengl_look_png_matches_opengl_within_one_level(bpy_clean, tmp_path, mode):
    scene = scenes.coarse_sphere_scene(mode, flat_rule="PROVOKING")
    scene.view_settings.view_transform = "Standard"  # what the look must undo
    scene.classic_shading.opengl_look = True
    bpy_clean.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles", exr=False)
    render_setup.render_to(scene, str(tmp_path / "blender.png"))
    blender = read_png_bytes(bpy_clean, tmp_path / "blender.png")
    text, _ = gl_io.export_text(scene)
    doc = gl_import.parse(text)
    gl = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), 128, 128)
    gl_bytes = np.round(np.clip(gl, 0, 1) * 255.0)
    # pixels on no triangle edge (flat colours jump there: a hair's shift picks another)
    interior = measure.reference_of(scene).triangle_interior() & (gl[..., 3] > 0.5)
    diff = np.abs(blender[..., :3] - gl_bytes[..., :3])[interior]
    print(f"\nOpenGL look, {mode}: PNG vs OpenGL framebuffer, max {diff.max():.0f}/255 "
          f"over {interior.sum()} px, {np.mean(diff > 0) * 100:.2f}% differ by one level")
    assert interior.sum() > 700
    assert diff.max() <= 1


def test_look_restores_the_view_settings(bpy_clean):
    scene = bpy_clean.context.scene
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = 0.5
    scene.classic_shading.opengl_look = True
    assert scene.view_settings.view_transform == "Raw" and scene.view_settings.exposure == 0
    assert scene.render.dither_intensity == 0
    scene.classic_shading.opengl_look = False
    assert scene.view_settings.view_transform == "Standard"
    assert scene.view_settings.exposure == 0.5 and scene.render.dither_intensity == 1.0
