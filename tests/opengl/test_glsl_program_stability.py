"""The stability suite's stiff cases (scripts/scenes/stability_cases.py) drawn by the program
form in Mesa (GLSL 1.20 and ES 3.00, float32 shaders), every mode, against the float64
reference at the same pixel centres, clear of triangle edges (by 0.1 px): within
``PROGRAM_FLOAT32`` (the issue's target 1e-4) and never a NaN or an infinity in the
framebuffer.

What a float32 shader cannot hold is the scene 1e6 and 1e7 units from the origin, per pixel
and Gouraud: the program is handed world-space float32 positions (the model matrix's
translation and the vertices rounded to float32, spaced 0.0625 at 1e6), as Cycles and EEVEE
are (the stability suite's known limit), so per pixel l = L - P and v are off by that
spacing; Gouraud lights the exact corners but Mesa rasterizes and interpolates their float32
window positions. Held under ceilings (the worst measured, with a quarter of headroom), so
that they cannot grow unnoticed. Flat lights the corners themselves: it holds them."""

import gl_offscreen

import numpy as np
import pytest

import _gl_program_replay as gl_program_replay
import gl_replay
import needs
import program_check as pc
import stability
from classic_shading.addon.lighting import gl_export, gl_import, gl_writers, glsl_program, reference
from figures import hold
from scenes import stability_cases
from tolerances import PROGRAM_FLOAT32, PROGRAM_TARGET

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)
CASES = stability_cases.all_cases()
MODES = ("pixel", "gouraud", "flat")
# (case, mode) -> the ceiling of a known limit (measured on bpy 4.2.23 and 5.3.1, llvmpipe:
# 0.12 and 0.47 per pixel, 9.2e-4 and 1.1e-3 Gouraud)
KNOWN_LIMITS = {("scene at 1e+06", "pixel"): 0.15, ("scene at 1e+07", "pixel"): 0.6,
                ("scene at 1e+06", "gouraud"): 1.2e-3, ("scene at 1e+07", "gouraud"): 1.4e-3}
MIN_PIXELS = 64  # an 8 x 8 patch of surface per case and mode, as the suite's renders


def resolution(case):
    """The suite's 32 x 32; the smooth meshes, whose triangles are a pixel or two wide
    there, at 64 x 64, or 128 x 128 where the suite already renders them larger."""
    if not case.smooth:
        return tuple(case.resolution or (32, 32))
    return (128, 128) if case.resolution else (64, 64)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_stiff_case(bpy_clean, case):
    import bpy

    scene = case.build(resolution(case))
    bpy.context.view_layer.update()
    for material in bpy.data.materials:  # flat by OpenGL's rule, the program's
        material.classic_shading.flat_rule = "PROVOKING"
    state = stability._gathered(scene, case).state  # with the case's edits, if any
    meshes = stability._meshes(scene)
    doc = gl_import.parse(gl_writers.to_json(gl_export.document(state)))
    w, h = doc["camera"]["resolution"]
    lights = [e["name"] for e in doc["lights"]]
    for mode in MODES:
        ref = reference.render(state, meshes, mode=mode.upper())
        usable = pc.clear_of_edges(ref, state, meshes)
        draws = gl_replay.scene_draws(scene, doc, mode)
        for version in pc.VERSIONS:
            program = glsl_program.program(state, version, lights=lights)
            image = gl_program_replay.replay(doc, program, draws, w, h, mode)
            assert np.isfinite(image).all(), (case.name, mode, version)
            f = pc.error(image, ref, usable)
            print(f"\n{case.name}, {mode}, GLSL {version}: {f}")
            assert f.pixels >= MIN_PIXELS, (case.name, mode, version, f.pixels)
            limit = KNOWN_LIMITS.get((case.name, mode))
            if limit is not None:  # still the limit (remove it if it passes), no worse
                assert f.worst > PROGRAM_TARGET, (case.name, mode, f.worst)
                assert f.worst <= limit, (case.name, mode, f.worst, limit)
                continue
            hold(f"program.stiff.{mode}", f.worst, PROGRAM_FLOAT32,
                 f"the stability suite's stiff cases, the program form {mode} (GLSL 1.20 "
                 "and ES 3.00) in Mesa llvmpipe against the float64 reference, off triangle "
                 f"edges: max difference, relative above 1 (target {PROGRAM_TARGET:g})")


def test_the_known_limits_are_the_far_scenes():
    assert {name for name, _ in KNOWN_LIMITS} == {c.name for c in CASES if c.world_positions}
