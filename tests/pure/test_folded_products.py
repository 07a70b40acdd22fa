"""Colour products beyond CONST_LIMIT: each folded in float64 and kept inside +-1e37
(``equation.factors``), the scene's ambient and every light's alike, in the full tree and not.

Two things follow, both asserted here without the code under test's values:

- a colour: where two products beyond the limit meet in one sum, each is first kept at
  +-1e37, so a scene ambient of -1e60 and a light's ambient of +1e40 cancel (-1e37 + 1e37)
  and leave the other terms, which tests/gl_spec.py gives for the state without those two
  ambients; the same on every path (by points, by components, a point folded to constants,
  the bake's program in float64 and float32), full or not (``shade``: "the result is the
  same"). Folding the scene's product and not the light's (or only in the full tree, as the
  equation once did) leaves -1e37 or +1e37 of the sum: black or white. The sun comes
  first, so that the two constants meet before any per-point term: a term of 0.5 added to
  -1e37 first is lost to rounding in any floating-point order (gl_spec's too);
- what a node tree multiplies at render time: the node backend makes each light's part and
  each term a group whose inputs are the (k, I) pairs the equation hands it, and multiplies
  them in float32 (1e30 x 1e30 = inf there, and inf x max(n.l, 0) = NaN where n.l = 0).
  Every pair handed to ``light_part`` and to a term's group must multiply in float32 to the
  product kept inside the limit.
"""

import numpy as np
import pytest

import core_reference as ref
from classic_shading.addon.lighting import equation, vertex_lighting as vl
from classic_shading.addon.lighting.backend import NumpyBackend
from classic_shading.addon.lighting.state import Camera, Light, LightingState, LightModel, Material

CAM = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
BIG = 1e30  # the validator's largest colour (state.MAX_COLOR): products up to 1e60
LIMIT = 1e37  # equation.CONST_LIMIT, as its comment gives it
P = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.0], [-2.0, 1.0, 0.5]])
N = np.array([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8], [0.0, 0.0, 1.0]])
FLOAT32 = 2e-5  # tests/pure/test_core_mutants.py's float32 tolerance, over colours of at most 1


def _scene(scene_ambient, sun_ambient, clamp=True):
    """A material of ambient 1e30 under a scene ambient and a sun of ambient only (k_a x each
    beyond the limit, or not), and a lamp whose diffuse term is what the colour is made of."""
    sun = Light("Sun", "DIRECTIONAL", ambient=(sun_ambient,) * 3 + (1.0,),
                diffuse=(0, 0, 0, 1), specular=(0, 0, 0, 1), direction=(0.0, 0.0, 1.0))
    lamp = Light("Lamp", "POINT", ambient=(0, 0, 0, 1), diffuse=(1, 1, 1, 1),
                 specular=(0, 0, 0, 1), position=(0.0, 0.0, 3.0))
    mat = Material("M", emission=(0, 0, 0, 1), ambient=(BIG, BIG, BIG, 1),
                   diffuse=(0.5, 0.25, 0.75, 1), specular=(0, 0, 0, 1), shininess=10.0)
    lm = LightModel(ambient=(scene_ambient,) * 3 + (1.0,), clamp=clamp)
    return LightingState([sun, lamp], [mat], lm, Camera("C", CAM, (-1, 1, -1, 1))).validate(), mat


def _paths(state, mat, full):
    """(name, colour at P) by every numpy path."""
    out = []
    for dtype in (np.float64, np.float32):
        got = equation.lit_color(NumpyBackend(state, dtype), state, mat,
                                 equation.Surface(P.astype(dtype), N.astype(dtype), None),
                                 full=full)
        out.append((f"by points {np.dtype(dtype).name}", np.broadcast_to(got, P.shape)))
    soa = equation.lit_color(NumpyBackend(state, np.float64, soa=True), state, mat,
                             equation.Surface(P.T.copy(), N.T.copy(), None), full=full)
    out.append(("by components", np.broadcast_to(np.asarray(soa).reshape(3, -1), P.T.shape).T))
    const = [equation.lit_color(NumpyBackend(state, np.float32), state, mat,
                                equation.Surface(tuple(p), tuple(q), None), full=full)
             for p, q in zip(P, N)]
    out.append(("folded to constants", np.array(const, float)))
    if not full:  # the bake (vertex_lighting) builds the plain tree's program
        for dtype in (np.float64, np.float32):
            bake = vl.light_points(state, mat, P.astype(dtype), N.astype(dtype), dtype=dtype)
            out.append((f"bake {np.dtype(dtype).name}", bake.front))
    return out


@pytest.mark.parametrize("clamp", [True, False])
@pytest.mark.parametrize("full", [False, True])
@pytest.mark.parametrize("scene_ambient, sun_ambient", [
    (-BIG, BIG),     # -1e60 and +1e60: they cancel exactly too
    (-BIG, 1e10),    # -1e60 and +1e40: kept at -1e37 and +1e37, they cancel
    (1e10, -BIG),    # +1e40 and -1e60
])
def test_ambient_products_beyond_the_limit_are_each_kept_inside_it(scene_ambient, sun_ambient,
                                                                   full, clamp):
    state, mat = _scene(scene_ambient, sun_ambient, clamp)
    plain, _ = _scene(0.0, 0.0, clamp)  # both ambients at their folded values' sum, 0
    want = np.array([ref.color(plain, mat, p, q) for p, q in zip(P, N)])
    assert want.min() > 0.1 and want.max() < 0.8  # neither black nor white: a fold shows
    for name, got in _paths(state, mat, full):
        tol = FLOAT32 if "float32" in name or "constants" in name else 1e-12
        got = np.asarray(got, float)
        assert np.isfinite(got).all() and np.allclose(got, want, rtol=0, atol=tol), \
            (name, got, want)


class Handed(NumpyBackend):
    """Records the constant (k, I) pairs the equation hands a backend's light parts and the
    scene's ambient group: the node backend's group inputs, multiplied in float32 at render
    time (a light part's own groups take the pairs it was handed)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.pairs, self.inside = [], False

    def light_part(self, fn, plan, material, separate, full, P, n, view, k_a, I_a, k_d, I_d,
                   k_s, I_s, n_shiny):
        light = plan.light
        self.pairs += [("ambient", k_a, I_a, light.ambient), ("diffuse", k_d, I_d, light.diffuse),
                       ("specular", k_s, I_s, light.specular)]
        self.inside = True
        try:
            return fn(self, plan, material, separate, full, P, n, view, k_a, I_a, k_d, I_d,
                      k_s, I_s, n_shiny)
        finally:
            self.inside = False

    def group(self, name, fn, *args):
        if name == "Classic Ambient" and not self.inside:  # the scene's
            self.pairs.append(("ambient", *args, self.state.light_model.ambient))
        return super().group(name, fn, *args)


@pytest.mark.parametrize("full", [False, True])
def test_every_pair_a_node_tree_multiplies_stays_inside_float32(full):
    """Each (k, I) the equation hands on multiplies in float32 to k I kept inside +-1e37
    (the material's and the light's colours multiplied in float64 here, then clamped),
    never an infinity."""
    sun = Light("Sun", "DIRECTIONAL", ambient=(BIG, 0.5, 1e10, 1), diffuse=(BIG, BIG, 4.0, 1),
                specular=(BIG, -BIG, 1.0, 1), direction=(0.0, 0.3, 1.0))
    lamp = Light("Lamp", "POINT", ambient=(0.2, 0.2, 0.2, 1), diffuse=(1, 1, 1, 1),
                 specular=(1, 1, 1, 1), position=(0.0, 0.0, 3.0))
    mat = Material("M", emission=(0, 0, 0, 1), ambient=(BIG, 0.5, 2.0, 1),
                   diffuse=(BIG, -BIG, 0.25, 1), specular=(BIG, BIG, BIG, 1), shininess=10.0)
    lm = LightModel(ambient=(BIG, -BIG, 1.0, 1))
    state = LightingState([sun, lamp], [mat], lm, Camera("C", CAM, (-1, 1, -1, 1))).validate()
    B = Handed(state, np.float32)
    with np.errstate(all="raise"):
        pri, _ = equation.shade(B, state, mat, equation.Surface(P.astype(np.float32),
                                                                N.astype(np.float32), None),
                                full=full)
    assert np.isfinite(pri).all()
    assert len(B.pairs) == 3 * 2 + full  # each light's three, and the full tree's scene term
    for term, k, I, source in B.pairs:
        product = [min(max(float(a) * float(b), -LIMIT), LIMIT)
                   for a, b in zip(getattr(mat, term)[:3], source[:3])]
        with np.errstate(over="ignore"):
            run = np.float32(np.asarray(k, float)) * np.float32(np.asarray(I, float))
        assert np.isfinite(run).all(), (term, k, I)
        assert np.allclose(run, product, rtol=2.0 ** -22, atol=0), (term, k, I, product)
