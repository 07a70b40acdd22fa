"""Meshes drawn through instances, each lit by its own transform (OpenGL lights every draw
with its own modelview).

Flat and per-pixel need nothing: their trees light the stored object-space points and
normals (or the world Position) through the instance's own transform. Gouraud colours are
lit where they are stored, once per mesh, with its object's transform, so an instance drawn
elsewhere needs a mesh of its own, realized:

- Geometry Nodes instances (Instance on Points of an object or a collection, not realized):
  the instancer's Classic Shading modifier starts with Realize Instances and lights the
  result as its own mesh (``source_of``: "REALIZE"). Geometry made in the instancer's tree
  (a primitive on points) is realized in every mode: it has no object to store anything on.
- A collection instance (an object instancing a collection: the kit of parts, its collection
  often excluded from the view layer): a helper mesh object, ``Classic Shading: <instancer>``,
  a child of the instancer at its place, whose modifier takes the collection as the instance
  draws it (Collection Info, original space: the collection's offset applied), realizes and
  lights it; the instancer's own instancing is switched off while its helper draws it (the
  property ``SWITCHED`` on it remembers), and restored when the helper goes.
- Linked duplicates (objects sharing one mesh): each has its own modifier, Self Object: lit
  by its own transform already.
- Particle instances: Geometry Nodes cannot read particles; a Gouraud mesh drawn by a
  particle system is lit where it stands, and a warning says so (flat and per-pixel ones
  are right).

Blender 4.2's Geometry Nodes give no corner normals, and its Realize Instances drops custom
normals: there an instanced Gouraud mesh with split or custom normals stays as its own
object lights it (a warning names it). Costs (measured in the notes): a helper's realized
copy of its collection's meshes (memory and one more evaluation per instancer).
"""

from __future__ import annotations

from ..scene.instance_sources import (
    HELPER,
    REALIZED_DOMAIN,
    SWITCHED,
    collection_objects,
    gn_instanced,
    instanced_collection,
    materials_of,
    realized_materials,
    realizing_tree,
    user_nodes,
)

PREFIX = "Classic Shading: "


def _classic(material):
    return material is not None and material.classic_shading.use


def _gouraud(material):
    return _classic(material) and material.classic_shading.mode == "GOURAUD"


def is_helper(obj) -> bool:
    return obj.get(HELPER) is not None and obj.type == "MESH"


def _domains(objects, depsgraph):
    """The normals domains of the classic meshes among ``objects``, evaluated."""
    return {o.evaluated_get(depsgraph).data.normals_domain for o in objects
            if o.type == "MESH" and any(_classic(s.material) for s in o.material_slots)}


def _domain(domains):
    """The normals domain that holds every realized mesh's normals: theirs when they all
    agree, else the corner domain; None on 4.2 where that is the corner domain (no node
    gives corner normals there, and its Realize Instances drops custom normals)."""
    from .shading_modifier import _corner_normals

    domain = next(iter(domains)) if len(domains) == 1 else "CORNER"
    if domain == "CORNER" and not _corner_normals():
        return None
    return domain


def _sources_domain(objects, depsgraph):
    return _domain(_domains(objects, depsgraph))


class Source:
    """What a modifier's tree realizes before it lights (``modifier_tree.build_tree``):
    ``kind`` "REALIZE" (the object's own instances) or "COLLECTION" (``collection``, a
    helper's); ``materials``, the instanced ones; ``normals_domain``, where their normals
    are held."""

    def __init__(self, kind, materials, normals_domain, collection=None):
        self.kind, self.materials = kind, materials
        self.normals_domain, self.collection = normals_domain, collection

    def key(self):
        return (self.kind, self.collection.name if self.collection else None,
                [m.name for m in self.materials], self.normals_domain)


def source_of(obj, depsgraph, warnings=None):
    """The Source ``obj``'s modifier realizes, or None: a helper's collection; a Geometry
    Nodes instancer's own instances, where one of their materials is lit where it is stored
    (Gouraud, flat). None too, with a warning, where 4.2 cannot light them exactly.

    Once the modifier realizes, the depsgraph shows no instances of ``obj`` any more: then
    its evaluated mesh (realized) says what it draws, and it keeps realizing while any of
    that is classic (so that the answer does not swing from one refresh to the next)."""
    if is_helper(obj):
        instancer = obj.parent
        coll = None if instancer is None else instanced_collection(instancer)
        if coll is None:
            return None
        objects = collection_objects(coll)
        domain = _sources_domain(objects, depsgraph)
        return None if domain is None else Source("COLLECTION", materials_of(objects), domain,
                                                   coll)
    if obj.type != "MESH" or not user_nodes(obj):
        return None
    evaluated = obj.evaluated_get(depsgraph).data
    tree = realizing_tree(obj)
    if tree is not None:  # its instances realized already: what its mesh draws now
        named = [obj]
        if len(evaluated.polygons):
            mats = [m for m in evaluated.materials if m is not None]
            domains = {evaluated.normals_domain}
        else:  # (not evaluated again yet: as last built)
            mats, domains = realized_materials(obj), {tree.get(REALIZED_DOMAIN, "CORNER")}
    else:
        drawn = gn_instanced(depsgraph, {obj.name}).get(obj.name, {})
        # an object's instances need a mesh of their own for Gouraud (lit where it is
        # stored); geometry made in the tree has no object to store anything on at all
        if not any(_gouraud(m) or (o.name == obj.name and _classic(m))
                   for o, d in drawn.items() for m in d.materials.values()):
            return None
        named = sorted(drawn, key=lambda o: o.name)
        mats = materials_of([obj])
        domains = {evaluated.normals_domain} if len(evaluated.polygons) else set()
        for d in drawn.values():
            mats += [m for m in d.materials.values() if m.name not in {x.name for x in mats}]
            domains |= d.domains
    if not any(_classic(m) for m in mats):
        return None
    domain = _domain(domains)
    if domain is None:
        _warn(warnings, obj, named)
        return None
    return Source("REALIZE", mats, domain)


def _warn(warnings, instancer, objects):
    if warnings is None:
        return
    names = ", ".join(sorted(o.name for o in objects if o.type == "MESH"))
    warnings.append(f"{instancer.name}: its instances of {names} (split or custom normals) are "
                    "lit where their object stands: Blender 4.2's Geometry Nodes give no "
                    "corner normals (4.5 and later light each instance where it is drawn)")


def _particle_warnings(emitter, warnings):
    """Particle instances of a Gouraud mesh cannot be lit where they are drawn: Geometry
    Nodes cannot read particles, and nothing else native runs per instance. Said, with the
    ways out."""
    if warnings is None:
        return
    for psys in getattr(emitter, "particle_systems", ()):
        settings = psys.settings
        objects = [settings.instance_object] if settings.render_type == "OBJECT" and \
            settings.instance_object is not None else collection_objects(
                settings.instance_collection) if settings.render_type == "COLLECTION" and \
            settings.instance_collection is not None else []
        gouraud = sorted(o.name for o in objects if o.type == "MESH" and any(
            _gouraud(s.material) for s in o.material_slots))
        if gouraud:
            warnings.append(
                f"{emitter.name}: its particle instances of {', '.join(gouraud)} (Gouraud) "
                "are lit where that object stands: Geometry Nodes cannot read particles. "
                "Instance with Geometry Nodes (Instance on Points) or make them real "
                "(Object > Apply > Make Instances Real); flat and per-pixel light every "
                "instance where it is drawn")


# --- helpers for collection instances ---------------------------------------------------

def helper_of(instancer):
    """The helper object drawing ``instancer``'s collection, or None."""
    for child in instancer.children:
        if is_helper(child):
            return child
    return None


class HelperPlan:
    """Make or update the helper of one collection instancer (nothing changed before
    ``write``): a mesh object of no geometry of its own, the collection's materials in its
    slots, a child of the instancer at its place; the instancer's instancing switched off."""

    def __init__(self, instancer, materials):
        self.instancer, self.materials = instancer, materials

    def write(self):
        import bpy

        instancer = self.instancer
        helper = helper_of(instancer)
        if helper is None:
            mesh = bpy.data.meshes.new(PREFIX + instancer.name)
            helper = bpy.data.objects.new(PREFIX + instancer.name, mesh)
            for coll in instancer.users_collection:
                coll.objects.link(helper)
            helper[HELPER] = "COLLECTION"
            helper.parent = instancer
            helper.lock_location = helper.lock_rotation = helper.lock_scale = (True,) * 3
        helper.matrix_parent_inverse.identity()
        helper.matrix_basis.identity()
        mesh = helper.data
        if [m.name for m in mesh.materials] != [m.name for m in self.materials]:
            mesh.materials.clear()
            for m in self.materials:
                mesh.materials.append(m)
        if instancer.instance_type == "COLLECTION":
            instancer[SWITCHED] = "COLLECTION"
            instancer.instance_type = "NONE"
        return helper


class RestorePlan:
    """The helper has no job left (no Gouraud mesh in the collection, classic switched off,
    the instancer gone or instancing something else): remove it, restore the instancing."""

    def __init__(self, helper, instancer):
        self.helper, self.instancer = helper, instancer

    def write(self):
        restore(self.helper, self.instancer)


def restore(helper, instancer):
    import bpy

    from . import shading_modifier

    if instancer is not None and instancer.get(SWITCHED) is not None:
        if instancer.instance_type == "NONE" and instancer.instance_collection is not None:
            instancer.instance_type = instancer[SWITCHED]
        del instancer[SWITCHED]
    if helper is not None:
        shading_modifier.remove(helper)
        mesh = helper.data
        bpy.data.objects.remove(helper)
        if mesh is not None and mesh.users == 0:
            bpy.data.meshes.remove(mesh)


def plan_helpers(scene, view_layer, depsgraph, warnings=None):
    """The helpers ``scene`` needs now: a HelperPlan for each collection instancer whose
    collection draws a Gouraud mesh (where the helper is missing or out of date), a
    RestorePlan for each helper with no job left. Nothing is changed here."""
    from ..scene.gather import render_test

    renders = render_test(view_layer)
    plans = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if is_helper(obj):
            instancer = obj.parent
            if instancer is None or instanced_collection(instancer) is None or \
                    not renders(instancer):
                plans.append(RestorePlan(obj, instancer))
            continue
        if renders(obj):
            _particle_warnings(obj, warnings)
        coll = instanced_collection(obj)
        if coll is None or not renders(obj):
            continue
        objects = collection_objects(coll)
        mats = materials_of(objects)
        helper = helper_of(obj)
        needed = any(_gouraud(m) for m in mats)
        if needed and _sources_domain(objects, depsgraph) is None:
            _warn(warnings, obj, objects)
            needed = False
        if not needed:
            if helper is not None or obj.get(SWITCHED) is not None:
                plans.append(RestorePlan(helper, obj))
            continue
        if helper is None or obj.instance_type != "NONE" or \
                [m.name for m in helper.data.materials] != [m.name for m in mats]:
            plans.append(HelperPlan(obj, mats))
    return plans
