"""Which lights reach which object (Blender 4.0+ light linking -> ``state.objects``), held
against Cycles, which honours light linking for real lights: each light rendered alone, each
object's centre pixel says whether that light reaches it."""

import math

from classic_shading.addon.scene import gather
from harness import measure
from scenes import builders as scenes

OBJECTS = ["O1", "O2", "O3", "O4", "O5"]
RESOLUTION = (120, 24)
LIT = 1e-3  # a lit centre is ~0.1-1 in linear RGB here, an unlit one exactly 0 (no bounces)


def _scene():
    """Five diffuse planes in a row facing the camera; five point lights in front of them,
    each with a different receiver collection (object states in comments)."""
    bpy = scenes.bpy
    scenes.add_camera(location=(0.0, -10.0, 0.0), lens=25.0, resolution=RESOLUTION)
    mats = []
    for i, name in enumerate(OBJECTS):
        mat = bpy.data.materials.new(name + "Mat")  # Blender's default surface, for Cycles
        mats.append(mat)
        scenes.add_plane(name, location=(-4.0 + 2.0 * i, 0.0, 0.0), size=1.5,
                         rotation=(math.pi / 2, 0.0, 0.0), material=mat)
    objs = {o: bpy.data.objects[o] for o in OBJECTS}

    def receiver(light, links=(), children=()):
        coll = bpy.data.collections.new(light.name + " receivers")
        light.light_linking.receiver_collection = coll
        for child_name, members, state in children:
            child = bpy.data.collections.new(child_name)
            coll.children.link(child)
            for m in members:
                child.objects.link(objs[m])
            coll.collection_children[len(coll.children) - 1].light_linking.link_state = state
        for m, state in links:
            coll.objects.link(objs[m])
            coll.collection_objects[len(coll.objects) - 1].light_linking.link_state = state

    lights = {}
    for name in ("All", "Incl", "Excl", "Nested", "Empty"):
        lights[name] = scenes.add_light(name, "POINT", (0.0, -3.0, 0.0))
        lights[name].data.energy = 2000.0
        lights[name].data.shadow_soft_size = 0.0
    receiver(lights["Incl"], links=[("O1", "INCLUDE"), ("O2", "INCLUDE")])
    receiver(lights["Excl"], links=[("O1", "EXCLUDE")],
             children=[("Excl kids", ["O3", "O4"], "EXCLUDE")])
    # O4 is included through the child and excluded directly: the direct state wins
    receiver(lights["Nested"], links=[("O4", "EXCLUDE")],
             children=[("Nested kids", ["O3", "O4"], "INCLUDE")])
    receiver(lights["Empty"])
    return bpy.context.scene, lights, mats


def _lit_by_cycles(scene, lights, name):
    for other, obj in lights.items():
        obj.hide_render = other != name
    image = measure.render_exr(scene, engine="cycles", resolution=RESOLUTION, samples=1)
    h, w = image.shape[:2]
    lit = set()
    for o in OBJECTS:
        from bpy_extras.object_utils import world_to_camera_view  # after bpy

        p = world_to_camera_view(scene, scene.camera, scenes.bpy.data.objects[o].location)
        x, y = int(p.x * w), int(p.y * h)
        value = float(image[y, x, :3].max())  # EXR rows: row 0 at the bottom (measure's)
        if value > LIT:
            lit.add(o)
    for obj in lights.values():
        obj.hide_render = False
    return lit


def test_light_linking_matches_cycles(bpy_clean):
    scene, lights, mats = _scene()
    bpy_clean.context.view_layer.update()
    g = gather.gather(scene, materials=mats)
    by_gather = {name: {o for o in OBJECTS if name in
                        [light.name for light in g.state.lights_reaching(o)]}
                 for name in lights}
    want = {"All": set(OBJECTS), "Incl": {"O1", "O2"}, "Excl": {"O2", "O5"},
            "Nested": {"O3"}, "Empty": set(OBJECTS)}
    by_cycles = {name: _lit_by_cycles(scene, lights, name) for name in lights}
    print("\nlights reaching, Cycles:", by_cycles)
    assert by_cycles == want  # the scene means what its comments say
    assert by_gather == by_cycles
    listed = {entry.name: entry for entry in g.state.objects}
    assert set(listed) == set(OBJECTS)  # every object misses some light here
    assert listed["O1"].materials == ("O1Mat",)
    assert listed["O3"].lights == ("All", "Empty", "Nested")  # in the state's light order


def test_no_linking_lists_no_objects(bpy_clean):
    scenes.add_camera()
    mat = scenes.add_material("M", use=True)
    scenes.add_plane("P", material=mat)
    scenes.add_light("L", "POINT", (0.0, -3.0, 0.0))
    bpy_clean.context.view_layer.update()
    g = gather.gather(bpy_clean.context.scene)
    assert g.state.objects == []
    assert [light.name for light in g.state.lights_reaching("P")] == ["L"]


def test_the_trees_fingerprint_sees_fog_and_light_links():
    """A change of fog or of which lights reach an object must regenerate the trees."""
    from classic_shading.addon.lighting.state import Fog, LightingState, ObjectLights
    from classic_shading.addon.lighting.tree_keys import structure_key

    base = LightingState()
    fogged = LightingState(fog=Fog(density=0.5))
    linked = LightingState(objects=[ObjectLights("Cube", ())])
    keys = {structure_key(base), structure_key(fogged), structure_key(linked),
            structure_key(LightingState(fog=Fog(density=0.25)))}
    assert len(keys) == 4
