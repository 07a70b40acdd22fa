"""The Classic Shading modifier on a farm: a subdivided, armature-deformed, shape-keyed,
animated mesh, saved, each frame rendered by Cycles in a fresh process with the extension
absent and auto-exec off, against the float64 reference of that frame's evaluated mesh
(pixels off triangle edges). Flat: the face's colour, made once in float32 and the same at
any sample point inside the triangle, within two float32 floors (tolerances.FLOAT32_FLOOR,
7.6e-6; measured 2.5e-6). Gouraud: 1e-4, the flat and Gouraud target of
tests/renders/test_flat_gouraud.py."""

import math

import numpy as np
import pytest

from classic_shading.addon.modifier import shading_modifier
from farm_frames import deformed_scene, error, run_frame
from harness import render_setup
from scenes import builders as scenes
from tolerances import FLOAT32_FLOOR

TOL = {"GOURAUD": 1e-4, "FLAT": FLOAT32_FLOOR}


@pytest.mark.slow
@pytest.mark.parametrize("mode,clamp,rule", [("GOURAUD", True, "CENTER"),
                                             ("GOURAUD", False, "CENTER"),
                                             ("FLAT", True, "CENTER"),
                                             ("FLAT", True, "PROVOKING")])
def test_deformed_animated_mesh_renders_each_frame_without_the_extension(
        bpy_clean, tmp_path, mode, clamp, rule):
    bpy = bpy_clean
    scene, obj = deformed_scene(bpy, mode, flat_rule=rule)
    scene.classic_shading.clamp = clamp
    if not clamp:
        bpy.data.lights["Point"].classic_shading.diffuse = (2.5, 2.0, 1.5, 1.0)
    bpy.ops.classic_shading.update_materials()
    assert [m.name for m in obj.modifiers] == ["Armature", "Subdivision",
                                               shading_modifier.MODIFIER]
    render_setup.configure(scene, "cycles")
    blend = tmp_path / "deformed.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    seen = []
    for frame in (1, 2, 3):
        out = tmp_path / f"f{frame}.exr"
        run_frame(blend, frame, out, extension=False, autoexec=False)
        image = __import__("harness.measure", fromlist=["x"]).read_exr(out)
        err = error(bpy, scene, image, frame, mode)
        seen.append(image)
        print(f"\n{mode} clamp={clamp} {rule if mode == 'FLAT' else ''}: subdivided, armature, "
              f"shape key, frame {frame}, fresh process, extension absent, auto-exec off: "
              f"max error {err:.3g}")
        assert np.isfinite(image).all() and err <= TOL[mode]
    assert np.abs(seen[0] - seen[2]).max() > 0.05  # the frames really differ
    if not clamp:
        assert float(seen[0][..., :3].max()) > 1.0 + 1e-3  # HDR kept
    assert math.isfinite(float(seen[1].sum()))


@pytest.mark.slow
def test_eevee_renders_the_modifiers_gouraud_colors(bpy_clean):
    """EEVEE (the viewport's engine) reads the modifier's colour attribute as Cycles does:
    a subdivided Gouraud sphere against the float64 reference, off triangle edges. EEVEE's
    film is half float (2^-11 relative: 2.4e-4 below 1); Gouraud colours need no normal,
    so the 10-bit normals of tests/renders/test_eevee.py do not enter: tolerance 1e-3."""
    from classic_shading.addon.lighting.metrics import figures
    from harness import measure

    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD", resolution=(128, 128))
    sub = bpy.data.objects["Sphere"].modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(scene, "eevee")
    f = figures(m.image, m.reference.color, m.off_edges)
    print(f"\nEEVEE ({bpy.app.version_string}), subdivided Gouraud, off triangle edges: {f}")
    assert np.isfinite(m.image).all() and m.off_edges.sum() > 100
    assert f.max_abs <= 1e-3
