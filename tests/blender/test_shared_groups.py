"""Lights and the camera as node groups the materials share (issue 18, light_groups.py): the
live values are driven once per light, not once per material and light; materials of the
same needs share one group of every light's part; a change to one material rebuilds its tree
alone, a change to one light its own groups alone; the renders stay the float64
reference's, and undo restores each step."""

import math

from classic_shading.addon.refresh import live
from classic_shading.addon.refresh.update import TREE_KEY
from classic_shading.addon.trees import light_groups
from pixel_checks import check
from scenes import builders as scenes

# what each light's live values need, counted from the equation's inputs (not from the code):
# a sun its +Z axis (3 components), a point its position (3), a spot its position, its axis
# and its cone (3 + 3 + 1); the camera its position and axis (3 + 3)
DRIVEN = {"SUN": 3, "POINT": 3, "SPOT": 7}
CAMERA = 6


def shared_scene(materials=3, spheres=6):
    """Spheres in a row under a sun, a point and two spots, shiny materials (the infinite
    viewer: the camera's axis is used) and, last, a matte one (diffuse only: other needs)."""
    scenes.clear()
    scenes.add_camera(location=(0.0, -9.0, 0.0), resolution=(192, 96), lens=35.0)
    mats = []
    for i in range(materials):
        shiny = i < materials - 1
        mats.append(scenes.add_material(
            f"M{i}", use=True, diffuse=(0.5 + 0.1 * i, 0.4, 0.3 - 0.05 * i, 1.0),
            ambient=(0.1, 0.1, 0.1, 1.0), specular=(0.6, 0.6, 0.6, 1.0) if shiny else
            (0.0, 0.0, 0.0, 1.0), shininess=10.0 + 15.0 * i))
    for j in range(spheres):
        scenes.add_sphere(f"S{j}", location=(-3.75 + 1.5 * j, 0.0, 0.0), radius=0.6,
                          segments=32, rings=16, material=mats[j % materials])
    scenes.add_light("Sun", "SUN", (0, 0, 5), rotation=(math.radians(40), 0.3, 0.0),
                     diffuse=(0.4, 0.4, 0.4, 1.0), specular=(0.3, 0.3, 0.3, 1.0))
    scenes.add_light("Point", "POINT", (2.0, -3.0, 1.5), diffuse=(0.3, 0.3, 0.25, 1.0),
                     ambient=(0.05, 0.05, 0.05, 1.0), linear_attenuation=0.05)
    for k, x in enumerate((-2.0, 1.0)):
        scenes.add_light(f"Spot{k}", "SPOT", (x, -3.0, 2.0),
                         rotation=(math.radians(55), 0.0, math.radians(-20 + 30 * k)),
                         spot_size=math.radians(60), spot_exponent=4.0,
                         diffuse=(0.2, 0.3, 0.4, 1.0), specular=(0.3, 0.3, 0.5, 1.0))
    import bpy

    bpy.context.scene.classic_shading.local_viewer = False
    return bpy.context.scene


def all_drivers(bpy):
    found = []
    for idb in list(bpy.data.node_groups) + [m.node_tree for m in bpy.data.materials
                                             if m.node_tree]:
        if idb.animation_data is not None:
            found += list(idb.animation_data.drivers)
    return found


def build(bpy, **kw):
    with live.suspended():
        scene = shared_scene(**kw)
    bpy.ops.classic_shading.update_materials()
    return scene


def test_drivers_are_per_light_not_per_material_and_light(bpy_clean):
    bpy = bpy_clean
    counts = {}
    for materials in (3, 6):
        build(bpy, materials=materials, spheres=2 * materials)
        drivers = all_drivers(bpy)
        lights = [o.data.type for o in bpy.data.objects if o.type == "LIGHT"]
        assert sum(DRIVEN[t] for t in lights) + CAMERA == len(drivers), (materials, lights)
        assert not any(m.node_tree.animation_data and m.node_tree.animation_data.drivers
                       for m in bpy.data.materials if m.node_tree)  # none in the materials
        for fc in drivers:  # the built-in kind: no Python expression
            assert fc.driver.type == "SUM" and len(fc.keyframe_points) == 0
            assert all(v.type in ("TRANSFORMS", "SINGLE_PROP") for v in fc.driver.variables)
        counts[materials] = len(drivers)
    print(f"\ndrivers: 3 materials {counts[3]}, 6 materials {counts[6]} (4 lights and a "
          f"camera; one per material and light would be {4 * 3 * 5} and {4 * 6 * 5})")
    assert counts[3] == counts[6]


def sum_group(mat):
    (tree,) = [n.node_tree for n in mat.node_tree.nodes if n.bl_idname == "ShaderNodeGroup"
               and (n.node_tree.get(light_groups.OWNER_KEY) or "").startswith("lights|")]
    return tree


def test_materials_of_the_same_needs_share_the_lights_and_match_the_reference(bpy_clean):
    bpy = bpy_clean
    scene = build(bpy)
    m0, m1, matte = (bpy.data.materials[f"M{i}"] for i in range(3))
    assert sum_group(m0) == sum_group(m1) != sum_group(matte)
    # a light's part is shared too, and its live values: one group per light
    parts = [g for g in bpy.data.node_groups
             if (g.get(light_groups.OWNER_KEY) or "").startswith("light part|")]
    sources = [g for g in bpy.data.node_groups
               if (g.get(light_groups.OWNER_KEY) or "").startswith("light|")]
    assert len(sources) == 4 and len(parts) == 8  # shiny and matte parts of each light
    # a handful, whatever the number of lights: the shaded point (the stored normal and its
    # fallback) is one group every per-pixel material shares, ``Classic Surface``
    surfaces = [[n.node_tree for n in m.node_tree.nodes if n.bl_idname == "ShaderNodeGroup"
                 and n.node_tree.get(light_groups.OWNER_KEY) == "surface|per-pixel"]
                for m in (m0, m1, matte)]
    assert all(len(s) == 1 for s in surfaces) and len({s[0] for s in surfaces}) == 1
    print(f"\nnodes in a material's tree: {len(m0.node_tree.nodes)} (2 of them the user's); "
          f"in Classic Surface {len(surfaces[0][0].nodes)}")
    assert len(m0.node_tree.nodes) <= 15
    for g in parts + sources + [sum_group(m0)]:  # read as the term groups are
        items = [i for i in g.interface.items_tree if i.item_type == "SOCKET"]
        assert g.description and items and all(i.description for i in items), g.name
    check(scene, "three materials, two sharing, four lights")


def pointers(tree):
    return sorted(n.as_pointer() for n in tree.nodes)


def shared(bpy, prefix):
    return {g[light_groups.OWNER_KEY]: (g.as_pointer(), pointers(g), g[light_groups.BUILD_KEY])
            for g in bpy.data.node_groups
            if g.get(light_groups.OWNER_KEY) and g[light_groups.OWNER_KEY].startswith(prefix)}


def test_one_material_changed_rebuilds_one_tree(bpy_clean):
    bpy = bpy_clean
    scene = build(bpy)
    mats = [bpy.data.materials[f"M{i}"] for i in range(3)]
    before = {m.name: pointers(m.node_tree) for m in mats}
    groups = shared(bpy, "")
    mats[1].classic_shading.shininess = 60.0  # background mode: the refresh runs at once
    after = {m.name: pointers(m.node_tree) for m in mats}
    assert after["M1"] != before["M1"]
    assert after["M0"] == before["M0"] and after["M2"] == before["M2"]
    assert shared(bpy, "") == groups  # same needs: its lights' groups as they were
    check(scene, "one material's shininess changed")


def test_one_light_changed_touches_only_its_own_groups(bpy_clean):
    bpy = bpy_clean
    scene = build(bpy)
    mats = [bpy.data.materials[f"M{i}"] for i in range(3)]
    before = {m.name: (pointers(m.node_tree), m.node_tree[TREE_KEY]) for m in mats}
    parts = shared(bpy, "light part|")
    rest = {k: v for k, v in shared(bpy, "").items() if not k.startswith("light part|")}
    # dimmer: no material's clamp changes (a brighter light could make one's colour able to
    # leave [0, 1], and that material's tree would gain its clamp)
    bpy.data.lights["Spot1"].classic_shading.diffuse = (0.1, 0.2, 0.3, 1.0)
    assert {m.name: (pointers(m.node_tree), m.node_tree[TREE_KEY])
            for m in mats} == before  # no material tree rebuilt
    now = shared(bpy, "light part|")
    assert now.keys() == parts.keys()
    changed = sorted(k for k in parts if now[k] != parts[k])
    assert changed and all("|Spot1|" in k for k in changed), changed
    assert all(now[k][0] == parts[k][0] for k in parts)  # rebuilt in place: the same groups
    assert {k: v for k, v in shared(bpy, "").items() if not k.startswith("light part|")} \
        == rest  # the sums, the lights' live values and the camera untouched
    check(scene, "one light's colour changed")  # the materials' links to it held


def test_a_light_moved_is_followed_and_rebuilds_nothing(bpy_clean):
    bpy = bpy_clean
    scene = build(bpy)
    every = {g.name: pointers(g) for g in bpy.data.node_groups}
    mats = {m.name: pointers(m.node_tree) for m in bpy.data.materials}
    bpy.data.objects["Spot0"].location = (-1.0, -2.5, 1.0)
    bpy.data.objects["Sun"].rotation_euler = (math.radians(-30), 0.5, 0.0)
    bpy.data.objects["Camera"].location = (0.3, -9.0, 0.2)
    bpy.context.view_layer.update()
    assert {g.name: pointers(g) for g in bpy.data.node_groups} == every
    assert {m.name: pointers(m.node_tree) for m in bpy.data.materials} == mats
    check(scene, "a spot and the sun moved, the camera too")


def state_of(bpy):
    """What undo must bring back: every tree's nodes (by name), keys and the groups."""
    out = {}
    for g in bpy.data.node_groups:
        out["group:" + g.name] = (g.get(light_groups.BUILD_KEY), sorted(n.name for n in g.nodes),
                                  [tuple(s.default_value)[:3] for n in g.nodes
                                   for s in n.inputs if s.name == "I_d"])
    for m in bpy.data.materials:
        if m.node_tree:
            out["mat:" + m.name] = (m.node_tree.get(TREE_KEY),
                                    sorted(n.name for n in m.node_tree.nodes))
    for light in bpy.data.lights:
        out["light:" + light.name] = tuple(light.classic_shading.diffuse)
    return out


def test_undo_restores_each_step(bpy_clean):
    bpy = bpy_clean
    with live.suspended():
        shared_scene()
        bpy.ops.ed.undo_push(message="scene built")
    steps = [state_of(bpy)]
    bpy.ops.classic_shading.update_materials("EXEC_DEFAULT", True)
    steps.append(state_of(bpy))
    bpy.data.lights["Point"].classic_shading.diffuse = (0.9, 0.2, 0.2, 1.0)  # refreshed
    bpy.ops.ed.undo_push(message="light colour")
    steps.append(state_of(bpy))
    bpy.data.materials["M2"].classic_shading.specular = (0.5, 0.5, 0.5, 1.0)  # new needs
    bpy.ops.ed.undo_push(message="material specular")
    steps.append(state_of(bpy))
    assert all(a != b for a, b in zip(steps, steps[1:])), "a step changed nothing"
    for want in reversed(steps[1:-1]):
        bpy.ops.ed.undo()
        assert state_of(bpy) == want
    with live.suspended():  # else the refresh would make the restored materials classic again
        bpy.ops.ed.undo()
        assert state_of(bpy) == steps[0]


def light_names(tree):
    """The lights a sum group adds, in order, read from its frames' labels ('Point "P": ...')."""
    frames = [n for n in tree.nodes if n.bl_idname == "NodeFrame"]
    return [n.label.split('"')[1] for n in sorted(frames, key=lambda n: -n.location.y)]


def test_more_than_eight_lights_are_summed_eight_a_group_and_match_the_reference(bpy_clean):
    """Of more than 8 lights a material's sum is a chain of sums of at most 8 each
    (``light_groups.CHUNK``), so that no tree grows with the scene's lights; the colour so
    far, and the separate specular sum, handed on: the renders stay the reference's."""
    bpy = bpy_clean
    for control in ("SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"):
        with live.suspended():
            scene = shared_scene(materials=2, spheres=4)
            for k in range(7):  # 11 lights in all
                scenes.add_light(f"Extra{k}", "SPOT" if k % 3 == 0 else "POINT",
                                 (-3.0 + k, -2.5, 1.0 + 0.2 * k),
                                 rotation=(math.radians(60), 0.0, 0.0),
                                 diffuse=(0.08, 0.07, 0.06, 1.0),
                                 specular=(0.15, 0.15, 0.15, 1.0), linear_attenuation=0.1)
            scene.classic_shading.color_control = control
        bpy.ops.classic_shading.update_materials()
        top = sum_group(bpy.data.materials["M0"])
        chunks = [n.node_tree for n in top.nodes if n.bl_idname == "ShaderNodeGroup"]
        assert [len(light_names(c)) for c in chunks] == [8, 3], control
        everyone = sorted(o.name for o in bpy.data.objects if o.type == "LIGHT")
        assert sorted(light_names(chunks[0]) + light_names(chunks[1])) == everyone
        # the second sum takes the first's colour (and specular) in
        inputs = [i.name for i in chunks[1].interface.items_tree
                  if i.item_type == "SOCKET" and i.in_out == "INPUT"]
        assert "color" in inputs and ("specular" in inputs) == (control != "SINGLE_COLOR")
        # no tree of the file holds more than a sum of 8 lights does (a frame, a part and an
        # add a light, a second add for the separate specular; the group's input and output)
        biggest = max(len(g.nodes) for g in bpy.data.node_groups)
        assert biggest <= (4 if control != "SINGLE_COLOR" else 3) * 8 + 2, biggest
        check(scene, f"two materials, 11 lights ({control})")
