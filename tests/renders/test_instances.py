"""Instances lit by their own transform, as OpenGL lights each draw with its own modelview.

Each scene draws one lumpy cow twice through instances (a collection instance of the kit of
parts, Geometry Nodes' Instance on Points, linked duplicates), the second half turned round;
what each instance must render as is a real copy of the mesh at the same place. Before this,
collection and Geometry Nodes instances of a collection excluded from the view layer were
not converted at all (Blender's own material: up to 2.7 off), and with the collection in the
view layer a Gouraud instance was lit where the original stands.

Tolerances: instances against real copies, every covered pixel: the two float32 floors
(tests/tolerances.FLOAT32_FLOOR: a realized vertex is M p in float32, a copy's is p moved by
its object matrix; measured 3.5e-6); against the float64 reference through Cycles' sample
point, off triangle edges: the same floor (tests/renders/test_flat_gouraud.py).
"""

import numpy as np
import pytest

from classic_shading.addon.lighting.metrics import figures
from classic_shading.addon.modifier import instances
from classic_shading.addon.refresh import refresh_guard, update
from classic_shading.addon.scene import gather
from fresh_process import here_and_fresh
from harness import measure
from scenes import instanced
from tolerances import EEVEE_LIGHTING_TOL, FLOAT32_FLOOR, SAMPLE_TOL


def _built(kind, mode="GOURAUD", excluded=True):
    """The scene and what it draws, taken before the extension turns instances into meshes
    of their own (it refreshes at every change in background mode)."""
    with refresh_guard.suspended():
        scene = instanced.instanced_scene(kind, mode, excluded=excluded)
        drawn = instanced.drawn_meshes()
    return scene, drawn


def _converted(scene):
    warnings, refused = [], []
    done = update.update_materials(scene, warnings=warnings, refused=refused)
    assert [m.name for m in done] == ["Hide"] and warnings == [] and refused == []


def _against_copies(scene, drawn, label, engine="cycles", tol=FLOAT32_FLOOR, silhouettes=True):
    """The scene as it renders, against the float64 reference (Cycles) and against real
    copies at the instances' places (every covered pixel; ``silhouettes`` False: the
    interior, where a hit's float32 place cannot move onto a grazing normal); returns the
    render."""
    import bpy

    m = measure.measure(scene, engine)
    if engine == "cycles":
        at = measure.reference_of(scene, measure.cycles_sample_offset())
        f = figures(m.image, at.color, m.off_edges & at.mask)
        print(f"\n{label} ({bpy.app.version_string}): at Cycles' sample point {f}")
        assert f.pixels > 200 and f.max_abs <= FLOAT32_FLOOR
    instanced.real_copies(scene, drawn)
    update.update_materials(scene)
    copies = measure.render_exr(scene, engine=engine)
    covered = (m.image[..., 3] > 0) | (copies[..., 3] > 0)
    if not silhouettes:
        covered &= m.interior
    f = figures(m.image, copies, covered)
    print(f"{label} ({bpy.app.version_string}, {engine}): against real copies {f}")
    assert f.pixels > (1500 if silhouettes else 1000) and f.max_abs <= tol
    assert float(np.abs(m.image[..., 3] - copies[..., 3]).max()) == 0.0
    return m.image


@pytest.mark.parametrize("kind", ["collection", "geometry_nodes", "realized", "linked"])
def test_gouraud_instances_are_lit_where_they_are_drawn(bpy_clean, kind):
    scene, drawn = _built(kind)
    assert len(drawn) == (1 if kind == "realized" else 2)  # (realized: one mesh of both)
    _converted(scene)
    _against_copies(scene, drawn, f"Gouraud, {kind}")


def test_an_instanced_collection_in_the_view_layer_too(bpy_clean):
    """The kit's cow also drawn itself (its collection in the view layer): the cow lit where
    it stands, each instance where it is drawn (before: every instance lit as the cow)."""
    scene, drawn = _built("collection", excluded=False)
    assert len(drawn) == 3
    _converted(scene)
    _against_copies(scene, drawn, "Gouraud, collection in the view layer too")


@pytest.mark.parametrize("kind", ["collection", "particles"])
@pytest.mark.parametrize("mode", ["FLAT", "PIXEL"])
def test_flat_and_pixel_instances_need_no_helper(bpy_clean, mode, kind):
    """Flat and per-pixel light the stored object-space values through the instance's own
    transform: no helper, no realized copy. A particle system draws its object's mesh
    unevaluated where the object is outside the view layer: those values are numpy-baked
    onto the mesh (before, flat was 0.96 off there, per-pixel on the renderer's normals)."""
    scene, drawn = _built(kind, mode)
    _converted(scene)
    assert not any(instances.is_helper(o) for o in scene.objects)
    assert all(o.instance_type == "COLLECTION" for o in scene.objects if o.type == "EMPTY")
    # (per-pixel: the highlight magnifies two float32 normals' roundings, as in
    # tests/renders/test_custom_normals.py; on a silhouette a hit moved by a float32 rounding (an
    # instance's transform against a copy's applied one) lands on a grazing normal, 3e-5)
    _against_copies(scene, drawn, f"{mode.lower()}, {kind}",
                    tol=SAMPLE_TOL if mode == "PIXEL" else FLOAT32_FLOOR,
                    silhouettes=mode != "PIXEL")


def test_gouraud_particle_instances_are_named_not_lit_there(bpy_clean):
    """Geometry Nodes cannot read particles: Gouraud particle instances stay lit where their
    object stands, and the refresh says so, with the ways out."""
    scene, _ = _built("particles")
    warnings = []
    update.update_materials(scene, warnings=warnings)
    assert len(warnings) == 1 and warnings[0].startswith("Field: its particle instances of "
                                                         "Cow (Gouraud)"), warnings


def test_a_helper_follows_its_instancer_and_goes_with_its_job(bpy_clean):
    """The helper is the instancer's child: a moved instancer moves what it draws with no
    refresh; made per-pixel, the helpers go and the instancing comes back."""
    import bpy

    scene, _ = _built("collection")
    _converted(scene)
    helpers = [o for o in scene.objects if instances.is_helper(o)]
    empties = [o for o in scene.objects if o.type == "EMPTY"]
    assert len(helpers) == 2 and all(o.instance_type == "NONE" for o in empties)
    assert {h.parent.name for h in helpers} == {o.name for o in empties}
    with refresh_guard.suspended():  # no refresh: the modifier and the parent follow
        empties[1].rotation_euler.z += 0.7
        empties[1].location.x -= 0.2
        bpy.context.view_layer.update()
    m = measure.measure(scene, "cycles")
    at = measure.reference_of(scene, measure.cycles_sample_offset())
    f = figures(m.image, at.color, m.off_edges & at.mask)
    print(f"\nan instancer moved, no refresh ({bpy.app.version_string}): {f}")
    assert f.pixels > 250 and f.max_abs <= FLOAT32_FLOOR
    bpy.data.materials["Hide"].classic_shading.mode = "PIXEL"
    update.update_materials(scene)
    assert not any(instances.is_helper(o) for o in scene.objects)
    assert all(o.instance_type == "COLLECTION" and instances.SWITCHED not in o
               for o in empties)
    assert not [m for m in bpy.data.meshes if m.name.startswith(instances.PREFIX)]


@pytest.mark.parametrize("kind", ["collection", "geometry_nodes"])
def test_instances_render_the_same_without_the_extension(bpy_clean, tmp_path, kind):
    """Saved, and rendered in a fresh process with the extension absent and auto-exec off:
    the helper and the realizing modifier are Blender's own data."""
    scene, _ = _built(kind)
    _converted(scene)
    diff, here = here_and_fresh(scene, tmp_path)
    print(f"\n{kind} instances, fresh process without the extension: max difference {diff:.3g}")
    assert (here[..., 3] > 0.999).sum() > 1500 and diff <= 1e-6


@pytest.mark.slow
def test_eevee_instances_match_real_copies(bpy_clean):
    """EEVEE (one scene: its shader compiles are slow here): the two float32 colours of an
    instance and its copy may round to neighbouring half floats (tests/renders/test_eevee.py)."""
    scene, drawn = _built("collection")
    _converted(scene)
    _against_copies(scene, drawn, "Gouraud, collection", engine="eevee",
                    tol=EEVEE_LIGHTING_TOL)


def test_render_script_converts_an_instanced_kit(bpy_clean, tmp_path):
    """``render.py --mode gouraud`` on a kit of parts (the collection excluded, only
    instanced): the materials are found and converted (before: "no classic materials")."""
    import bpy

    from script_runs import run

    scene, _ = _built("collection", "PIXEL")  # classic, not converted yet
    blend = tmp_path / "kit.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    out = tmp_path / "kit.exr"
    r = run("render.py", str(blend), "--mode", "gouraud", "--resolution", "96", "64",
            "--output", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    assert "no classic materials" not in r.stderr, r.stderr[-2000:]
    image = measure.read_exr(out)
    bpy.data.materials["Hide"].classic_shading.mode = "GOURAUD"
    update.update_materials(scene)
    ref = measure.reference_of(scene)
    inner = ref.triangle_interior() & (image[..., 3] > 0.999)
    err = float(np.abs(image[..., :3] - ref.color)[inner].max())
    print(f"\nrender.py on the kit: {inner.sum()} px off triangle edges, {err:.3g} from the "
          "reference (pixel centres)")
    assert inner.sum() > 250 and err <= 1e-4  # tests/renders/test_flat_gouraud.py's TOL


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT", "PIXEL"])
def test_geometry_made_in_the_tree_is_realized_and_lit(bpy_clean, mode):
    """Instances of a cube made in the instancer's tree (Set Material there) have no object
    to store anything on: the instancer's modifier realizes them in every mode (before,
    flat's face points were missing: black; Gouraud had no colours at all)."""
    import bpy

    scene, _ = _built("primitives", mode)
    _converted(scene)
    m = measure.measure(scene, "cycles")
    at = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = (m.interior if mode == "PIXEL" else m.off_edges) & at.mask
    f = figures(m.image, at.color, sel)
    print(f"\ncubes made in the tree, {mode} ({bpy.app.version_string}): {f}")
    assert f.pixels > 250 and f.max_abs <= (SAMPLE_TOL if mode == "PIXEL" else FLOAT32_FLOOR)


def test_instanced_custom_normals_on_every_version(bpy_clean):
    """A kit holding a Gouraud mesh with custom normals (an imported OBJ's vn): on 4.5 and
    later its instances keep them through Realize Instances and are lit where they are
    drawn; on 4.2 Geometry Nodes give no corner normals and Realize drops custom normals:
    the instance stays as its object lights it (the numpy bake), and a warning says so."""
    import bpy

    from classic_shading.addon.modifier import shading_modifier
    from scenes import imported

    with refresh_guard.suspended():
        scene = imported.obj_with_normals("GOURAUD", resolution=(96, 64))
        lumpy = next(o for o in scene.objects if o.type == "MESH")
        kit = bpy.data.collections.new("Kit")
        scene.collection.children.link(kit)
        scene.collection.objects.unlink(lumpy)
        kit.objects.link(lumpy)
        bpy.context.view_layer.layer_collection.children["Kit"].exclude = True
        for i, (place, turn) in enumerate(zip(instanced.PLACES, instanced.TURNS)):
            empty = bpy.data.objects.new(f"Instance {i}", None)
            empty.instance_type, empty.instance_collection = "COLLECTION", kit
            empty.location, empty.rotation_euler = place, turn
            empty.scale = (0.8, 0.8, 0.8)
            scene.collection.objects.link(empty)
        drawn = instanced.drawn_meshes()
    warnings = []
    update.update_materials(scene, warnings=warnings)
    helpers = [o for o in scene.objects if instances.is_helper(o)]
    if shading_modifier._corner_normals():
        assert warnings == [] and len(helpers) == 2
        _against_copies(scene, drawn, "Gouraud, custom normals, collection")
    else:
        assert helpers == [] and len(warnings) == 2, warnings
        assert all("(split or custom normals) are lit where their object stands" in w
                   for w in warnings)


def test_light_linking_reaches_a_helper_through_its_instancer(bpy_clean):
    """Blender lights a collection instance when a light's receiver collection holds the
    instancer (or the instanced object: measured with Cycles' own lights, 5.3.1): the
    helper drawing it is lit so (``instance_sources.linking_names``), the other not."""
    import bpy

    scene, _ = _built("collection")
    receivers = bpy.data.collections.new("Sun receivers")
    receivers.objects.link(bpy.data.objects["Instance 1"])
    bpy.data.objects["Sun"].light_linking.receiver_collection = receivers
    _converted(scene)
    # (an object every light reaches has no entry)
    lights = {entry.name: entry.lights for entry in gather.gather(scene).state.objects}
    assert "Sun" in lights.get("Classic Shading: Instance 1", ("Sun",))
    assert "Sun" not in lights["Classic Shading: Instance 0"]
    m = measure.measure(scene, "cycles")
    at = measure.reference_of(scene, measure.cycles_sample_offset())
    f = figures(m.image, at.color, m.off_edges & at.mask)
    print(f"\nlight linking through the instancer ({bpy.app.version_string}): {f}")
    assert f.pixels > 200 and f.max_abs <= FLOAT32_FLOOR
