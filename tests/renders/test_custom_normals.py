"""Custom and split normals (an OBJ's ``vn`` through Blender's importer) in every mode.

What OpenGL draws with: the facet normal from the polygon's positions in flat at the centre
(``polygon.normal``, the reference's Newell vector), the corner normals the program sends in
per-pixel, Gouraud and flat at the provoking vertex (Blender's ``corner_normals``, custom ones
included). Before this, 5.x's modifier took the facet normal from Geometry Nodes' Normal on the
face domain, which follows custom normals there (0.73 off on this mesh's pixels), and
per-pixel took the renderer's packed shading normal (5.3: 9e-5 at Cycles' sample point here).

Tolerances: stored values against float64 are float32 roundings of unit vectors, magnified
by the cross products of short edges for facet normals (``test_geometry_nodes.TOL_NORMAL``);
renders at Cycles' own sample point are float32 arithmetic (``SAMPLE_TOL``).
"""

import numpy as np
import pytest

from classic_shading.addon.lighting import mesh_geometry as mg, reference
from classic_shading.addon.lighting.metrics import figures
from classic_shading.addon.refresh import bake, live
from classic_shading.addon.scene import mesh_read
from harness import measure
from scenes import builders as scenes, imported
from tolerances import SAMPLE_TOL, corpus_allowance

TOL_NORMAL = 5e-6  # as tests/renders/test_geometry_nodes.py derives it


def evaluated(bpy, obj):
    return obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data


def per_corner(mesh, name):
    """A FLOAT_VECTOR attribute of ``mesh`` per face corner, whatever its domain."""
    attr = mesh.attributes[name]
    out = np.empty(len(attr.data) * 3, np.float32)
    attr.data.foreach_get("vector", out)
    out = out.reshape(-1, 3).astype(np.float64)
    if attr.domain == "CORNER":
        return out
    if attr.domain == "POINT":
        return out[mesh_read._get(mesh.loops, "vertex_index", 1, np.int64)]
    assert attr.domain == "FACE", attr.domain
    total = mesh_read._get(mesh.polygons, "loop_total", 1, np.int64)
    return np.repeat(out, total, axis=0)


def _the_mesh(bpy):
    return next(o for o in bpy.context.scene.objects if o.type == "MESH")


def test_the_fixture_has_normals_of_its_own(bpy_clean):
    """The imported ``vn`` are neither the facet nor the smooth normals (else nothing here
    could tell them apart), and the mesh has triangles, quads and n-gons."""
    bpy = bpy_clean
    imported.obj_with_normals()
    obj = _the_mesh(bpy)
    mesh = obj.data
    assert mesh.has_custom_normals and mesh.normals_domain == "CORNER"
    arrays = mesh_read.read_evaluated(obj, bpy.context.evaluated_depsgraph_get())
    custom = mg.corner_normals_by(arrays, "BLENDER")
    facet = mg.face_normals(arrays.poly)[arrays.poly.corner_poly]
    smooth = mg.vertex_normals(arrays.poly, "ANGLE")[arrays.poly.corner_vert]
    assert np.abs(custom - facet).max() > 0.5 and np.abs(custom - smooth).max() > 0.5
    assert {3, 4} <= set(arrays.poly.loop_total) and arrays.poly.loop_total.max() > 4


def test_facet_normals_are_the_polygons(bpy_clean):
    """Newell's vector (the reference and the numpy bake) is ``polygon.normal`` on triangles,
    non-planar quads and convex, concave and non-planar n-gons: Blender's cross product of
    the diagonals (quads) and its Newell sum (n-gons) are the same vector, in float32."""
    bpy = bpy_clean
    verts = [(0, 0, 0), (1, 0, 0.1), (0.2, 1, 0),  # a triangle
             (2, 0, 0), (3, 0, 0.4), (3, 1, -0.3), (2, 1, 0.2),  # a non-planar quad
             (4, 0, 0), (5, 0, 0), (5.5, 0.8, 0.3), (4.5, 1.5, 0), (4.1, 0.9, -0.2),  # n-gon
             (6, 0, 0), (8, 0, 0), (8, 2, 0), (7, 0.5, 0.3), (6, 2, 0)]  # a concave one
    faces = [(0, 1, 2), (3, 4, 5, 6), (7, 8, 9, 10, 11), (12, 13, 14, 15, 16)]
    obj = scenes.add_mesh("Polygons", verts, faces, rotation=(0.4, 0.2, 0.1))
    mesh = obj.data
    blender = np.empty(len(mesh.polygons) * 3, np.float32)
    mesh.polygons.foreach_get("normal", blender)
    arrays = mesh_read.read_evaluated(obj, bpy.context.evaluated_depsgraph_get())
    newell = mg.face_normals(arrays.poly)
    err = float(np.abs(newell - blender.reshape(-1, 3)).max())
    print(f"\nNewell (float64) against polygon.normal ({bpy.app.version_string}): {err:.2g}")
    assert err <= TOL_NORMAL


@pytest.mark.parametrize("rule", ["CENTER", "PROVOKING"])
def test_flat_stores_the_facet_normal_or_the_corners(bpy_clean, rule):
    """Flat at the centre: the polygon's facet normal (5.x's modifier took the custom normals
    before: 1.9 off); at the provoking vertex: the last corner's own (custom) normal."""
    bpy = bpy_clean
    imported.obj_with_normals("FLAT", flat_rule=rule)
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    obj = _the_mesh(bpy)
    mesh = evaluated(bpy, obj)
    attr = mesh.attributes[bake.FACE_NORMAL]
    got = np.empty(len(attr.data) * 3, np.float32)
    attr.data.foreach_get("vector", got)
    arrays = mesh_read.read_evaluated(obj, bpy.context.evaluated_depsgraph_get())
    _, want = mg.flat_points(arrays, rule, mg.corner_normals_by(arrays, "BLENDER"))
    err = float(np.abs(got.reshape(-1, 3) - want).max())
    print(f"\nflat {rule} normal against the reference's ({bpy.app.version_string}): {err:.2g}")
    assert err <= TOL_NORMAL


@pytest.mark.parametrize("method", ["BLENDER", "ANGLE"])
def test_pixel_stores_the_normals_it_interpolates(bpy_clean, method):
    """Per-pixel stores the corner normals (Blender's own: the custom ones) or the recomputed
    recipe's, whose facet normals ignore the custom normals (5.x followed them before)."""
    bpy = bpy_clean
    imported.obj_with_normals("PIXEL", vertex_normals=method)
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    obj = _the_mesh(bpy)
    arrays = mesh_read.read_evaluated(obj, bpy.context.evaluated_depsgraph_get())
    want = mg.corner_normals_by(arrays, method)
    err = float(np.abs(per_corner(evaluated(bpy, obj), bake.NORMAL) - want).max())
    print(f"\nper-pixel {method} normals against the reference's ({bpy.app.version_string}): "
          f"{err:.2g}")
    assert err <= TOL_NORMAL


CASES = [("PIXEL", {}), ("FLAT", {"flat_rule": "CENTER"}), ("FLAT", {"flat_rule": "PROVOKING"}),
         ("GOURAUD", {})]


@pytest.mark.parametrize("mode, settings", CASES, ids=["pixel", "flat-centre", "flat-provoking",
                                                         "gouraud"])
def test_imported_normals_render_as_the_reference(bpy_clean, mode, settings):
    """Cycles against the float64 reference through Cycles' own sample point: per-pixel over
    every covered pixel but the silhouette, the others off triangle edges."""
    bpy = bpy_clean
    scene = imported.obj_with_normals(mode, **settings)
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = (m.interior if mode == "PIXEL" else m.off_edges) & at_sample.mask
    f = figures(m.image, at_sample.color, sel)
    print(f"\nimported vn, {mode} {settings} ({bpy.app.version_string}): at Cycles' sample "
          f"point {f}")
    assert np.isfinite(m.image).all()
    assert f.pixels >= (1000 if mode == "PIXEL" else 150)
    assert f.max_abs <= SAMPLE_TOL


def test_linked_duplicates_share_their_normals(bpy_clean):
    """Two objects of one mesh with custom normals, per-pixel: neither is refused (on 4.2 the
    numpy bake stores the normals once, object space, the same for both), each renders as
    the reference."""
    bpy = bpy_clean
    scene = imported.obj_with_normals("PIXEL")
    obj = _the_mesh(bpy)
    obj.location.x = -0.9
    twin = bpy.data.objects.new("Twin", obj.data)
    scene.collection.objects.link(twin)
    twin.location, twin.rotation_euler = (1.1, 0.5, -0.2), (-0.4, 0.8, 2.0)
    twin.scale = (0.6, 0.6, 0.6)
    warnings, refused = [], []
    from classic_shading.addon.refresh import update

    update.update_materials(scene, warnings=warnings, refused=refused)
    assert refused == [] and warnings == []
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    f = figures(m.image, at_sample.color, m.interior & at_sample.mask)
    print(f"\nlinked duplicates, per-pixel ({bpy.app.version_string}): {f}")
    assert f.pixels >= 800 and f.max_abs <= SAMPLE_TOL


def test_a_move_needs_no_rebake_of_object_space_normals(bpy_clean):
    """Where the numpy bake stores the normals (4.2: no node gives corner normals), a frame
    re-bakes them (the mesh may deform) but a move does not (they are in object space)."""
    bpy = bpy_clean
    scene = imported.obj_with_normals("PIXEL")
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    name = _the_mesh(bpy).name
    from classic_shading.addon.modifier import shading_modifier

    numpy_lit = not shading_modifier._corner_normals()
    assert live.numpy_baked(scene) == ([name] if numpy_lit else [])
    assert live.numpy_baked(scene, moves=True) == []


def test_a_curve_falls_back_to_the_renderers_normal(bpy_clean):
    """Per-pixel on an object that stores nothing (a curve) uses the renderer's normal: it
    renders as its own mesh conversion does, which stores Blender's normals (within what
    the renderer's packed normals cost: tests/renders/test_cycles_pixel.py)."""
    bpy = bpy_clean
    scene = imported.obj_with_normals("PIXEL")
    bpy.data.objects.remove(_the_mesh(bpy))
    curve = bpy.data.curves.new("Tube", "CURVE")
    curve.dimensions, curve.bevel_depth, curve.bevel_resolution = "3D", 0.5, 4
    spline = curve.splines.new("BEZIER")
    spline.bezier_points.add(1)
    for point, co in zip(spline.bezier_points, [(-1.2, 0, -0.3), (1.2, 0, 0.4)]):
        point.co = co
        point.handle_left_type = point.handle_right_type = "AUTO"
    curve.materials.append(bpy.data.materials["Imported"])
    tube = bpy.data.objects.new("Tube", curve)
    scene.collection.objects.link(tube)
    warnings = []
    from classic_shading.addon.refresh import update

    update.update_materials(scene, warnings=warnings)
    assert warnings == []
    image = measure.render_exr(scene)
    dg = bpy.context.evaluated_depsgraph_get()
    as_mesh = bpy.data.objects.new("Tube mesh", bpy.data.meshes.new_from_object(
        tube.evaluated_get(dg)))
    as_mesh.matrix_world = tube.matrix_world
    scene.collection.objects.link(as_mesh)
    tube.hide_render = True
    update.update_materials(scene)
    assert bake.NORMAL in evaluated(bpy, as_mesh).attributes
    again = measure.render_exr(scene)
    covered = (image[..., 3] > 0.999) & (again[..., 3] > 0.999)
    f = figures(image, again, covered)
    print(f"\ncurve (renderer's normal) against its mesh (stored normals) "
          f"({bpy.app.version_string}): {f}")
    assert f.pixels > 300 and float(image[..., :3][covered].mean()) > 0.05
    assert f.max_abs <= 2.5e-4  # tests/renders/test_cycles_pixel.py: 5.x's packed normals, x 2


def test_a_non_uniform_scale_interpolates_as_opengl(bpy_clean):
    """The imported mesh scaled (1, 2.5, 0.4), per-pixel: its stored normals (the modifier's
    on 4.5+, the numpy bake's on 4.2) interpolate as the unit world normals do (before:
    0.03 off on a sphere scaled so, tests/renders/test_stability.py's case).

    Held to the corpus's per-pixel allowance (``tolerances.corpus_allowance``: the ray's
    float32 precision times the colour's slope, plus the per-pixel tree's float32 ceiling),
    not ``SAMPLE_TOL``: the scale stretches the hit point's float32 error across the
    highlight, and in a long run on 5.3.1 the worst pixel measured 2.2e-5 (2.5e-6 to 5.4e-6
    alone: Cycles' hit points vary between runs by roundings)."""
    bpy = bpy_clean
    scene = imported.obj_with_normals("PIXEL")
    _the_mesh(bpy).scale = (1.0, 2.5, 0.4)
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    m = measure.measure(scene, "cycles")
    offset = measure.cycles_sample_offset()
    state, meshes = measure.traced(scene, offset)
    at_sample = reference.render(state, meshes)
    keep = m.interior & at_sample.mask
    f = figures(m.image, at_sample.color, keep)
    allow = corpus_allowance("PIXEL", at_sample.color, state.camera)
    d = np.abs(np.asarray(m.image, np.float64)[..., :3] - at_sample.color[..., :3])
    print(f"\nscaled (1, 2.5, 0.4), per-pixel ({bpy.app.version_string}): {f}; worst "
          f"difference/allowed {(d[keep] / allow[keep]).max():.3g}")
    assert f.pixels >= 500 and (d[keep] <= allow[keep]).all()
