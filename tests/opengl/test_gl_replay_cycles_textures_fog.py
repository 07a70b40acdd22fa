"""Blender (Cycles, the classic trees) against real OpenGL (Mesa, scripts/gl_replay.py) for
version 2: texture environments, colour material, fog, per-object lights, Gouraud and flat
(provoking vertex), on the scene of the replay's own tests (scripts/scenes/v2.py).

Compared where tests/opengl/test_gl_replay_textures_fog.py compares Mesa with the specification:
pixels off triangle edges and off texel boundaries (five rays on the same triangle and texel or 2x2
texel cell), fog of a colour sum past 1 masked (Mesa fogs it unclamped; the reference text's
last paragraph). Asserted per pixel and channel as version 1 is (tests/opengl/test_gl_replay.py
``allowed``): Cycles' sample offset times the slope read off Mesa's image, plus two float32
floors (measured 0.002/255); with a LINEAR texture plus the 8-bit filter weights' reach
(tolerances.linear_filter_allowance; measured 1.1/255), Cycles filtering in float.
"""

import gl_offscreen  # first: it picks PyOpenGL's platform

import numpy as np
import pytest

import gl_replay
import needs
from classic_shading.addon.files import gl_io
from harness import measure
from mesa_compare import allowed as version_1_allowed
from scenes import v2
from textures_fog_reference import COLOR_MATERIALS, FOG_COLOR, FOG_IDS, FOGS, reference
from tolerances import linear_filter_allowance

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)


def allowed(doc, gl_image):
    """Version 1's allowance (the sample offset times the slope, two float32 floors), plus
    the 8-bit filter weights' reach where a material filters its texture LINEAR."""
    tol = version_1_allowed(gl_image)
    for e in doc["materials"]:
        t = e.get("texture")
        if t is not None and t["filter"] == "LINEAR":
            tol = tol + linear_filter_allowance(doc["_textures"][t["image"]], t["wrap"])
    return tol


def compare(tmp_path, label, **options):
    import bpy

    scene = v2.textured_scene(**dict({"resolution": (128, 128)}, **options))
    bpy.ops.classic_shading.update_materials()
    path = tmp_path / "v2.json"
    gl_io.export_file(scene, str(path))
    doc = gl_io.read_file(str(path))
    draws = gl_replay.scene_draws(scene, doc)
    w, h = doc["camera"]["resolution"]
    info = {}
    gl_image = gl_replay.replay(doc, draws, w, h, info)
    _, usable, masked = reference(doc, draws)
    m = measure.measure(scene)
    sel = usable & (gl_image[..., 3] > 0) & m.off_edges
    assert sel.sum() > 1000, (label, int(sel.sum()))
    d = np.abs(gl_image[..., :3] - m.image[..., :3])[sel]
    tol = allowed(doc, gl_image)[sel]
    print(f"\n{label} (bpy {bpy.app.version_string}, {info['GL_RENDERER']}): Cycles vs Mesa "
          f"max {d.max():.3g} = {d.max() * 255:.4f}/255 over {int(sel.sum())} px"
          + (f" ({masked} px masked: fog of a sum past 1)" if masked else "")
          + f"; allowed up to {tol.max() * 255:.4f}/255, worst difference/allowed "
          f"{(d / tol).max():.3g}")
    assert np.isfinite(m.image).all()
    assert (d <= tol).all(), (label, float(d.max()) * 255, float((d / tol).max()))


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("env", ["MODULATE", "REPLACE", "DECAL", "ADD", "BLEND"])
def test_texture_environments(bpy_clean, tmp_path, env, mode):
    compare(tmp_path, f"texture {env} RGBA, {mode}, nearest, repeat", env_mode=env, mode=mode)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("cm", COLOR_MATERIALS)
def test_color_material(bpy_clean, tmp_path, cm, mode):
    compare(tmp_path, f"colour material {cm}, {mode}", color_material=cm, mode=mode)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("fog", FOGS, ids=FOG_IDS)
def test_fog(bpy_clean, tmp_path, fog, mode):
    fog = dict(fog, color=FOG_COLOR)
    compare(tmp_path, f"fog {fog['mode']}, texture MODULATE nearest, {mode}", fog=fog,
            mode=mode)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("wrap", ["REPEAT", "CLAMP_TO_EDGE"])
def test_linear_filter(bpy_clean, tmp_path, wrap, mode):
    # Mesa filters with 8-bit weights (tests/opengl/test_gl_replay_textures_fog.py: up to 1.1/255
    # from the specification), Cycles in float
    compare(tmp_path, f"texture MODULATE linear {wrap}, {mode}", mode=mode, filter="LINEAR",
            wrap=wrap, uv_scale=1.6)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_opengl_look_png_is_the_framebuffer(bpy_clean, tmp_path, mode):
    """The 8-bit PNG Blender saves with the OpenGL look against Mesa's 8-bit framebuffer, a
    texture, colour material and fog at once: within one level (the PNG rounds Cycles'
    float, the framebuffer Mesa's; they differ by 0.002/255 before rounding)."""
    import bpy

    from look_render import render_look_png

    scene = v2.textured_scene(resolution=(128, 128), mode=mode, color_material="DIFFUSE",
                              fog={"mode": "EXP", "density": 0.12,
                                   "color": (0.6, 0.65, 0.8, 1.0)})
    png = render_look_png(bpy, scene, tmp_path)
    path = tmp_path / "v2.json"
    gl_io.export_file(scene, str(path))
    doc = gl_io.read_file(str(path))
    draws = gl_replay.scene_draws(scene, doc)
    gl = gl_replay.replay(doc, draws, 128, 128)
    _, usable, _ = reference(doc, draws)
    sel = usable & (gl[..., 3] > 0) & (png[..., 3] == 255)
    diff = np.abs(png[..., :3] - np.round(np.clip(gl[..., :3], 0, 1) * 255.0))[sel]
    print(f"\nOpenGL look PNG vs Mesa's 8-bit framebuffer, {mode}, texture + colour material + "
          f"fog: max {diff.max():.0f}/255 over {int(sel.sum())} px, "
          f"{np.mean(diff.max(-1) > 0) * 100:.2f}% one level apart")
    assert sel.sum() > 1000 and diff.max() <= 1


# --- version 3: the alpha test and blending, Blender against Mesa ------------------------------

@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("case, options", [
    ("cut-out GEQUAL, texture alpha", dict(alpha_test=("GEQUAL", 0.45))),
    ("cut-out LESS, vertex alpha", dict(alpha_test=("LESS", 0.75), texture=False,
                                        color_material="DIFFUSE")),
    ("blend, texture alpha", dict(blend=True)),
    ("blend, vertex alpha", dict(blend=True, texture=False, color_material="DIFFUSE")),
    ("cut-out and blend", dict(alpha_test=("GREATER", 0.55), blend=True))],
    ids=lambda x: x if isinstance(x, str) else "")
def test_alpha_test_and_blending(bpy_clean, tmp_path, case, options, mode):
    """Cycles (the Transparent BSDF mixed by the coverage) against Mesa (glAlphaFunc,
    glBlendFunc, the blended triangles back to front) over an opaque wall, at the pixels
    where the replay's own test compares Mesa with the specification: off triangle edges,
    texel boundaries and cut edges (every layer's)."""
    compare(tmp_path, f"{case}, {mode}", mode=mode, wall=True, **options)
