"""NaN and infinities are counted where the bake makes them, before its guard stores them as
finite colours, and a guard that fires warns (NonFiniteWarning): never silently.

The faults are injected: a state the validator refuses (a NaN light colour), passed straight
to the pure function, and the float32 overflow the equation's constant folding prevents
(``equation.factors``, ``block_backend.limited``) let through by monkeypatching them.
"""

import re
import warnings

import numpy as np
import pytest

from classic_shading.addon.lighting import block_backend, equation, nonfinite, vertex_lighting
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.nonfinite import NonFinite, NonFiniteWarning
from classic_shading.addon.lighting.state import (
    Light,
    LightingState,
    LightModel,
    Material,
    StateError,
)

AMBIENT = 0.2 * 0.5  # material ambient x scene ambient: the colour where n.l <= 0


def _points():
    """16 points on z = 0 lit by a sun along +Z: normals tilted towards it (n.l > 0) and
    away from it (n.l < 0), and 4 with n.l exactly 0."""
    rng = np.random.default_rng(5)
    P = rng.uniform(-1, 1, (16, 3))
    P[:, 2] = 0.0
    n = np.zeros((16, 3))
    n[:6] = (0.3, 0.0, 1.0)  # facing the sun
    n[6:12] = (0.3, 0.0, -1.0)  # facing away
    n[12:] = (1.0, 0.0, 0.0)  # n.l = 0
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return P, n, 6


def _state(diffuse):
    sun = Light("Sun", "DIRECTIONAL", direction=(0.0, 0.0, 1.0), ambient=(0, 0, 0, 1),
                diffuse=diffuse, specular=(0, 0, 0, 1))
    mat = Material("Paint", emission=(0, 0, 0, 1), ambient=(0.2, 0.2, 0.2, 1),
                   diffuse=(0.5, 0.5, 0.5, 1), specular=(0, 0, 0, 1))
    return LightingState([sun], [mat], LightModel(ambient=(0.5, 0.5, 0.5, 1))), mat


def test_a_healthy_bake_makes_none_and_warns_nothing():
    state, mat = _state((1, 1, 1, 1))
    P, n, lit = _points()
    with warnings.catch_warnings():
        warnings.simplefilter("error", NonFiniteWarning)
        out = vertex_lighting.light_points(state, mat, P, n)
    assert out.nonfinite == NonFinite(0, 0)
    assert np.allclose(out.front[lit:], AMBIENT, atol=1e-7, rtol=0)  # n.l <= 0: ambient only


def test_a_nan_light_color_is_counted_and_warned_not_stored_silently():
    """A NaN colour (the validator refuses it) poisons every point, also where n.l <= 0:
    NaN * max(n.l, 0) = NaN * 0 = NaN. The guard stores 0 (black) where the colour without
    the diffuse term is the ambient 0.1: the count and the warning are all that show it."""
    nan = float("nan")
    state, mat = _state((nan, nan, nan, 1.0))
    with pytest.raises(StateError, match="Sun"):
        state.validate()
    P, n, lit = _points()
    with pytest.warns(NonFiniteWarning, match=re.escape(
            "Paint: 48 NaN, 0 infinities made, stored as 0 (NaN) or the colour's bound "
            "(infinity) by the bake")):
        out = vertex_lighting.light_points(state, mat, P, n)
    assert out.nonfinite == NonFinite(nan=3 * len(P), inf=0)
    assert np.isfinite(out.front).all()  # the guard still keeps them out of an attribute
    assert (out.front[lit:] == 0.0).all()  # stored black where the true colour is 0.1


def test_nan_where_n_l_is_not_positive_poisons_the_sum(monkeypatch):
    """Without the equation's folding of k_d I_d inside +-1e37, 1e30 x 1e30 becomes an
    infinity in float32: inf where n.l > 0 (clamped to 1, a right answer) and inf * 0 = NaN
    where n.l <= 0 -- the whole colour sum NaN, stored black where it should be the ambient
    0.1. Counted per value: 3 NaN for each of the 10 points with n.l <= 0, 3 infinities for
    each of the 6 facing the light; label names the object."""
    monkeypatch.setattr(equation, "factors", lambda k, I: (k, I))
    monkeypatch.setattr(block_backend, "limited", lambda x: x)
    state, mat = _state((1e30, 1e30, 1e30, 1.0))
    mat.diffuse = (1e30, 1e30, 1e30, 1.0)
    P, n, lit = _points()
    with np.errstate(over="ignore"), pytest.warns(NonFiniteWarning) as record:
        out = vertex_lighting.light_points(state, mat, P, n, label="Sphere / Paint")
    assert out.nonfinite == NonFinite(nan=3 * (len(P) - lit), inf=3 * lit)
    message = str(record[0].message)
    assert message.startswith("Sphere / Paint: 30 NaN, 18 infinities made"), message
    assert (out.front[lit:] == 0.0).all() and (out.front[:lit] == 1.0).all()
    # the float64 reference (no overflow) gives the ambient there: the guard hid an error
    B = NumpyBackend(state, np.float64)
    ref, _ = vertex_lighting.evaluate(B, state, mat, P, n, None, True)
    assert np.allclose(ref[lit:], AMBIENT, rtol=0, atol=1e-12) and np.allclose(ref[:lit], 1.0,
                       rtol=0, atol=1e-12)


def test_hdr_guard_counts_infinities_it_limits(monkeypatch):
    """Unclamped (HDR), an infinity is limited to 1e37 and a NaN stored as 0: both counted."""
    monkeypatch.setattr(equation, "factors", lambda k, I: (k, I))
    monkeypatch.setattr(block_backend, "limited", lambda x: x)
    state, mat = _state((1e30, 1e30, 1e30, 1.0))
    state.light_model.clamp = False
    mat.diffuse = (1e30, 1e30, 1e30, 1.0)
    P, n, lit = _points()
    with np.errstate(over="ignore"), pytest.warns(NonFiniteWarning):
        out = vertex_lighting.light_points(state, mat, P, n)
    assert out.nonfinite == NonFinite(nan=3 * (len(P) - lit), inf=3 * lit)
    assert (out.front[:lit] == np.float32(equation.CONST_LIMIT)).all()
    assert (out.front[lit:] == 0.0).all()


def test_count_is_exact_when_a_finite_sum_overflows():
    big = np.array([1e308, 1e308, -np.inf, np.nan, 1.0])
    assert nonfinite.count(big) == NonFinite(nan=1, inf=1)
    assert nonfinite.count(np.array([1e308, 1e308])) == NonFinite(0, 0)
    assert nonfinite.count(np.ones((3, 5), np.float32)) == NonFinite(0, 0)
