"""Cycles against real fixed-function OpenGL (Mesa) replaying the scene's export, per pixel
and channel within ``allowed`` (tests/opengl/test_gl_replay.py and the tests that compare
their own scenes so: test_geometry_nodes_gl.py, test_gl_replay_cycles_textures_fog.py)."""

import gl_offscreen  # first: it picks PyOpenGL's platform

import numpy as np

import gl_replay
from classic_shading.addon.files import gl_io
from classic_shading.addon.lighting import gl_import
from figures import hold
from harness import measure
from tolerances import sample_offset_allowance

OK, WHY = gl_offscreen.available()


def allowed(gl_image):
    """The difference allowed per pixel and channel between Cycles (at its sample point) and
    Mesa (at pixel centres): the offset times the slope, plus two float32 floors."""
    return sample_offset_allowance(gl_image, measure.cycles_sample_offset())


def replayed(scene, frame="world", axes="blender"):
    text, _ = gl_io.export_text(scene, frame=frame, axes=axes)
    doc = gl_import.parse(text)
    w, h = doc["camera"]["resolution"]
    info = {}
    return gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h, info), doc, info


def compare(scene, label, frame="world", axes="blender", min_pixels=500, claim=None, what=""):
    """Cycles against Mesa's replay of the scene's export; ``claim``: the id the figures are
    held under."""
    import bpy

    m = measure.measure(scene)
    image, _, info = replayed(scene, frame, axes)
    sel = m.off_edges & (image[..., 3] > 0.5)
    assert sel.sum() > min_pixels, (label, int(sel.sum()))
    d = np.abs(image[..., :3] - m.image[..., :3])[sel]
    tol = allowed(image)[sel]
    print(f"\n{label} (bpy {bpy.app.version_string}, {info['GL_RENDERER']}): max "
          f"{d.max():.3g} = {d.max() * 255:.4f}/255 over {sel.sum()} px; allowed up to "
          f"{tol.max():.3g} = {tol.max() * 255:.4f}/255, worst difference/allowed "
          f"{(d / tol).max():.3g}")
    assert np.isfinite(image).all()
    if claim is None:
        assert (d <= tol).all(), (label, float(d.max()), float((d / tol).max()))
        return m, image
    what = f"{what}, Cycles vs real OpenGL (Mesa llvmpipe, `gl_replay.py`), pixels off " \
        "triangle edges"
    hold(f"{claim}", (d / tol).max(), 1.0,
         f"{what}: worst difference / the allowance per pixel (Cycles' sample offset times the "
         "slope, x2, + 2 x 64 u)")
    hold(f"{claim}.max_255", d.max() * 255, tol.max() * 255,
         f"{what}: max abs difference in 1/255, under the largest allowance")
    return m, image
