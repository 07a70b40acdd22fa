"""Stiff and extreme cases (scripts/scenes/stability_cases.py) on every backend.

For every case: Cycles per-pixel (the EXR against the float64 reference at Cycles' sample
point), the float32 numpy bake (against float64, on the mesh corners, on every point the
camera sees and on the case's own points) and the JSON export (finite, re-imports, every
number the float32 rounding of the state's) are within their tolerances, and no NaN or
infinity appears anywhere. The tolerances are derived, not tuned: float32's unit roundoff
times the case's measured condition number (``stability.tolerance``, explained in
scenes/stability_cases.py). EEVEE: two cases (slow shader compiles).
"""

import numpy as np
import pytest

import stability
from scenes import stability_cases

CASES = stability_cases.all_cases()

# Not made stable, stated in the report, each held under a ceiling (stability_cases.Limit:
# it may not get worse): the bake's float32 cone test below about 0.02 degrees (every point
# over tolerance within FLOAT32_CONE of the axis), the renderers' float32 world positions
# 1e6 and 1e7 from the origin (the worst error under a ceiling).
KNOWN_LIMITS = {(c.name, b): limit for c in CASES for b, limit in c.limits.items()}


def test_the_known_limits_are_the_stated_ones():
    assert sorted(KNOWN_LIMITS) == [("scene at 1e+06", "cycles"), ("scene at 1e+06", "eevee"),
                                    ("scene at 1e+07", "cycles"), ("scene at 1e+07", "eevee"),
                                    ("spot cutoff 0", "bake"), ("spot cutoff 0.0001", "bake")]
    assert stability_cases.FLOAT32_CONE == pytest.approx(6.9e-4, rel=1e-2)


# Pixels every render comparison covers at least (an 8 x 8 patch of the surface): the
# smallest scenes render at 96 x 96 for it (Case.resolution)
MIN_RENDER_POINTS = 64


def check(results, case):
    for r in results:
        print(f"\n{case.name} / {r.backend}: {r.cell()} ({r.points} points; made before "
              f"the guards: {r.made_nan} NaN, {r.made_inf} inf, {r.overflow} exact values "
              "beyond float32)")
        assert not r.failure, (case.name, r.backend, r.failure)
        assert not r.nan_inf, (case.name, r.backend)
        # counted where they are made, before a guard stores them as something finite
        assert r.made_nan == 0, (case.name, r.backend, r.made_nan)
        assert r.unexplained == 0, (case.name, r.backend, r.made_inf, r.overflow)
        if r.skipped:
            continue
        assert r.points > 0, (case.name, r.backend)
        if r.backend in ("cycles", "eevee"):  # a surface, not a lone pixel
            assert r.points >= MIN_RENDER_POINTS, (case.name, r.backend, r.points)
        if (case.name, r.backend) in KNOWN_LIMITS:
            # still the stated limit (if this starts passing, remove the limit), and no worse
            # than its ceiling
            world = r.extra.get("world_ratio")
            print(f"known limit: {r.limit}" + ("" if world is None else
                  f"; first-order effect of the renderer's world positions: x{world:.3g}"))
            assert r.ratio > 1.0, (case.name, r.backend)
            assert r.limit_ok, (case.name, r.backend, r.limit)
            continue
        assert r.ratio <= 1.0, (case.name, r.backend, r.error, r.tol)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_case_on_cycles_bake_and_export(bpy_clean, case):
    check(stability.evaluate(case, ("cycles", "bake", "export"), (32, 32)), case)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["colours 1e30", "shininess 128", "scene at 1e+06",
                                  "scene at 1e+07"])  # the far scenes: EEVEE's own ceilings
def test_case_on_eevee(bpy_clean, name):
    case = stability_cases.by_name(name)
    check(stability.evaluate(case, ("eevee",), (32, 32)), case)


def test_the_stability_page_counts_the_suites_cases():
    """The generated stability page (docs/measurements/stability.md, scripts/pages.py) was
    made from the suite's cases: each of its tables counts them (regenerate it when the
    cases change)."""
    import os
    import re

    page = open(os.path.join(os.path.dirname(__file__), "..", "..", "docs", "measurements",
                             "stability.md"), encoding="utf-8").read()
    stated = re.findall(r"^(\d+) cases, \d+ evaluations", page, re.M)
    assert stated and set(stated) == {str(len(CASES))}, (stated, len(CASES))


def test_every_case_stresses_something_and_the_list_covers_the_issue():
    names = {c.name for c in CASES}
    assert len(names) == len(CASES)
    for s in ("0", "0.001", "1", "128", "1000", "100000", "1e+07"):
        assert f"shininess {s}" in names
    for c in ("0", "0.0001", "89.9999", "90", "180"):
        assert f"spot cutoff {c}" in names
    for e in ("0", "128", "10000"):
        assert f"spot exponent {e}" in names
    assert all(c.stresses for c in CASES)
    assert sum(c.eevee for c in CASES) <= 4


def test_drivers_pass_tiny_values_exactly(bpy_clean):
    """A light 1e-6 above a surface stays there in the tree: Blender 5.x's default driver
    F-Curve keys would evaluate it through a Bezier curve (1e-6 becomes 0)."""
    case = stability_cases.by_name("light 1e-6 above")
    case.build((8, 8))
    bpy = bpy_clean
    bpy.context.view_layer.update()
    bpy.ops.classic_shading.update_materials()
    bpy.context.view_layer.update()
    tree = bpy.data.node_groups["Classic Light Lamp"]  # its live values, shared (driven once)
    node = tree.nodes["Classic:Lamp position"]
    got = [s.default_value for s in node.inputs[:3]]
    want = list(bpy.data.objects["Lamp"].matrix_world.translation)
    assert got == want, (got, want)
    assert all(len(fc.keyframe_points) == 0 for fc in tree.animation_data.drivers)


def test_the_floor_covers_the_longest_program(bpy_clean):
    """stability.FLOOR_ROUNDINGS (64) is derived from the cases' programs: at most 28 steps
    (block_backend.Recorder, as the bake records them), about 2.3 scalar roundings each on a
    path. If a case's program grows, the floor's derivation must be redone."""
    from classic_shading.addon.lighting.block_backend import Recorder
    from classic_shading.addon.lighting.equation import Surface, shade

    bpy = bpy_clean
    lengths = []
    for case in CASES:
        scene = case.build((8, 8))
        bpy.context.view_layer.update()
        state = stability._gathered(scene, case).state
        for mat in state.materials:
            rec = Recorder(state, np.float32)
            P, n, v = rec.input(), rec.input(), rec.input()
            program = rec.program(*shade(rec, state, mat, Surface(P=P, n=n, v=v)))
            lengths.append(len(program.steps))
    print(f"\nprogram steps: {min(lengths)} to {max(lengths)}")
    assert max(lengths) <= 28
    assert round(28 * 2.3) <= stability.FLOOR_ROUNDINGS


def test_a_nan_the_bake_guard_hides_fails_the_case(bpy_clean, monkeypatch):
    """With the equation's folding of 1e30 x 1e30 undone (the fault the colours-1e30 case
    was made for), the float32 bake makes inf * max(n.l, 0) = NaN on the sphere's dark side.
    Its guard stores finite colours, so only the count made shows it: the case fails."""
    from classic_shading.addon.lighting import block_backend, equation

    monkeypatch.setattr(equation, "factors", lambda k, I: (k, I))
    monkeypatch.setattr(block_backend, "limited", lambda x: x)
    case = stability_cases.by_name("colours 1e30")
    (r,) = stability.evaluate(case, ("bake",), (16, 16))
    print(f"\n{r.cell()}: made {r.made_nan} NaN, {r.made_inf} inf")
    assert not r.nan_inf  # what is stored is finite: the old check saw nothing
    assert r.made_nan > 0 and r.unexplained > 0 and not r.ok
