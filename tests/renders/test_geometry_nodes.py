"""The Classic Shading modifier (Geometry Nodes) against the numpy bake and the float64 model.

The modifier and the numpy bake evaluate the same equation in float32, in a different order
of operations: per vertex they differ by a few float32 roundings magnified by the equation's
condition (a shininess of 40 multiplies the relative error of n.h by 40): ``TOL32`` = 1e-5
covers 40 x 4 ulps (6e-8 each) with room. Against float64, the float32 inputs (positions,
normals) add their own rounding: the same bound. Flat attributes are positions and unit
points: float32 rounding of the mean of a few vertices (2e-7 relative), ``TOL_FLAT`` = 1e-6;
facet normals: Newell's cross products of float32 edges of length h ~ 0.2 on coordinates of
size 1 lose 1/h of float32's relative precision, 6e-8 x 5 x a few terms: ``TOL_NORMAL`` 5e-6.
"""

import math

import numpy as np
import pytest

from classic_shading.addon.lighting import mesh_geometry as mg
from classic_shading.addon.lighting.metrics import figures
from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import bake, live
from classic_shading.addon.scene import gather, mesh_read
from figures import hold
from harness import measure
from mesh_references import check_against_numpy, evaluated, numpy_vertex_colors, values
from scenes import builders as scenes

TOL32 = 1e-5
TOL_FLAT = 1e-6
TOL_NORMAL = 5e-6


def gouraud_sphere(bpy, **light_model):
    scene = scenes.coarse_sphere_scene("GOURAUD")
    for key, value in light_model.items():
        setattr(scene.classic_shading, key, value)
    bpy.ops.classic_shading.update_materials()
    obj = bpy.data.objects["Sphere"]
    assert shading_modifier.ours(obj) and obj.modifiers[-1].name == shading_modifier.MODIFIER
    assert not any(n.startswith("classic_shading") for n in obj.data.attributes.keys())
    return scene, obj


@pytest.mark.parametrize("two_side,separate,local_viewer,clamp", [
    (False, False, True, True), (True, False, False, True), (False, True, True, True),
    (True, True, False, False)])
def test_modifier_matches_the_numpy_bake_per_vertex(bpy_clean, two_side, separate,
                                                      local_viewer, clamp):
    bpy = bpy_clean
    scene, obj = gouraud_sphere(
        bpy, two_side=two_side, local_viewer=local_viewer, clamp=clamp,
        color_control="SEPARATE_SPECULAR_COLOR" if separate else "SINGLE_COLOR")
    if not clamp:
        bpy.data.lights["Point"].classic_shading.diffuse = (2.5, 2.0, 1.5, 1.0)
        bpy.ops.classic_shading.update_materials()
    worst = check_against_numpy(bpy, obj, "sun + point + spot")
    for dtype, against in (("float32", "the numpy bake (float32)"),
                           ("float64", "the equation in float64")):
        hold(f"modifier.vs_{dtype}", max(e for (_, d), e in worst.items() if d == dtype), TOL32,
             f"the Classic Shading modifier's Gouraud colours per vertex against {against}: a "
             "coarse sphere, Sun + Point + Spot, two-sided, separate specular, local and "
             "infinite viewer, clamped and HDR: max abs difference")


def test_eight_attenuated_point_lights_far_from_the_origin(bpy_clean):
    """The benchmark's lighting (8 attenuated points, Blinn-Phong), the scene 1e5 away from
    the world's origin: positions are lit relative to the camera, as the bake does."""
    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD", segments=32, rings=16)
    for name in ("Sun", "Spot"):
        bpy.data.objects.remove(bpy.data.objects[name])
    for i in range(8):
        a = 2 * math.pi * i / 8
        scenes.add_light(f"P{i}", "POINT", (3 * math.cos(a), 3 * math.sin(a), 1.0 + 0.2 * i),
                         diffuse=(0.2, 0.15, 0.1, 1.0), specular=(0.2, 0.2, 0.2, 1.0),
                         linear_attenuation=0.1, quadratic_attenuation=0.05)
    bpy.data.objects.remove(bpy.data.objects["Point"])
    for obj in scene.objects:
        obj.location = tuple(c + 1e5 for c in obj.location)
    bpy.ops.classic_shading.update_materials()
    check_against_numpy(bpy, bpy.data.objects["Sphere"], "8 point lights at 1e5")


def test_follows_a_moved_light_and_camera_without_python(bpy_clean):
    bpy = bpy_clean
    scene, obj = gouraud_sphere(bpy)
    before = values(evaluated(bpy, obj), bake.GOURAUD)[1].copy()
    with live.suspended():  # no handler of the extension runs: Blender alone
        bpy.data.objects["Point"].location = (0.0, -3.0, 0.0)
        bpy.data.objects["Spot"].rotation_euler[2] += 0.3
        bpy.data.lights["Spot"].spot_size = math.radians(30)
        bpy.data.objects["Camera"].location.x += 0.5
        obj.location.z += 0.25
        bpy.context.view_layer.update()
        after = values(evaluated(bpy, obj), bake.GOURAUD)[1]
        assert np.abs(after - before).max() > 0.01
        check_against_numpy(bpy, obj, "after moving lights, camera and object")


def test_subdivision_renders_like_the_reference(bpy_clean):
    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD", resolution=(128, 128))
    obj = bpy.data.objects["Sphere"]
    sub = obj.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1
    bpy.ops.classic_shading.update_materials()
    assert [m.name for m in obj.modifiers] == ["Subdivision", shading_modifier.MODIFIER]
    mesh = evaluated(bpy, obj)
    assert len(mesh.vertices) > len(obj.data.vertices)
    check_against_numpy(bpy, obj, "subdivided")
    m = measure.measure(scene, "cycles")
    centre = figures(m.image, m.reference.color, m.off_edges)
    print(f"subdivided Gouraud, Cycles vs float64 reference off triangle edges: {centre}")
    assert np.isfinite(m.image).all() and m.off_edges.sum() > 100
    assert centre.max_abs <= 1e-4


def test_a_modifier_added_later_is_lit_and_ours_stays_last(bpy_clean):
    bpy = bpy_clean
    scene, obj = gouraud_sphere(bpy)
    obj.modifiers.new("Wave", "WAVE")  # after ours
    bpy.ops.classic_shading.update_materials()
    assert obj.modifiers[-1].name == shading_modifier.MODIFIER
    check_against_numpy(bpy, obj, "wave")


def test_shared_mesh_is_lit_per_object(bpy_clean):
    bpy = bpy_clean
    scenes.coarse_sphere_scene("GOURAUD")
    obj = bpy.data.objects["Sphere"]
    twin = bpy.data.objects.new("Twin", obj.data)
    bpy.context.scene.collection.objects.link(twin)
    twin.location = (1.5, 1.0, 0.0)
    bpy.ops.classic_shading.update_materials()
    a = values(evaluated(bpy, obj), bake.GOURAUD)[1]
    b = values(evaluated(bpy, twin), bake.GOURAUD)[1]
    assert np.abs(a - b).max() > 0.01
    for o in (obj, twin):
        check_against_numpy(bpy, o, o.name)


@pytest.mark.parametrize("rule", ["CENTER", "PROVOKING"])
def test_flat_attributes_match_the_bake_definitions(bpy_clean, rule):
    bpy = bpy_clean
    scenes.coarse_sphere_scene("FLAT", flat_rule=rule)
    obj = bpy.data.objects["Sphere"]
    sub = obj.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1
    bpy.ops.classic_shading.update_materials()
    arrays = mesh_read.read_evaluated(obj, bpy.context.evaluated_depsgraph_get())
    points, normals = mg.flat_points(arrays, rule, mg.corner_normals_by(arrays, "BLENDER"))
    mesh = evaluated(bpy, obj)
    errs = []
    for name, ref in ((bake.FACE_POINT, points), (bake.FACE_NORMAL, normals)):
        domain, got = values(mesh, name)
        assert domain == "FACE" and len(got) == len(ref) > len(obj.data.polygons)
        errs.append(float(np.abs(got - ref).max()))
    print(f"\nflat {rule}, subdivided: face point {errs[0]:.2g}, face normal {errs[1]:.2g} "
          "from mesh_geometry.flat_points (float64)")
    assert errs[0] <= TOL_FLAT and errs[1] <= TOL_NORMAL


def test_several_materials_in_several_modes_on_one_object(bpy_clean):
    """Two Gouraud materials, a flat one and a per-pixel one on one mesh: Gouraud colours per
    corner (materials differ at shared vertices), each face by its own material, 0 on the
    others, exactly as the numpy bake writes them."""
    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD")
    obj = bpy.data.objects["Sphere"]
    shiny = bpy.data.materials["Shiny"]
    matte = scenes.add_material("Matte", use=True, mode="GOURAUD", diffuse=(0.2, 0.6, 0.3, 1))
    flat = scenes.add_material("Flat", use=True, mode="FLAT", flat_rule="PROVOKING")
    pixel = scenes.add_material("Pixel", use=True, mode="PIXEL")
    for m in (matte, flat, pixel):
        obj.data.materials.append(m)
    index = np.arange(len(obj.data.polygons)) % 4
    obj.data.polygons.foreach_set("material_index", index.astype(np.int32))
    obj.data.update()
    bpy.ops.classic_shading.update_materials()
    assert shiny.classic_shading.use and shading_modifier.ours(obj)
    dg = bpy.context.evaluated_depsgraph_get()
    gathered = gather.gather(scene)
    planned = {name: data for name, _, _, data in bake.plan(obj, gathered, dg).writes}
    mesh = evaluated(bpy, obj)
    for name in (bake.GOURAUD, bake.FACE_POINT, bake.FACE_NORMAL):
        domain, got = values(mesh, name)
        ref = planned[name]
        assert domain == ("CORNER" if name == bake.GOURAUD else "FACE")
        assert got.shape == ref.shape and np.isfinite(got).all()
        err = float(np.abs(got - ref).max())
        print(f"{name}: {domain}, modifier vs numpy bake {err:.2g}")
        assert err <= TOL32
    # the per-pixel material's normals: Blender's own, on their own domain (this smooth
    # mesh's: per vertex), the numpy bake's per corner
    domain, got = values(mesh, bake.NORMAL)
    corner_vert = np.array([loop.vertex_index for loop in mesh.loops])
    sel = (index == 3)[np.repeat(np.arange(len(index)), [p.loop_total for p in mesh.polygons])]
    assert domain == "POINT"
    assert float(np.abs(got[corner_vert] - planned[bake.NORMAL])[sel].max()) <= TOL_NORMAL
    # switched to per-pixel everywhere: the modifier keeps one job, the normals alone
    for m in (shiny, matte, flat):
        m.classic_shading.mode = "PIXEL"
    bpy.ops.classic_shading.update_materials()
    assert shading_modifier.ours(obj)
    assert {a.name for a in evaluated(bpy, obj).attributes if a.name.startswith(
        "classic_shading")} == {bake.NORMAL}


def test_degenerate_meshes_give_finite_attributes(bpy_clean):
    bpy = bpy_clean
    scenes.three_lights_scene()
    mat = bpy.data.materials["Shiny"]
    for mode in ("GOURAUD", "FLAT"):
        mat.classic_shading.mode = mode
        objs = []
        for name, verts, faces in (
                ("Degenerate", [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (5, 5, 5)],
                 [(0, 1, 2), (0, 1, 3)]),
                ("Points", [(0, 0, 0), (1, 1, 1)], [])):
            mesh = bpy.data.meshes.new(f"{name} {mode}")
            mesh.from_pydata(verts, [], faces)
            mesh.materials.append(mat)
            obj = bpy.data.objects.new(f"{name} {mode}", mesh)
            bpy.context.scene.collection.objects.link(obj)
            objs.append(obj)
        bpy.ops.classic_shading.update_materials()
        for obj in objs:
            mesh = evaluated(bpy, obj)
            names = [n for n in mesh.attributes.keys() if n.startswith("classic_shading")]
            assert names or not len(mesh.vertices)
            for name in names:
                assert np.isfinite(values(mesh, name)[1]).all(), (obj.name, name)
        for obj in objs:
            bpy.data.objects.remove(obj)


def test_modifier_tree_is_built_once_per_change_of_the_classic_settings(bpy_clean):
    bpy = bpy_clean
    scene, obj = gouraud_sphere(bpy)
    tree = obj.modifiers[shading_modifier.MODIFIER].node_group
    key = tree[shading_modifier.BUILD_KEY]
    first = tree.nodes[0].name
    bpy.data.objects["Point"].location.x += 1.0
    bpy.ops.classic_shading.update_materials()
    assert tree[shading_modifier.BUILD_KEY] == key and tree.nodes[0].name == first
    assert all(not n.bl_idname.startswith("GeometryNodeScript") for n in tree.nodes)
    bpy.data.materials["Shiny"].classic_shading.shininess = 12.0
    bpy.ops.classic_shading.update_materials()
    assert tree[shading_modifier.BUILD_KEY] != key
    check_against_numpy(bpy, obj, "shininess 12")


def test_bake_operator_copies_what_the_current_modifier_lit(bpy_clean, monkeypatch):
    """bake_gouraud writes the permanent attribute onto the mesh; with the modifier current it
    copies the modifier's colours (no second lighting: the numpy lighting is made to fail),
    and they agree with the float64 model; after a light moved they follow."""
    bpy = bpy_clean
    scene, obj = gouraud_sphere(bpy, two_side=True)

    def not_again(*args, **kwargs):
        raise AssertionError("lit a second time")

    monkeypatch.setattr(bake, "light_points", not_again)
    assert bpy.ops.classic_shading.bake_gouraud(scope="ALL") == {"FINISHED"}
    ref = numpy_vertex_colors(bpy, obj, np.float64)
    for name, expected in ((bake.GOURAUD, ref.front), (bake.GOURAUD_BACK, ref.back)):
        domain, stored = values(obj.data, name)
        assert domain == "POINT" and np.array_equal(stored, values(evaluated(bpy, obj), name)[1])
        assert float(np.abs(stored[:, :3] - expected).max()) <= TOL32
    before = values(obj.data, bake.GOURAUD)[1].copy()
    bpy.data.objects["Point"].location = (0.0, -3.0, 0.0)
    assert bpy.ops.classic_shading.bake_gouraud(scope="ALL") == {"FINISHED"}
    after = values(obj.data, bake.GOURAUD)[1]
    assert np.abs(after - before).max() > 0.01
    assert float(np.abs(after[:, :3] - numpy_vertex_colors(bpy, obj, np.float64).front)
                 .max()) <= TOL32


@pytest.mark.parametrize("method", ["AVERAGE", "AREA", "ANGLE"])
def test_vertex_normal_recipes_in_the_tree(bpy_clean, method):
    """Gouraud, flat (provoking vertex) and per-pixel materials with recomputed normals on one
    subdivided, unevenly triangulated mesh: the modifier's attributes against the numpy
    bake's (bake.plan on the same evaluated mesh, float32) and the recipes' float64 normals."""
    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD", vertex_normals=method)
    obj = bpy.data.objects["Sphere"]
    flat = scenes.add_material("Flat", use=True, mode="FLAT", flat_rule="PROVOKING",
                               vertex_normals=method)
    pixel = scenes.add_material("Pixel", use=True, mode="PIXEL", vertex_normals=method)
    obj.data.materials.append(flat)
    obj.data.materials.append(pixel)
    index = (np.arange(len(obj.data.polygons)) % 3).astype(np.int32)
    obj.data.polygons.foreach_set("material_index", index)
    obj.data.update()
    tri = obj.modifiers.new("Triangulate", "TRIANGULATE")  # uneven fans: recipes differ
    tri.quad_method = "FIXED"
    bpy.ops.classic_shading.update_materials()
    assert shading_modifier.ours(obj)
    dg = bpy.context.evaluated_depsgraph_get()
    arrays = mesh_read.read_evaluated(obj, dg)
    assert len(arrays.poly.corner_vert) != len(obj.data.loops)  # the topology changed
    planned = _numpy_plan(bpy, obj, scene, arrays)
    mesh = evaluated(bpy, obj)
    for name in (bake.GOURAUD, bake.FACE_POINT, bake.FACE_NORMAL, bake.NORMAL):
        domain, got = values(mesh, name)
        ref = planned[name]
        assert got.shape == ref.shape and np.isfinite(got).all(), name
        err = float(np.abs(got - ref).max())
        print(f"{method} {name}: {domain}, modifier vs numpy {err:.2g}")
        assert err <= TOL_NORMAL, (name, err)
    exact = mg.vertex_normals(arrays.poly, method)[arrays.poly.corner_vert]
    sel = (arrays.poly_material == 2)[arrays.poly.corner_poly]
    err = float(np.abs(values(mesh, bake.NORMAL)[1][sel] - exact[sel]).max())
    print(f"{method}: corner normals vs float64 recipe {err:.2g}")
    assert err <= TOL_NORMAL


def _numpy_plan(bpy, obj, scene, arrays):
    """bake.plan's arrays for the evaluated mesh, its topology check bypassed (the base mesh
    has fewer corners): what the numpy bake would store if the mesh could hold it."""
    from classic_shading.addon.refresh import bake as bake_module

    class Same:  # the evaluated topology, as the base's
        vertices = range(len(arrays.poly.positions))
        loops = range(len(arrays.poly.corner_vert))

    real = obj.data
    dg = bpy.context.evaluated_depsgraph_get()
    gathered = gather.gather(scene)
    fake = type("O", (), {})()
    fake.name, fake.data, fake.material_slots = obj.name, Same, obj.material_slots
    fake.library, fake.type = None, "MESH"
    original = bake_module.check_bakeable
    bake_module.check_bakeable = lambda *a, **k: None
    try:
        planned = bake_module.plan(fake, gathered, dg, arrays)
    finally:
        bake_module.check_bakeable = original
    assert real is obj.data
    return {name: data for name, _, _, data in planned.writes}
