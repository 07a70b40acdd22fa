"""What a render draws through instances: the objects it reaches that way, which the view
layer may not hold (a collection excluded from it and only instanced, the usual kit of
parts), for the gathering and the refresh (``gather.py``, ``update.py``) and the helpers
that light instances (``instances.py``)."""

from __future__ import annotations

from .attributes import MODIFIER

SWITCHED = "classic_shading_instancing"  # on an instancer: its instancing, switched off by
# its helper (instances.py), which draws its collection instead
HELPER = "classic_shading_helper"  # on a helper object (instances.py): what it draws
REALIZE_KEY = "classic_shading_realize"  # on a modifier tree that realizes instances first:
REALIZED = "classic_shading_realized"  # their kind, and the materials and normals domain
REALIZED_DOMAIN = "classic_shading_realized_domain"  # it was built for (instances.Source)


def realizing_tree(obj):
    """``obj``'s Classic Shading tree if it realizes instances first, else None."""
    mod = obj.modifiers.get(MODIFIER) if hasattr(obj, "modifiers") else None
    tree = getattr(mod, "node_group", None) if mod is not None and mod.type == "NODES" \
        else None
    return tree if tree is not None and tree.get(REALIZE_KEY) is not None else None


def realized_materials(obj):
    """The materials ``obj``'s tree realized last (once realized, its instances are no
    longer the depsgraph's, and its evaluated mesh may not be re-evaluated yet)."""
    import bpy

    tree = realizing_tree(obj)
    names = list(tree.get(REALIZED, [])) if tree is not None else []
    return [bpy.data.materials[n] for n in names if n in bpy.data.materials]


def instanced_collection(obj):
    """The collection ``obj`` instances (or did, before its helper switched it off), else None."""
    if obj.instance_collection is None:
        return None
    if obj.instance_type == "COLLECTION" or (obj.instance_type == "NONE" and
                                             obj.get(SWITCHED) == "COLLECTION"):
        return obj.instance_collection
    return None


def collection_objects(collection, seen=None):
    """Every object a collection instance of ``collection`` draws: its objects, its child
    collections', and those of the collections its own instancers instance, recursively."""
    seen = set() if seen is None else seen
    if collection.name in seen:
        return []
    seen.add(collection.name)
    out = []
    for obj in collection.all_objects:
        if obj.hide_render:
            continue
        out.append(obj)
        inner = instanced_collection(obj)
        if inner is not None:
            out.extend(collection_objects(inner, seen))
    return out


def materials_of(objects):
    """The materials of ``objects`` (meshes), in the order first met, each once."""
    found = {}
    for obj in objects:
        if obj.type == "MESH":
            for slot in obj.material_slots:
                if slot.material is not None:
                    found.setdefault(slot.material.name, slot.material)
    return list(found.values())


def user_nodes(obj) -> bool:
    """Whether ``obj`` has a Geometry Nodes modifier of the user's (which may instance)."""
    return any(m.type == "NODES" and m.name != MODIFIER and m.show_render
               for m in getattr(obj, "modifiers", ()))


def gn_instanced(depsgraph, instancers):
    """{instancer name: {instanced object's original: Drawn}}: what the Geometry Nodes of
    each of ``instancers`` (names) draw as instances (one pass over the depsgraph's
    instances, made only when some object has a Geometry Nodes modifier of the user's).
    Geometry made in the instancer's own tree (a primitive on points) is listed under the
    instancer itself, with the materials it was given there."""
    out = {}
    if not instancers or depsgraph is None:
        return out
    for inst in depsgraph.object_instances:
        if not inst.is_instance or inst.parent is None:
            continue
        parent = inst.parent.original.name
        if parent in instancers:
            ob = inst.object
            drawn = out.setdefault(parent, {}).setdefault(ob.original, Drawn())
            for slot in ob.material_slots:
                if slot.material is not None:
                    drawn.materials.setdefault(slot.material.name, slot.material.original)
            if ob.type == "MESH" and ob.data is not None:
                drawn.domains.add(ob.data.normals_domain)
    return out


class Drawn:
    """What an instancer's instances of one object draw: their materials (name -> material)
    and their meshes' normals domains."""

    def __init__(self):
        self.materials, self.domains = {}, set()


def tree_materials(rendered, view_layer, depsgraph=None):
    """Materials given in the Geometry Nodes of ``rendered`` objects (Set Material), which no
    object's slots hold: those of their instances and of their evaluated meshes."""
    gn = {o.name: o for o in rendered if o.type == "MESH" and user_nodes(o)}
    if not gn:
        return []
    if depsgraph is None and view_layer is not None:
        depsgraph = view_layer.depsgraph
    if depsgraph is None:
        return []
    found = {}
    for objs in gn_instanced(depsgraph, set(gn)).values():
        for drawn in objs.values():
            found.update(drawn.materials)
    for obj in gn.values():
        for slot in obj.evaluated_get(depsgraph).material_slots:
            if slot.material is not None:
                found.setdefault(slot.material.name, slot.material.original)
    return list(found.values())


def drawn_sources(rendered, view_layer, depsgraph=None):
    """The objects a render draws only through instances, not themselves in ``view_layer``:
    collection instances' objects (recursively), particle systems' instance objects and
    collections', and what Geometry Nodes instance (from the depsgraph); ``rendered``: the
    objects the view layer renders. Helpers' collections (their instancers' instancing
    switched off) are listed too: the helpers draw them."""
    found = {}
    for obj in rendered:
        coll = instanced_collection(obj)
        if coll is not None:
            for o in collection_objects(coll):
                found.setdefault(o.name, o)
        for psys in getattr(obj, "particle_systems", ()):
            settings = psys.settings
            if settings.render_type == "OBJECT" and settings.instance_object is not None:
                found.setdefault(settings.instance_object.name, settings.instance_object)
            elif settings.render_type == "COLLECTION" and settings.instance_collection:
                for o in collection_objects(settings.instance_collection):
                    found.setdefault(o.name, o)
    gn = {o.name for o in rendered if o.type == "MESH" and user_nodes(o)}
    if gn:
        if depsgraph is None and view_layer is not None:
            depsgraph = view_layer.depsgraph
        for objs in gn_instanced(depsgraph, gn).values():
            for o in objs:
                if o.name not in gn:
                    found.setdefault(o.name, o)
    names = set(view_layer.objects.keys()) if view_layer is not None else set()
    return [found[k] for k in sorted(found) if k not in names and not found[k].hide_render]


def unevaluated(rendered, view_layer):
    """Names of the objects particle systems of ``rendered`` draw from outside
    ``view_layer`` (a collection excluded from it): Blender draws their meshes there
    unevaluated, without their modifiers (measured on 4.2.23 and 5.3.1), so what the Classic
    Shading modifier would store must be on the mesh itself (the numpy bake)."""
    names = set(view_layer.objects.keys()) if view_layer is not None else set()
    out = set()
    for obj in rendered:
        for psys in getattr(obj, "particle_systems", ()):
            settings = psys.settings
            if settings.render_type == "OBJECT" and settings.instance_object is not None:
                out.add(settings.instance_object.name)
            elif settings.render_type == "COLLECTION" and settings.instance_collection:
                out.update(o.name for o in collection_objects(settings.instance_collection))
    return out - names


def linking_names(obj):
    """The names light linking knows ``obj`` by: its own; a helper's also its instancer's and
    its collection's objects' (Blender lights a collection instance when a receiver
    collection holds the instancer or the instanced object: measured, Cycles 5.3.1)."""
    names = [obj.name]
    parent = obj.parent
    if obj.get(HELPER) is not None and parent is not None:
        names.append(parent.name)
        coll = instanced_collection(parent)
        if coll is not None:
            names += [o.name for o in collection_objects(coll)]
    return names
