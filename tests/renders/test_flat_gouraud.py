"""Flat and Gouraud modes in Cycles against the float64 reference renderer.

The reference lights the same vertices (or face points) in float64 and interpolates the
colours barycentrically on the 3D triangle, as Blender does. Pixels on a triangle edge are
left out (a sub-pixel offset may put them on the other triangle); at Cycles' own sample point
what remains is float32 arithmetic and colour storage.
"""

import math

import numpy as np
import pytest

from classic_shading.addon.lighting.metrics import figures
from classic_shading.addon.refresh import bake
from figures import hold
from harness import measure
from scenes import builders as scenes
from tolerances import FLOAT32_FLOOR, sample_offset_allowance

TOL = 1e-4  # the target, pixels off triangle edges, pixel-centre rays


def check(scene, label, tol=TOL, claim=None, what=""):
    """Cycles against the reference; ``claim``: the id its figures are held under (a mode)."""
    import bpy

    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    centre = figures(m.image, m.reference.color, m.off_edges)
    sample = figures(m.image, at_sample.color, m.off_edges & at_sample.mask)
    # at pixel centres: the target ``tol``, and per pixel the sample offset times the
    # reference's slope plus two float32 floors (tests/tolerances.py); at Cycles' own sample
    # point only the two float32 floors (2 x 64 u = 7.6e-6) are left
    sel = m.off_edges
    d = np.abs(m.image[..., :3] - m.reference.color[..., :3])[sel]
    allow = sample_offset_allowance(m.reference.color, measure.cycles_sample_offset())[sel]
    print(f"\n{label} (bpy {bpy.app.version_string}): pixel centres, off triangle edges: "
          f"{centre} (allowed up to {allow.max():.3g}, worst difference/allowed "
          f"{(d / allow).max():.3g}); at Cycles' sample point: {sample} (allowed "
          f"{FLOAT32_FLOOR:.3g})")
    assert np.isfinite(m.image).all()
    assert centre.pixels == m.off_edges.sum() > 150 and sample.pixels > 150
    if claim is None:
        assert centre.max_abs <= tol
        assert (d <= allow).all(), (label, float((d / allow).max()))
        assert sample.max_abs <= FLOAT32_FLOOR
        return m
    scene_text = "128x128, a coarse 16x8 sphere under a Sun, a Point and a Spot"
    hold(f"{claim}.vs_reference", centre.max_abs, tol,
         f"{what}, Cycles vs the float64 reference at pixel centres, off triangle edges "
         f"({scene_text}): max abs error")
    hold(f"{claim}.vs_reference.per_pixel", (d / allow).max(), 1.0,
         f"{what}, the same per pixel against Cycles' sample offset times the slope + 2 x 64 u: "
         "worst difference / allowance")
    hold(f"{claim}.at_sample_point", sample.max_abs, FLOAT32_FLOOR,
         f"{what}, Cycles vs the reference through Cycles' own sample point (2 x 64 u of "
         "float32)")
    return m


@pytest.mark.parametrize("clamp", [True, False])
def test_gouraud_clamped_and_hdr(bpy_clean, clamp):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    scene.classic_shading.clamp = clamp
    bpy_clean.data.lights["Point"].classic_shading.diffuse = (2.5, 2.0, 1.5, 1.0)
    bpy_clean.ops.classic_shading.update_materials()
    m = check(scene, f"Gouraud, clamp={clamp}", claim="gouraud",
              what="Gouraud, clamped and HDR")
    peak = float(m.image[..., :3][m.covered].max())
    assert (peak <= 1.0 + 1e-6) if clamp else (peak > 1.2)  # interpolation rounds


@pytest.mark.parametrize("rule", ["CENTER", "PROVOKING"])
def test_flat_both_rules_one_color_per_polygon(bpy_clean, rule):
    scene = scenes.coarse_sphere_scene("FLAT", flat_rule=rule)
    bpy_clean.ops.classic_shading.update_materials()
    m = check(scene, f"flat, {rule}", claim="flat",
              what="flat, polygon centre and OpenGL's provoking vertex")
    # every polygon's pixels carry one colour: the spread inside each polygon, measured
    tri = m.reference.triangle
    mesh = bpy_clean.data.objects["Sphere"].data
    mesh.calc_loop_triangles()
    poly_of_tri = np.array([t.polygon_index for t in mesh.loop_triangles])
    spread = 0.0
    inside = m.off_edges
    polys = poly_of_tri[tri[inside]]
    colors = m.image[..., :3][inside]
    for p in np.unique(polys):
        c = colors[polys == p]
        spread = max(spread, float((c.max(0) - c.min(0)).max()))
    print(f"flat {rule}: largest colour spread inside a polygon {spread:.3g} "
          f"over {len(np.unique(polys))} polygons")
    hold("flat.spread", spread, 1e-6, "flat: the largest colour spread inside one polygon "
         "(float32 storage of one colour)")


def test_flat_rules_differ(bpy_clean):
    scene = scenes.coarse_sphere_scene("FLAT")
    centre = measure.reference_of(scene).color
    scene.objects["Sphere"].material_slots[0].material.classic_shading.flat_rule = "PROVOKING"
    provoking = measure.reference_of(scene).color
    assert np.abs(centre - provoking).max() > 0.05


def test_gouraud_follows_lights_camera_and_mesh_by_itself(bpy_clean):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    bpy_clean.ops.classic_shading.update_materials()
    check(scene, "Gouraud before")
    objs = bpy_clean.data.objects
    objs["Point"].location = (-1.5, -2.0, -1.0)
    objs["Spot"].rotation_euler = (math.radians(50), 0.0, math.radians(20))
    objs["Camera"].location = (0.4, -6.0, 0.2)
    objs["Sphere"].rotation_euler = (0.3, 0.2, 0.1)
    mesh = objs["Sphere"].data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    mesh.vertices.foreach_set("co", co * 1.1)
    mesh.update()
    bpy_clean.data.materials["Shiny"].classic_shading.diffuse = (0.2, 0.8, 0.3, 1.0)
    check(scene, "Gouraud after moving lights, camera and mesh (no operator called)")


@pytest.mark.parametrize("two_side, separate", [(True, False), (False, True), (True, True)])
def test_gouraud_two_sided_and_separate_specular(bpy_clean, two_side, separate):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    scene.classic_shading.two_side = two_side
    scene.classic_shading.color_control = \
        "SEPARATE_SPECULAR_COLOR" if separate else "SINGLE_COLOR"
    scene.classic_shading.local_viewer = False
    bpy_clean.ops.classic_shading.update_materials()
    check(scene, f"Gouraud two_side={two_side} separate={separate}")


def test_user_color_attributes_are_kept(bpy_clean):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    mesh = bpy_clean.data.objects["Sphere"].data
    mine = mesh.color_attributes.new("Paint", "FLOAT_COLOR", "POINT")
    mine.data.foreach_set("color", np.full(len(mesh.vertices) * 4, 0.25, np.float32))
    mesh.color_attributes.active_color = mine
    bpy_clean.ops.classic_shading.update_materials()
    check(scene, "Gouraud beside a user colour attribute")
    values = np.empty(len(mesh.vertices) * 4, np.float32)
    mesh.color_attributes["Paint"].data.foreach_get("color", values)
    assert np.all(values == 0.25)
    assert mesh.color_attributes.active_color.name == "Paint"
    evaluated = bpy_clean.data.objects["Sphere"].evaluated_get(
        bpy_clean.context.evaluated_depsgraph_get()).data  # lit by the modifier
    assert bake.GOURAUD in evaluated.color_attributes


def test_a_user_attribute_with_our_name_is_not_overwritten(bpy_clean):
    scenes.coarse_sphere_scene("GOURAUD")
    mesh = bpy_clean.data.objects["Sphere"].data
    mesh.attributes.new(bake.GOURAUD, "FLOAT", "POINT")
    with pytest.raises(RuntimeError, match="Sphere: attribute = 'classic_shading_gouraud'"):
        bpy_clean.ops.classic_shading.update_materials()
    assert mesh.attributes[bake.GOURAUD].data_type == "FLOAT"


@pytest.mark.parametrize("method", ["AVERAGE", "AREA", "ANGLE"])
@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD"])
def test_recomputed_vertex_normals_match_the_reference(bpy_clean, method, mode):
    scene = scenes.coarse_sphere_scene(mode, vertex_normals=method)
    # squash the sphere unevenly so that the three recipes give different normals
    mesh = bpy_clean.data.objects["Sphere"].data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co[:, 0] *= np.where(co[:, 0] > 0, 1.4, 0.8)
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.update()
    bpy_clean.ops.classic_shading.update_materials()
    m = measure.measure(scene, "cycles")
    mask = m.off_edges if mode == "GOURAUD" else m.interior
    f = figures(m.image, m.reference.color, mask)
    print(f"\n{mode} with {method} vertex normals: {f}")
    # compared over much of the sphere: measured 2750 interior pixels (per-pixel) and 999 off
    # triangle edges (Gouraud) of its 2996, so at least a half and a quarter
    share = 0.25 if mode == "GOURAUD" else 0.5
    assert f.pixels >= share * m.reference.mask.sum() > 0, (f.pixels, int(m.reference.mask.sum()))
    assert f.max_abs <= (TOL if mode == "GOURAUD" else 3e-4)


def test_render_py_mode_override(bpy_clean, tmp_path):
    import subprocess
    import sys

    scene = scenes.coarse_sphere_scene("PIXEL")
    bpy_clean.ops.classic_shading.update_materials()
    blend = tmp_path / "s.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    script = str(__import__("pathlib").Path(__file__).parents[2] / "scripts" / "render.py")
    for mode in ("FLAT", "GOURAUD"):
        out = tmp_path / f"{mode}.exr"
        r = subprocess.run([sys.executable, script, str(blend), "--mode", mode.lower(), "--output",
                            str(out)], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr[-2000:]
        img = measure.read_exr(out)
        ref = measure.reference_of(scene, mode=mode)
        # the reference needs the flat rule/normals the file has; the mode is the override
        inside = ref.triangle_interior() & (img[..., 3] > 0.999)
        err = float(np.abs(img[..., :3] - ref.color)[inside].max())
        print(f"\nrender.py --mode {mode}: {err:.3g} max over {inside.sum()} px")
        assert err <= TOL
