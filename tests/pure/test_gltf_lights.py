"""The KHR_lights_punctual fits (addon/lighting/gltf_lights.py) against the formulas written
out here from the two specifications, and checked for being the closest fits: the minimax
scale is beaten by no other scale, the cone angles by no other pair of a random search. The
issue's four attenuations are the table's (docs/retro.md, scripts/gltf_light_fits.py)."""

import math

import numpy as np
import pytest

from classic_shading.addon.lighting import gltf_lights as g
from classic_shading.addon.lighting.state import Light

ISSUE_ATTENUATIONS = [(1.0, 0.0, 0.0), (1.0, 0.1, 0.0), (1.0, 0.0, 0.05), (0.2, 0.5, 0.1)]
NEAR, FAR = 0.5, 10.0  # the table's distances: a room-sized scene


def spec_khr(d, scale, range_):
    """KHR_lights_punctual README, "Range Property": max(min(1 - (d/r)^4, 1), 0) / d^2."""
    out = []
    for x in d:
        window = 1.0 if range_ is None else max(min(1.0 - (x / range_) ** 4, 1.0), 0.0)
        out.append(scale * window / (x * x))
    return np.array(out)


def spec_gl(d, k0, k1, k2):
    """OpenGL 2.1, eq. 2.4: 1 / (k0 + k1 d + k2 d^2)."""
    return np.array([1.0 / (k0 + k1 * x + k2 * x * x) for x in d])


def dense(near, far):
    return np.geomspace(near, far, 20000)


@pytest.mark.parametrize("k", ISSUE_ATTENUATIONS)
def test_the_attenuation_fit_is_the_minimax_scale(k):
    fit = g.fit_attenuation(*k, NEAR, FAR)
    d = dense(NEAR, FAR)
    error = np.abs(spec_khr(d, fit.scale, fit.range) - spec_gl(d, *k))
    # the reported figure is the error on a 20x denser grid, to 1e-3 of itself
    assert np.isclose(fit.max_error, error.max(), rtol=1e-3, atol=0), (fit, error.max())
    for factor in (0.98, 0.995, 1.005, 1.02):  # any other scale does worse
        other = np.abs(spec_khr(d, fit.scale * factor, fit.range) - spec_gl(d, *k)).max()
        assert other > error.max() * (1 + 1e-6), (factor, other, error.max())


@pytest.mark.parametrize("k", ISSUE_ATTENUATIONS)
def test_the_range_is_where_opengl_fades_under_half_a_step(k):
    fit = g.fit_attenuation(*k, NEAR, FAR, peak=1.0)
    if k[1] == 0.0 and k[2] == 0.0:
        assert fit.range is None
        return
    at_range = spec_gl([fit.range], *k)[0]
    assert np.isclose(at_range, 0.5 / 255, rtol=1e-9, atol=0), at_range
    assert spec_gl([fit.range * 0.99], *k)[0] > 0.5 / 255


def test_inverse_square_itself_is_fitted_but_for_the_range():
    """OpenGL's 1/d^2 is glTF's own falloff: only the range's window costs anything, and by
    the range's choice never more than half an 8-bit step (0.5/255)."""
    fit = g.fit_attenuation(0.0, 0.0, 1.0, NEAR, FAR)
    assert np.isclose(fit.range, math.sqrt(255 / 0.5), rtol=1e-12, atol=0)
    d = dense(NEAR, fit.range)
    error = np.abs(spec_khr(d, 1.0, fit.range) - spec_gl(d, 0, 0, 1))
    assert error.max() <= 0.5 / 255 * (1 + 1e-12), error.max()  # at the range itself
    assert np.isclose(fit.scale, 1.0, rtol=1e-3, atol=0) and fit.max_error <= 0.5 / 255, fit


def spec_khr_spot(angle, inner, outer):
    """KHR_lights_punctual README, "Inner and Outer Cone Angles": the squared clamped ramp."""
    scale = 1.0 / max(0.001, math.cos(inner) - math.cos(outer))
    offset = -math.cos(outer) * scale
    return np.array([min(max(math.cos(a) * scale + offset, 0.0), 1.0) ** 2 for a in angle])


def spec_gl_spot(angle, cutoff, exponent):
    """OpenGL 2.1: max(cos, 0)^e inside the cutoff (inclusive), 0 outside."""
    return np.array([max(math.cos(a), 0.0) ** exponent if a <= math.radians(cutoff) + 1e-12
                     else 0.0 for a in angle])


SPOTS = [(22.5, 10.0), (45.0, 0.0), (30.0, 2.0), (60.0, 40.0)]


@pytest.mark.parametrize("cutoff, exponent", SPOTS)
def test_the_cone_fit_is_the_least_squares_pair(cutoff, exponent):
    fit = g.fit_spot(cutoff, exponent)
    assert 0.0 <= fit.inner < fit.outer <= math.pi / 2 + 1e-12, fit
    angles = np.radians(np.linspace(0.0, 90.0, 1801))
    weight = np.sin(angles) + 1e-6
    target = spec_gl_spot(angles, cutoff, exponent)

    def cost(inner, outer):
        return float(((spec_khr_spot(angles, inner, outer) - target) ** 2 * weight).sum())

    best = cost(fit.inner, fit.outer)
    rng = np.random.default_rng(29)
    for _ in range(200):  # random pairs, and small steps around the fit: none is better
        o = rng.uniform(0.01, math.pi / 2)
        i = rng.uniform(0.0, o)
        assert cost(i, o) >= best * (1 - 1e-9), (math.degrees(i), math.degrees(o))
    for di, do in ((0.1, 0), (-0.1, 0), (0, 0.1), (0, -0.1)):
        i, o = fit.inner + math.radians(di), min(fit.outer + math.radians(do), math.pi / 2)
        if 0 <= i < o:
            assert cost(i, o) >= best * (1 - 1e-9), (di, do)
    error = np.abs(spec_khr_spot(angles, fit.inner, fit.outer) - target)
    assert np.isclose(fit.max_error, error.max(), rtol=1e-9, atol=0)
    inside = angles <= math.radians(cutoff)
    mean = (error * weight)[inside].sum() / weight[inside].sum()
    assert np.isclose(fit.mean_error, mean, rtol=1e-9, atol=0)


def test_a_directional_light_is_exact_and_carries_pi():
    light = Light("Sun", "DIRECTIONAL", diffuse=(0.45, 0.45, 0.5, 1.0),
                  specular=(0.45, 0.45, 0.5, 1.0))
    p = g.punctual(light)
    assert p.type == "directional" and p.range is None and p.attenuation is None
    assert np.isclose(p.intensity, math.pi * 0.5, rtol=1e-15, atol=0)
    assert np.allclose(np.array(p.color) * p.intensity / math.pi, [0.45, 0.45, 0.5],
                       rtol=1e-15, atol=0)
    assert p.warnings == []  # nothing lost


def test_every_loss_is_named():
    light = Light("Lamp", "SPOT", ambient=(0.1, 0.1, 0.1, 1.0), diffuse=(0.8, 0.4, 0.2, 1.0),
                  specular=(1.0, 1.0, 1.0, 1.0), spot_cutoff=30.0, spot_exponent=5.0,
                  linear_attenuation=0.2, fixed_to="camera")
    text = "\n".join(g.punctual(light, 1.0, 5.0).warnings)
    for part in ("Lamp: GL_SPECULAR", "Lamp: GL_AMBIENT", "fixed to the camera",
                 "attenuation (1, 0.2, 0)", "off by at most", "spot cutoff 30 and exponent 5",
                 "inner", "outer"):
        assert part in text, (part, text)
    point = g.punctual(Light("Bulb", "SPOT", spot_cutoff=180.0))
    assert point.type == "point" and point.spot is None  # cutoff 180: a point light


def test_no_attenuation_at_all_stays_finite():
    """(0, 0, 0): OpenGL divides by zero; the equation's floor makes it 1e30, and so the fit
    (never an infinity or a NaN towards a file)."""
    fit = g.fit_attenuation(0.0, 0.0, 0.0, NEAR, FAR)
    assert fit.range is None and all(math.isfinite(x) for x in (fit.scale, fit.max_error))
    p = g.punctual(Light("Hot", "POINT", constant_attenuation=0.0))
    assert math.isfinite(p.intensity) and p.intensity > 0
