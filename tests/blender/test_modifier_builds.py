"""The modifier's tree is built at most once per change of the classic settings, and the numpy
bake never runs where the modifier is current.

Counted by wrapping the functions that do the work (``shading_modifier.build_tree``, the
numpy bake's ``bake.prepare``, ``bake.plan`` and ``bake.light_points``) while the extension's
own handlers run as they do in a background render (the automatic refresh runs at once on
every depsgraph update and frame change). Moving a light or the camera and changing the
frame must build nothing, bake nothing and keep the same tree datablock with the same
nodes; the colours still follow (Blender evaluates the tree), checked against the float64
transcription of the specification (test_refused_per_object.reference_colours, TOL32).
"""

import numpy as np
import pytest

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import bake
from mesh_references import TOL32, reference_colors
from scenes import builders as scenes


@pytest.fixture
def counted(bpy_clean, monkeypatch):
    calls = {"build": 0, "prepare": 0, "plan": 0, "light_points": 0}

    def counting(name, fn):
        def wrapper(*args, **kwargs):
            calls[name] += 1
            return fn(*args, **kwargs)
        return wrapper

    monkeypatch.setattr(shading_modifier, "build_tree",
                        counting("build", shading_modifier.build_tree))
    for name in ("prepare", "plan", "light_points"):
        monkeypatch.setattr(bake, name, counting(name, getattr(bake, name)))
    return bpy_clean, calls


def colors(bpy, obj):
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    out = np.empty(len(mesh.vertices) * 4, np.float32)
    mesh.attributes[bake.GOURAUD].data.foreach_get("color", out)
    return out.reshape(-1, 4)[:, :3]


def test_moves_and_frames_build_nothing_a_setting_builds_once(counted):
    bpy, calls = counted
    scenes.coarse_sphere_scene("GOURAUD")
    for name in calls:  # (built by the refreshes of the scene's making: its first sphere is
        calls[name] = 0  # per-pixel, its modifier stores the normals)
    scene = bpy.context.scene
    point, camera = bpy.data.objects["Point"], bpy.data.objects["Camera"]
    point.location = (2.0, -2.5, 1.5)
    point.keyframe_insert("location", frame=1)
    point.location = (-2.0, -2.5, 0.5)
    point.keyframe_insert("location", frame=5)
    scene.frame_set(1)
    bpy.ops.classic_shading.update_materials()
    sphere = bpy.data.objects["Sphere"]
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    pointer, nodes = tree.as_pointer(), len(tree.nodes)
    assert calls["build"] == 1 and calls["light_points"] == 0, calls
    for name in calls:
        calls[name] = 0

    first = colors(bpy, sphere).copy()
    point.location.x += 0.7  # a light moved in a script
    bpy.context.view_layer.update()
    camera.location.x += 0.3  # the camera (local viewer: v changes)
    camera.rotation_euler[2] += 0.05
    bpy.context.view_layer.update()
    scene.frame_set(5)  # the animation moves the light again
    moved = colors(bpy, sphere)
    assert calls == {"build": 0, "prepare": 0, "plan": 0, "light_points": 0}, calls
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    assert (tree.as_pointer(), len(tree.nodes)) == (pointer, nodes)
    assert np.abs(moved - first).max() > 0.01  # the colours followed
    assert float(np.abs(moved - reference_colors(bpy, sphere)).max()) <= TOL32

    bpy.data.materials["Shiny"].classic_shading.shininess = 12.0  # a classic setting
    bpy.context.view_layer.update()
    scene.frame_set(4)  # and a frame change after it: nothing more to build
    assert calls["build"] == 1 and calls["light_points"] == 0, calls
    tree = sphere.modifiers[shading_modifier.MODIFIER].node_group
    assert tree.as_pointer() == pointer  # rebuilt in place: the same datablock
    assert float(np.abs(colors(bpy, sphere) - reference_colors(bpy, sphere)).max()) <= TOL32



def test_a_tree_that_lights_nothing_is_shared_whatever_the_material(counted):
    """A modifier whose tree lights nothing (per-pixel's normals, flat's points and normals)
    is one tree for the objects of every material of the same settings, built once; Gouraud
    objects of different materials get a tree each (their colours are its constants). The
    render stays the float64 reference's."""
    bpy, calls = counted
    from classic_shading.addon.lighting.metrics import figures
    from classic_shading.addon.refresh import live
    from harness import measure
    from pixel_checks import sample_point_tolerance

    with live.suspended():
        scenes.clear()
        scenes.add_camera(location=(7.7, -19.0, 0.0), resolution=(512, 128), lens=40.0)
        scenes.add_light("Point", "POINT", (7.0, -4.0, 2.0), specular=(0.5, 0.5, 0.5, 1.0))
        spheres = {}
        for mode, count in (("PIXEL", 3), ("FLAT", 2), ("GOURAUD", 2)):
            for i in range(count):
                mat = scenes.add_material(f"{mode}{i}", use=True, mode=mode,
                                          diffuse=(0.3 + 0.2 * i, 0.5, 0.4, 1.0))
                for j in range(2):
                    name = f"{mode}{i}.{j}"
                    spheres.setdefault(mode, []).append(scenes.add_sphere(
                        name, location=(1.1 * len(sum(spheres.values(), [])), 0.0, 0.0),
                        radius=0.5, segments=8, rings=4, material=mat))
    calls["build"] = 0
    bpy.ops.classic_shading.update_materials()
    trees = {mode: {o.modifiers[shading_modifier.MODIFIER].node_group.name for o in objs}
             for mode, objs in spheres.items()}
    assert [len(trees[m]) for m in ("PIXEL", "FLAT", "GOURAUD")] == [1, 1, 2], trees
    assert calls["build"] == 4, calls
    # Cycles against the float64 reference at its own sample point, off triangle edges (where
    # flat and Gouraud are exact), within the float32 floor of per-pixel's stored normals
    m = measure.measure(bpy.context.scene, "cycles")
    at_sample = measure.reference_of(bpy.context.scene, measure.cycles_sample_offset())
    sample = figures(m.image, at_sample.color, m.off_edges & at_sample.mask)
    print(f"\nper-pixel, flat and Gouraud spheres, modifiers shared (bpy "
          f"{bpy.app.version_string}): at Cycles' sample point, off edges: {sample}")
    assert np.isfinite(m.image).all() and sample.pixels > 300
    assert sample.max_abs <= sample_point_tolerance()


def test_a_flat_materials_vertex_alpha_turned_on_rebuilds_its_modifier(counted):
    """A flat material whose colour material gives the alpha (DIFFUSE from 'Col') stores the
    face's alpha once its alpha matters (blending on): the modifier's tree is rebuilt for it
    (its key holds whether the alpha is stored), and the attribute is there."""
    bpy, calls = counted
    from classic_shading.addon.refresh import live
    from classic_shading.addon.scene import attributes

    with live.suspended():
        scenes.clear()
        scenes.add_camera()
        scenes.add_light("Point", "POINT", (2.0, -3.0, 2.0))
        mat = scenes.add_material("Flat", use=True, mode="FLAT")
        cm = mat.classic_shading.color_material
        cm.use, cm.mode, cm.attribute = True, "DIFFUSE", "Col"
        sphere = scenes.add_sphere("Sphere", segments=8, rings=4, material=mat)
        col = sphere.data.color_attributes.new("Col", "FLOAT_COLOR", "POINT")
        for i, d in enumerate(col.data):
            d.color = (0.5, 0.4, 0.3, 0.25 + 0.5 * (i % 2))
    bpy.ops.classic_shading.update_materials()

    def stored():
        mesh = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        return attributes.FACE_ALPHA in mesh.attributes

    assert not stored()
    calls["build"] = 0
    mat.classic_shading.alpha.blend = True
    bpy.ops.classic_shading.update_materials()
    assert calls["build"] >= 1 and stored(), calls
