"""The OpenGL look: 8-bit images equal to what a fixed-function program writes.

A fixed-function program writes the lit value straight into the framebuffer; Blender's
colour management would instead encode it for display (sRGB, AgX, ...) and dither it. The
look sets the Raw view transform with no look, exposure, gamma, curves or dither, so a saved
PNG holds round(255 * value). Turning it off restores the view settings it replaced.

It is on by default where the classic materials are the point: a scene the extension makes
classic (``adopt``, called by every update of the trees) gets it, unless the user has had a
say. The user has had a say when they switched the look on or off themselves (recorded in
``look_chosen``), or when the view settings are no longer a new scene's defaults (AgX, or
Filmic in files from before 4.0 and in ``bpy.data.scenes.new`` on 4.2; look None, exposure 0,
gamma 1, no curves): a view transform they picked is kept.
"""

from __future__ import annotations

import json

SETTINGS = ("view_transform", "look", "exposure", "gamma", "use_curve_mapping")
DEFAULT_TRANSFORMS = ("AgX", "Filmic")  # what Blender gives a new scene (4.x/5.x, older files)

_automatic = False  # set while ``adopt`` switches the look on: not the user's choice


def has_default_view(scene) -> bool:
    """The scene's view settings are Blender's defaults: nobody chose a view transform."""
    vs = scene.view_settings
    return (vs.view_transform in DEFAULT_TRANSFORMS and vs.look == "None"
            and vs.exposure == 0.0 and vs.gamma == 1.0 and not vs.use_curve_mapping)


def adopt(scene) -> bool:
    """Switch the look on for a scene just made classic, unless the user has had a say
    (see the module's docstring). Returns whether it switched it on."""
    global _automatic
    cs = getattr(scene, "classic_shading", None)
    if cs is None or cs.opengl_look or cs.look_chosen or not has_default_view(scene):
        return False
    _automatic = True
    try:
        cs.opengl_look = True  # its update callback calls apply()
    finally:
        _automatic = False
    return True


def apply(scene, cs=None):
    if scene is None:
        return
    cs = cs or scene.classic_shading
    if not _automatic and not cs.look_chosen:
        cs.look_chosen = True  # the user (or a script) switched it: never adopt again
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
