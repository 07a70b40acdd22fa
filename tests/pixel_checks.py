"""Per-pixel mode in Cycles against the float64 reference renderer, at pixel centres and at
Cycles' own sample point (tests/renders/test_cycles_pixel.py and the tests that check their
own scenes so: test_pruning.py, test_shared_groups.py, test_cycles_object_lights.py)."""

import numpy as np

from classic_shading.addon.lighting.metrics import figures
from figures import hold
from harness import measure

PIXEL_CENTRE_INTERIOR_TOL = 3e-4  # sub-pixel offset x gradient inside the silhouette


def sample_point_tolerance():
    """At Cycles' own sample point only arithmetic is left: float32 nodes on the stored corner
    normals (measured 3.6e-6 on 4.x). Before the tree read them it took the renderer's
    normal, which 5.3's Cycles stores compactly (16 bits: a Normal emission 3.8e-5 from the
    float64 interpolated normal, times ~n_shiny k_s I_s ~ 30 in this sphere's highlight:
    1.3e-4 measured); now the same on every version."""
    return 2e-5


def check(scene, label, claim=None):
    """Cycles against the reference; ``claim``: the id its figures are held under."""
    import bpy

    m = measure.measure(scene, "cycles")
    centre_all = figures(m.image, m.reference.color, m.covered)
    centre_in = figures(m.image, m.reference.color, m.interior)
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    both = m.covered & at_sample.mask
    sample_all = figures(m.image, at_sample.color, both)
    print(f"\n{label} (bpy {bpy.app.version_string}): pixel centres, covered: {centre_all}; "
          f"interior: {centre_in}; at Cycles' sample point: {sample_all}")
    assert np.isfinite(m.image).all()
    assert m.covered.sum() > 200
    # the figures are over most of the surface: interior pixels are the covered ones less a
    # one-pixel rim, and the sample-point set all covered pixels the offset rays also hit
    assert centre_all.pixels == m.covered.sum()
    assert centre_in.pixels >= 0.5 * m.covered.sum(), (centre_in.pixels, int(m.covered.sum()))
    assert sample_all.pixels >= 0.9 * m.covered.sum(), (sample_all.pixels, int(m.covered.sum()))
    assert abs(int(m.reference.mask.sum()) - int((m.image[..., 3] > 0.5).sum())) <= 2
    if claim is None:
        assert centre_in.max_abs <= PIXEL_CENTRE_INTERIOR_TOL
        assert sample_all.max_abs <= sample_point_tolerance()
        return m
    scene_text = "a smooth shiny sphere under a Sun, a Point and a Spot, 64x64"
    hold(f"{claim}.interior", centre_in.max_abs, PIXEL_CENTRE_INTERIOR_TOL,
         f"per-pixel, Cycles vs the float64 reference at pixel centres, interior pixels "
         f"({scene_text}): max abs error")
    hold(f"{claim}.sample_point", sample_all.max_abs, sample_point_tolerance(),
         "per-pixel, the same through Cycles' own sample point, every covered pixel: max abs "
         "error (float32 nodes on the stored corner normals)")
    return m
