"""The OpenGL look: 8-bit images equal to what a fixed-function program writes.

A fixed-function program writes the lit value straight into the framebuffer; Blender's
colour management would instead encode it for display (sRGB, AgX, ...) and dither it. The
look sets the Raw view transform with no look, exposure, gamma, curves or dither, so a saved
PNG holds round(255 * value). Turning it off restores the view settings it replaced.
"""

from __future__ import annotations

import json

SETTINGS = ("view_transform", "look", "exposure", "gamma", "use_curve_mapping")


def apply(scene, cs=None):
    if scene is None:
        return
    cs = cs or scene.classic_shading
    vs = scene.view_settings
    if cs.opengl_look:
        if not cs.saved_view:
            saved = {k: getattr(vs, k) for k in SETTINGS}
            saved["dither_intensity"] = scene.render.dither_intensity
            cs.saved_view = json.dumps(saved)
        vs.view_transform = "Raw"
        vs.look = "None"
        vs.exposure, vs.gamma, vs.use_curve_mapping = 0.0, 1.0, False
        scene.render.dither_intensity = 0.0
    elif cs.saved_view:
        saved = json.loads(cs.saved_view)
        for k in SETTINGS:
            try:
                setattr(vs, k, saved[k])
            except (TypeError, KeyError):
                pass
        scene.render.dither_intensity = saved.get("dither_intensity", 1.0)
        cs.saved_view = ""
