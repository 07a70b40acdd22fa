"""The pure core's stiff cases from tests/renders/test_stability.py that need no Blender: the sharp
lobe within its bound, a power with exponent 0 and constants beyond float32 folded. Apart from
that file (whose cases are built with bpy) so that the mutation run (scripts/mutation.py)
runs them against every mutant of the backend and the equation."""

import math

import numpy as np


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
        with np.errstate(divide="ignore"):  # theta = pi/2: log1p(-1) = -inf, exp(-inf) = 0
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
