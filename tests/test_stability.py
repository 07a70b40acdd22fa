"""Stiff and extreme cases (scripts/_stability_cases.py) on every backend.

For every case: Cycles per-pixel (the EXR against the float64 reference at Cycles' sample
point), the float32 numpy bake (against float64, on the mesh corners, on every point the
camera sees and on the case's own points) and the JSON export (finite, re-imports, every
number the float32 rounding of the state's) are within their tolerances, and no NaN or
infinity appears anywhere. The tolerances are derived, not tuned: float32's unit roundoff
times the case's measured condition number (``stability.tolerance``, explained in
_stability_cases.py). EEVEE: two cases (slow shader compiles).
"""

import math

import numpy as np
import pytest

import stability
import _stability_cases as stability_cases

CASES = stability_cases.all_cases()

# Not made stable, stated in the report: the cone test compares cosines, as OpenGL does;
# cos(1e-4 deg) rounds to 1 in float32, so below about 0.02 degrees every float32 backend's
# cone is 3.5e-4 rad wide. Blender's smallest spot is 0.5 degrees (edge to 7e-6 rad).
KNOWN_LIMITS = {
    ("spot cutoff 0", "bake"): "float32 cos test: cone 3.5e-4 rad wide, not 0",
    ("spot cutoff 0.0001", "bake"): "float32 cos test: cone 3.5e-4 rad wide, not 1.7e-6",
}


def check(results, case):
    for r in results:
        print(f"\n{case.name} / {r.backend}: {r.cell()} ({r.points} points)")
        assert not r.failure, (case.name, r.backend, r.failure)
        assert not r.nan_inf, (case.name, r.backend)
        if r.skipped:
            continue
        assert r.points > 0, (case.name, r.backend)
        if (case.name, r.backend) in KNOWN_LIMITS:
            # still the stated limit; if this starts passing, move it out of KNOWN_LIMITS
            assert r.ratio > 1.0, (case.name, r.backend)
            continue
        assert r.ratio <= 1.0, (case.name, r.backend, r.error, r.tol)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_case_on_cycles_bake_and_export(bpy_clean, case):
    check(stability.evaluate(case, ("cycles", "bake", "export"), (32, 32)), case)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["colours 1e30", "shininess 128"])
def test_case_on_eevee(bpy_clean, name):
    case = stability_cases.by_name(name)
    check(stability.evaluate(case, ("eevee",), (32, 32)), case)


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


def test_sharp_lobe_is_the_power_within_its_bound():
    """Above shininess 128 the lobe is exp((s/2) ln(1 - y)), ln by its series to y^4: off
    the exact power by at most 67 / s^4 (float64, every angle)."""
    from classic_shading.addon.lighting import equation
    from classic_shading.addon.lighting.backend import NumpyBackend

    B = NumpyBackend(None, np.float64)
    theta = np.linspace(0.0, math.pi / 2, 200001)
    a = np.stack([np.zeros_like(theta), np.zeros_like(theta), np.ones_like(theta)], -1)
    b = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], -1)
    for s in (128.5, 1e3, 1e5, 1e7):
        lobe = equation.sharp_lobe(B, a, b, s)
        exact = np.exp(0.5 * s * np.log1p(-np.sin(theta) ** 2))  # cos^s, accurately
        assert np.abs(lobe - exact).max() <= 67.0 / s ** 4 + 1e-15, s


def test_power_of_zero_exponent_and_huge_constants_fold():
    from classic_shading.addon.lighting.backend import NumpyBackend
    from classic_shading.addon.lighting.equation import CONST_LIMIT, factors

    B = NumpyBackend(None, np.float32)
    x = np.array([0.0, 0.5, 1.0], np.float32)
    assert B.power(x, 0.0) == 1.0  # no power evaluated: never 0 ** 0
    k, I = factors((1e30, 1e30, 0.2), (1e30, 1e-30, 1.0))
    assert k == (CONST_LIMIT, 1.0, 0.2) and I == (1.0, 1.0, 1.0)
    assert factors((0.5, 0.5, 0.5), (1.0, 2.0, 3.0)) == ((0.5, 0.5, 0.5), (1.0, 2.0, 3.0))
    with np.errstate(all="raise"):
        assert np.isfinite(B.mul(x, (1e60, -1e60, 1.0))).all()


def test_drivers_pass_tiny_values_exactly(bpy_clean):
    """A light 1e-6 above a surface stays there in the tree: Blender 5.x's default driver
    F-Curve keys would evaluate it through a Bezier curve (1e-6 becomes 0)."""
    case = stability_cases.by_name("light 1e-6 above")
    case.build((8, 8))
    bpy = bpy_clean
    bpy.context.view_layer.update()
    bpy.ops.classic_shading.update_materials()
    bpy.context.view_layer.update()
    tree = bpy.data.materials["Stiff"].node_tree
    node = tree.nodes["Classic:Lamp position"]
    got = [s.default_value for s in node.inputs[:3]]
    want = list(bpy.data.objects["Lamp"].matrix_world.translation)
    assert got == want, (got, want)
    assert all(len(fc.keyframe_points) == 0 for fc in tree.animation_data.drivers)
