"""EEVEE renders the per-pixel material too (one scene: its first shader compile is slow)."""

import numpy as np
import pytest

from classic_shading.addon.lighting.metrics import figures
from figures import hold
from harness import measure
from scenes import builders as scenes
from tolerances import EEVEE_LIGHTING_RMSE_TOL, EEVEE_LIGHTING_TOL, EEVEE_RMSE_TOL, EEVEE_TOL


@pytest.mark.slow
def test_eevee_matches_the_reference(bpy_clean):
    bpy = bpy_clean
    scene = scenes.three_lights_scene()
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(scene, "eevee")
    f = figures(m.image, m.reference.color, m.interior)
    print(f"\nEEVEE ({bpy.app.version_string}), interior pixels: {f}; render {m.seconds:.1f} s")
    assert np.isfinite(m.image).all()
    # the comparison covers the sphere: most of its pixels are interior (not on a silhouette)
    assert f.pixels >= 0.5 * m.reference.mask.sum() > 0, (f.pixels, int(m.reference.mask.sum()))
    hold("eevee.max", f.max_abs, EEVEE_LIGHTING_TOL, "per-pixel in EEVEE (software GL), the "
         "shiny sphere under a Sun, a Point and a Spot, 64x64, interior pixels, against the "
         "float64 reference: max abs error (half-float film; the stored normals, not EEVEE's "
         "10-bit ones)")
    hold("eevee.rmse", f.rmse, EEVEE_LIGHTING_RMSE_TOL, "the same: RMSE (a measured ceiling: "
         "about twice the 1.6e-4 measured on 4.2)")


@pytest.mark.slow
def test_eevee_shows_cut_outs_and_blends(bpy_clean):
    """Version 3 in EEVEE: the render method the extension sets (Dithered for a cut-out,
    exact for its 0 and 1; Blended for a blend) against the reference's compositing, on
    pixels off every layer's triangle edges and the texture's cut edges."""
    bpy = bpy_clean
    from fragment_checks import layers_agree, off_texel_boundaries
    from scenes import v2

    for label, options, method in (("cut-out", dict(alpha_test=("GREATER", 0.55)), "DITHERED"),
                                   ("blend", dict(blend=True), "BLENDED")):
        scene = v2.textured_scene(resolution=(96, 96), mode="PIXEL", wall=True, **options)
        bpy.ops.classic_shading.update_materials()
        mat = bpy.data.materials["Painted"]
        assert mat.surface_render_method == method and mat.use_transparent_shadow
        m = measure.measure(scene, "eevee")
        sel = m.interior & m.reference.triangle_interior() & \
            off_texel_boundaries(scene, m.reference) & layers_agree(scene, m.reference)
        through = sel & (m.reference.layers[..., 1] >= 0)
        f, t = figures(m.image, m.reference.color, sel), figures(m.image, m.reference.color,
                                                                 through)
        print(f"\nEEVEE ({bpy.app.version_string}) {label} ({method}): {f}; seen through: {t}; "
              f"render {m.seconds:.1f} s")
        assert t.pixels > 100 and f.max_abs <= EEVEE_TOL and f.rmse <= EEVEE_RMSE_TOL, (f, t)
