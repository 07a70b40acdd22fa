"""Which lights reach which object: Blender's light linking (4.0+) read as OpenGL's
per-draw-call ``glEnable(GL_LIGHTi)``, for ``LightingState.objects``.

The rules are the depsgraph's (source/blender/depsgraph/intern/depsgraph_light_linking.cc),
which Cycles renders; tests/renders/test_light_linking.py holds them against Cycles.
"""

from __future__ import annotations

from ..lighting.state import ObjectLights
from .instance_sources import linking_names


def _linked_objects(collection):
    """(object, link state) for every object a receiver collection reaches, in the order
    Blender's depsgraph applies them (source/blender/depsgraph/intern/
    depsgraph_light_linking.cc): child collections first, each object of a child's subtree
    with that child's state, then the collection's own objects with theirs. A later entry
    for the same object wins. (``collection_children`` and ``collection_objects`` hold the
    link states, in the order of ``children`` and ``objects``.)"""
    for child, link in zip(collection.children, collection.collection_children):
        state = link.light_linking.link_state
        for obj in child.all_objects:
            yield obj, state
    for obj, link in zip(collection.objects, collection.collection_objects):
        yield obj, link.light_linking.link_state


def receivers_of(light_obj):
    """How a light's receiver collection (Blender 4.0+ light linking) decides which objects
    it lights: None (no collection: every object), else (names included, names excluded,
    whether any is included). With an INCLUDE anywhere, only the included objects receive
    the light; without one, everything but the excluded does (an empty collection: all)."""
    linking = getattr(light_obj, "light_linking", None)
    collection = getattr(linking, "receiver_collection", None) if linking else None
    if collection is None:
        return None
    states = {}
    for obj, state in _linked_objects(collection):
        states[obj.name] = state
    included = {name for name, state in states.items() if state == "INCLUDE"}
    excluded = {name for name, state in states.items() if state == "EXCLUDE"}
    return included, excluded


def reaches(receivers, object_name) -> bool:
    """Whether a light with ``receivers`` (receivers_of's answer) lights ``object_name``
    (or any of a list of names: an object known by several, ``linking_names``)."""
    if receivers is None:
        return True
    names = [object_name] if isinstance(object_name, str) else object_name
    included, excluded = receivers
    if included:
        return any(name in included for name in names)
    return not any(name in excluded for name in names)


def object_lights(objects, light_objects, material_names):
    """``state.objects``: each of ``objects`` (the rendered ones, in name order) with a
    classic material (of ``material_names``) that some of ``light_objects`` (state light
    name -> bpy object) do not reach, with the lights that do (OpenGL's per-draw-call
    glEnable(GL_LIGHTi)) and its classic materials."""
    receivers = {name: receivers_of(obj) for name, obj in light_objects.items()}
    if all(r is None for r in receivers.values()):
        return []
    entries = []
    for obj in objects:
        mats = sorted({slot.material.name for slot in getattr(obj, "material_slots", ())
                       if slot.material is not None and slot.material.name in material_names})
        if not mats:
            continue
        known = linking_names(obj)
        lit = [name for name in light_objects if reaches(receivers[name], known)]
        if len(lit) < len(light_objects):
            entries.append(ObjectLights(name=obj.name, lights=tuple(lit), materials=tuple(mats)))
    return entries
