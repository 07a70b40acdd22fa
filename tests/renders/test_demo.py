"""The demo's accuracy (scripts/demo.py, 480x270): Cycles against the float64 reference, held
under the bounds the demo's page shows beside its figures (``demo.BOUNDS``)."""

import numpy as np

import demo
from figures import hold
from harness import measure
from scenes import builders as scenes


def test_the_demo_matches_the_reference(bpy_clean):
    bpy = bpy_clean
    scene = scenes.demo_scene((480, 270))
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    version = "4" if bpy.app.version < (5, 0, 0) else "5"
    assert np.isfinite(m.image).all()
    for key, label, f in demo.accuracy(m, m.reference, at_sample):
        print(f"\ndemo, {label}: {f}")
        assert f.pixels > 0.5 * m.covered.sum() > 10_000, (key, f.pixels)
        hold(f"demo.{key}", f.max_abs, demo.BOUNDS[key][version],
             f"the demo (480x270, three materials, Sun + Point + Spot), {label}: max abs "
             "error (a measured ceiling)")
