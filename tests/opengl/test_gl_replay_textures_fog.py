"""The replay of version-2 files (textures, colour material, fog, per-object lights) in real
OpenGL (Mesa) against tests/gl_spec.py's transcription of the specification.

The reference casts a ray through each pixel centre into the file's triangles (in eye space,
so the barycentric weights are OpenGL's perspective-correct ones), lights each vertex with
gl_spec (its colour material applied), interpolates the clamped colours (Gouraud) or takes the
last vertex's (flat), samples the texture, applies the environment, the colour sum and fog,
all with gl_spec. Pixels are compared where five rays (the centre and +-0.6 px) hit the same
triangle and, textured, the same texel (NEAREST) or 2x2 texel cell (LINEAR): off triangle edges
and off texel boundaries. Where fog is on and the colour sum (or ADD) passes 1, Mesa fogs the
unclamped sum (the reference text's last paragraph): those pixels are masked and counted.

Asserted per pixel and channel (``allowed``): two float32 floors (Mesa's float32 against the
float64 reference; measured 5.8e-7), plus where the specification leaves Mesa latitude:
LINEAR filtering's 8-bit weights (tolerances.linear_filter_allowance; measured 1.1/255) and
radial fog's distance, which Mesa computes per vertex and interpolates (the difference between
the two, worked out per pixel by ``reference``; measured 0.84/255).
"""


import gl_offscreen  # first: it picks PyOpenGL's platform

import numpy as np
import pytest

import gl_replay
import needs
from classic_shading.addon.files import gl_io
from scenes import v2
from textures_fog_reference import COLOR_MATERIALS, FOG_COLOR, FOG_IDS, FOGS, REACH, reference
from tolerances import FLOAT32_FLOOR, linear_filter_allowance

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)


def allowed(doc, latitude):
    """Per pixel and channel, Mesa against the reference: two float32 floors, the 8-bit
    filter weights of a LINEAR texture and radial fog's interpolated distance."""
    tol = FLOAT32_FLOOR + latitude["fog"]
    for e in doc["materials"]:
        t = e.get("texture")
        if t is not None and t["filter"] == "LINEAR":
            tol = tol + linear_filter_allowance(doc["_textures"][t["image"]], t["wrap"])
    return tol


def compare(tmp_path, label, min_pixels=1500, **scene_options):
    import bpy

    scene = v2.textured_scene(**dict({"resolution": (128, 128)}, **scene_options))
    path = tmp_path / "v2.json"
    gl_io.export_file(scene, str(path))
    doc = gl_io.read_file(str(path))  # the file as a GL program reads it, PNG included
    draws = gl_replay.scene_draws(scene, doc)
    w, h = doc["camera"]["resolution"]
    info = {}
    gl_image = gl_replay.replay(doc, draws, w, h, info)
    latitude = {}
    want, usable, fog_masked = reference(doc, draws, latitude)
    sel = usable & (gl_image[..., 3] > 0)
    assert sel.sum() >= min_pixels, (label, int(sel.sum()))
    d = np.abs(gl_image - want)[sel]
    tol = allowed(doc, latitude)[sel]
    print(f"\n{label} (bpy {bpy.app.version_string}, {info['GL_RENDERER']}): max "
          f"{d.max():.3g} = {d.max() * 255:.4f}/255 over {int(sel.sum())} px"
          + (f"; {fog_masked} px masked (fog of a sum past 1)" if fog_masked else "")
          + f"; allowed up to {tol.max() * 255:.4f}/255, worst difference/allowed "
          f"{(d / tol).max():.3g}")
    assert np.isfinite(gl_image).all()
    assert (d <= tol).all(), (label, float(d.max()) * 255, float((d / tol).max()))
    return gl_image, want, sel, doc, fog_masked


ENVS = [(env, fmt) for env in ("MODULATE", "REPLACE", "DECAL", "ADD", "BLEND")
        for fmt in ("RGBA", "RGB")]


@pytest.mark.parametrize("env, fmt", ENVS)
def test_texture_environments(bpy_clean, tmp_path, env, fmt):
    compare(tmp_path, f"texture {env} {fmt}, Gouraud, nearest, repeat", env_mode=env, fmt=fmt)


@pytest.mark.parametrize("filt, wrap, mode", [("LINEAR", "REPEAT", "GOURAUD"),
                                              ("LINEAR", "CLAMP_TO_EDGE", "FLAT"),
                                              ("NEAREST", "CLAMP_TO_EDGE", "FLAT")])
def test_filters_and_wraps(bpy_clean, tmp_path, filt, wrap, mode):
    # a UV scale of 1.6: the texture repeats, or its edge texels are stretched (clamp)
    compare(tmp_path, f"texture MODULATE, {mode}, {filt}, {wrap}", filter=filt, wrap=wrap,
            mode=mode, uv_scale=1.6)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("cm", COLOR_MATERIALS)
def test_color_material(bpy_clean, tmp_path, cm, mode):
    compare(tmp_path, f"colour material {cm}, {mode} (provoking vertex)", color_material=cm,
            mode=mode)


@pytest.mark.parametrize("distance", ["EYE_PLANE_ABSOLUTE", "EYE_RADIAL"])
@pytest.mark.parametrize("fog", FOGS, ids=FOG_IDS)
def test_fog(bpy_clean, tmp_path, fog, distance):
    fog = dict(fog, color=FOG_COLOR, distance=distance)
    compare(tmp_path, f"fog {fog['mode']} {distance}, texture MODULATE, Gouraud", fog=fog)


def test_per_object_lights(bpy_clean, tmp_path):
    """"Far" is drawn with GL_LIGHT0 (Key) off: the replay matches the reference that
    leaves it out, and differs from one where Key reaches it."""
    gl_image, want, sel, doc, _ = compare(tmp_path, "per-object lights (Far without Key)")
    far = np.zeros_like(sel)
    draws = gl_replay.scene_draws(__import__("bpy").context.scene, doc)
    REACH["Far"] = {"Key", "Sky"}
    try:
        lit_by_all, _, _ = reference(doc, draws)
    finally:
        REACH["Far"] = {"Sky"}
    far = sel & (np.abs(lit_by_all - want).max(axis=2) > 0.02)  # where Key would show
    assert far.sum() > 50, int(far.sum())
    assert np.abs(gl_image - lit_by_all)[far].max() > 0.02


def test_fog_of_a_sum_past_one_is_masked(bpy_clean, tmp_path):
    """ADD pushes the sum past 1: Mesa fogs it unclamped (the reference text's quirk); the
    comparison masks those pixels, counts them, and still holds everywhere else."""
    fog = {"mode": "LINEAR", "start": 4.0, "end": 9.0, "color": (0.6, 0.65, 0.8, 1.0)}
    *_, masked = compare(tmp_path, "fog LINEAR, texture ADD (sums past 1 masked)",
                         min_pixels=150, env_mode="ADD", fog=fog)
    assert masked > 100, masked


def test_gl_replay_script_reads_the_png_beside_the_file(bpy_clean, tmp_path):
    """scripts/gl_replay.py on a saved scene and its version-2 file draws what the replay
    in this process draws (the texture read from the PNG beside the JSON)."""
    import pathlib
    import subprocess
    import sys

    from harness import measure

    scene = v2.textured_scene(env_mode="DECAL", color_material="DIFFUSE",
                              fog={"mode": "EXP", "density": 0.1, "color": (0.5, 0.5, 0.6, 1)})
    blend, state = tmp_path / "s.blend", tmp_path / "s.json"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    gl_io.export_file(scene, str(state))
    assert (tmp_path / "s.Checker.png").exists()
    root = pathlib.Path(__file__).parents[2]
    out = tmp_path / "gl.exr"
    r = subprocess.run([sys.executable, str(root / "scripts" / "gl_replay.py"), str(blend),
                        str(state), "--output", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    doc = gl_io.read_file(str(state))
    w, h = doc["camera"]["resolution"]
    here = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h)
    there = measure.read_exr(out)
    assert (here[..., 3] > 0).sum() > 1000
    assert np.abs(there - here).max() <= 1e-6


# --- version 3: the alpha test and blending, over an opaque wall -------------------------------
# The board's alpha is 0.9 x the checker's texel alpha (MODULATE RGBA: 0.318, 0.409, 0.505,
# 0.6, 0.692, 0.787, 0.882): each reference lies between two of them (a tie is decided by
# float rounding, Mesa's float32 and the reference's float64 apart), cuts some texels and
# keeps others; the wall behind shows where it cuts.
ALPHA_TESTS = [("GREATER", 0.55), ("GEQUAL", 0.45), ("LESS", 0.65), ("LEQUAL", 0.74),
               ("NEVER", 0.5), ("ALWAYS", 0.5)]


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("test", ALPHA_TESTS, ids=[f for f, _ in ALPHA_TESTS])
def test_alpha_test(bpy_clean, tmp_path, test, mode):
    gl_image, want, sel, doc, _ = compare(
        tmp_path, f"alpha test {test[0]} {test[1]}, texture MODULATE RGBA, {mode}",
        alpha_test=test, mode=mode, wall=True)
    assert doc["version"] == 3
    kept = sel & (np.abs(want - reference_without_alpha(doc, tmp_path)).max(axis=2) < 1e-12)
    if test[0] not in ("NEVER", "ALWAYS"):  # the reference cuts some texels, keeps others
        assert 100 < kept.sum() < sel.sum() - 100, int(kept.sum())


def reference_without_alpha(doc, tmp_path):
    """The reference of the same file with every material's alpha test and blend off."""
    import copy

    import bpy

    plain = copy.deepcopy(doc)
    for m in plain["materials"]:
        m.pop("alpha_test", None)
        m.pop("blend", None)
    plain["_textures"] = doc["_textures"]
    return reference(plain, gl_replay.scene_draws(bpy.context.scene, plain))[0]


@pytest.mark.parametrize("func", ["EQUAL", "NOTEQUAL"])
def test_alpha_test_equal_on_a_provoking_vertex_alpha(bpy_clean, tmp_path, func):
    """GL_EQUAL and GL_NOTEQUAL need the fragment's alpha exactly: flat, untextured, colour
    material DIFFUSE, whose alpha is the provoking vertex's colour alpha as it is. The
    board's "Col" alpha is 0.5 + 0.5 y over its rows (0.5, 0.6, ..., 1.0); a face's last
    vertex is on its upper row: ref 0.8 keeps the third row of faces only, or all but it.
    (Against a texel's code / 255 Mesa's float buffer never matches: its 8-bit-to-float
    conversion of the texel is an ulp from code / 255.)"""
    gl_image, want, sel, doc, _ = compare(
        tmp_path, f"alpha test {func} 0.8, flat, colour material DIFFUSE", mode="FLAT",
        texture=False, color_material="DIFFUSE", alpha_test=(func, 0.8), wall=True)
    shown = sel & (np.abs(want - reference_without_alpha(doc, tmp_path)).max(axis=2) < 1e-12)
    assert 100 < shown.sum() < sel.sum() - 100, int(shown.sum())


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("case", ["diffuse alpha", "texture alpha", "vertex alpha",
                                  "cut-out and blend"])
def test_blending_over_what_is_behind(bpy_clean, tmp_path, case, mode):
    """glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA) over the wall and "Far" (drawn
    back to front): the diffuse alpha alone (untextured), the texture's alpha (MODULATE
    RGBA), the vertex colour's alpha (colour material DIFFUSE, its alpha 0.5 .. 1), and an
    alpha test with blending."""
    options = {"diffuse alpha": dict(texture=False, diffuse_alpha=0.45),
               "texture alpha": dict(),
               "vertex alpha": dict(texture=False, color_material="DIFFUSE"),
               "cut-out and blend": dict(alpha_test=("GREATER", 0.5))}[case]
    gl_image, want, sel, doc, _ = compare(tmp_path, f"blend, {case}, {mode}", blend=True,
                                          wall=True, mode=mode, **options)
    opaque = reference_without_alpha(doc, tmp_path)
    see_through = sel & (np.abs(want - opaque).max(axis=2) > 0.02)
    assert see_through.sum() > 1000, int(see_through.sum())
