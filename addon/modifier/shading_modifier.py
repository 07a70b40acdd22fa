"""Gouraud and flat lit by Blender itself: the "Classic Shading" Geometry Nodes modifier.

A Nodes modifier, last in each mesh object's stack, whose tree (``modifier_tree.py``) stores
the attributes the numpy bake (``bake.py``) defines, lit from the evaluated mesh at every
evaluation: Gouraud colours per vertex (``POINT``), or per corner where normals split or the
object has several materials; flat lighting points and normals per face; the normals that
per-pixel materials interpolate (Blender's own corner normals exactly, or a recomputed
recipe's). ``plan`` checks an object first and says what its modifier will be (nothing is
changed before ``ModifierPlan.write``), so that ``update.py`` can validate everything before
it changes anything.

Left to the numpy bake: Blender's split or custom corner normals on 4.2 (its Normal node
gives the face's normal on the corner domain and no node gives the corner normals; 4.5 and
5.x have them).
"""

from __future__ import annotations

import hashlib

from ..lighting.state import SEPARATE_SPECULAR_COLOR, StateError
from ..lighting.tree_keys import CODE_FINGERPRINT, structure_key
from ..scene import attributes, instance_sources
from ..trees import fragment_nodes
from . import modifier_tree
from .modifier_tree import build_tree, corner_normals_in_nodes

MODIFIER = attributes.MODIFIER  # "Classic Shading"


TREE_KEY = "classic_shading_modifier"  # on the tree: the object it was made for


BUILD_KEY = "classic_shading_modifier_key"  # on the tree: what it was built from


class ModifierPlan:
    """What one object's modifier will be; ``write`` builds its tree (when its key changed)
    and puts the modifier last in the stack. Nothing is changed before ``write``."""

    def __init__(self, obj, gathered, slots, gouraud_domain, normals_domain, version,
                 source=None):
        self.obj, self.gathered, self.slots = obj, gathered, slots
        self.gouraud_domain, self.normals_domain = gouraud_domain, normals_domain
        self.source = source  # instances.Source: what the tree realizes first, or None
        extra = f"{version} modifier {CODE_FINGERPRINT}"
        # only Gouraud is lit in the tree: flat points and per-pixel normals are the mesh's
        # alone, so a change of the lights or the camera rebuilds nothing else
        lights = any(m is not None and m.classic_shading.use and not attributes.transform_free(m)
                     for m in slots)
        h = hashlib.sha1((structure_key(gathered.state, extra=extra) if lights else extra)
                         .encode())
        # a tree that lights nothing and holds one material in every slot (no material
        # selection) is the same for every such material of the same settings: shared
        named = lights or not _one_material(gathered, slots)
        h.update(repr([(m.name if named else "(every slot)", m.classic_shading.mode,
                        m.classic_shading.flat_rule, m.classic_shading.vertex_normals,
                        m.classic_shading.use, m.classic_shading.color_material.use,
                        m.classic_shading.color_material.attribute,
                        attributes.needs_vertex_alpha(m), attributes.pixel_normals(m))
                       if m else None for m in slots]).encode())
        h.update(f"{gouraud_domain}:{normals_domain}".encode())
        if source is not None:
            h.update(repr(source.key()).encode())
        if lights:
            h.update(f"{gathered.camera_object is not None}".encode())
            # light linking: objects lit by different lights never share a tree
            h.update(repr([light.name for light in gathered.state.lights_reaching(obj.name)])
                     .encode())
        self.key = h.hexdigest()
        self.version = version

    def current(self) -> bool:
        mod = self.obj.modifiers.get(MODIFIER)
        return mod is not None and mod.type == "NODES" and mod.node_group is not None and \
            mod.node_group.get(BUILD_KEY) == self.key and \
            self.obj.modifiers[-1] == mod and mod.show_render and mod.show_viewport

    def write(self):
        # objects of the same plan (the same materials, modes, domains and lights under the
        # same state) share one tree: it reads its object through Self Object
        tree = _built(self.key)
        if tree is None:
            tree = _tree_for(self.obj)
            build_tree(tree, self.obj, self.gathered, self.slots, self.gouraud_domain,
                       self.normals_domain, self.version, self.source)
            tree[BUILD_KEY] = self.key
            built = True
        else:
            built = False
        mod = self.obj.modifiers.get(MODIFIER)
        if mod is None:
            mod = self.obj.modifiers.new(MODIFIER, "NODES")
        if mod.node_group != tree:
            old = mod.node_group
            mod.node_group = tree
            if old is not None and old.get(TREE_KEY) is not None and old.users == 0:
                import bpy

                bpy.data.node_groups.remove(old)
        mod.show_viewport = mod.show_render = True
        index = list(self.obj.modifiers).index(mod)
        if index != len(self.obj.modifiers) - 1:
            self.obj.modifiers.move(index, len(self.obj.modifiers) - 1)
        if built:  # the shared light groups no tree uses any more: removed
            modifier_tree.prune_groups()


class RemovePlan:
    """The object's modifier has no job left (no Gouraud or flat material, or the numpy bake
    lights it): remove it and its tree."""

    key = None

    def __init__(self, obj):
        self.obj = obj

    def write(self):
        remove(self.obj)


def _one_material(gathered, slots) -> bool:
    """Whether one classic material fills every slot (``modifier_tree.build_tree``'s case
    without a material selection)."""
    known = {m.name for m in gathered.state.materials}
    names = {m.name for m in slots if m is not None and m.classic_shading.use and m.name in known}
    return len(names) == 1 and all(m is not None and m.name in names for m in slots)


def _built(key):
    """Our modifier tree already built for ``key`` (by another object of the same plan)."""
    import bpy

    for tree in bpy.data.node_groups:
        if tree.get(BUILD_KEY) == key and tree.get(TREE_KEY) is not None and \
                tree.bl_idname == "GeometryNodeTree" and tree.library is None:
            return tree
    return None


def _tree_for(obj):
    """The tree to (re)build for ``obj``: its own, unless other objects share it."""
    import bpy

    mod = obj.modifiers.get(MODIFIER)
    for tree in bpy.data.node_groups:
        if tree.get(TREE_KEY) == obj.name and tree.bl_idname == "GeometryNodeTree" and \
                tree.library is None:
            mine = mod is not None and mod.node_group == tree
            if (mod is None or mod.node_group in (None, tree)) and tree.users <= int(mine):
                return tree
    tree = bpy.data.node_groups.new(f"{MODIFIER}: {obj.name}", "GeometryNodeTree")
    tree[TREE_KEY] = obj.name
    return tree


def ours(obj) -> bool:
    mod = obj.modifiers.get(MODIFIER) if hasattr(obj, "modifiers") else None
    return mod is not None and mod.type == "NODES" and (
        mod.node_group is None or mod.node_group.get(TREE_KEY) is not None)


def remove(obj):
    if not ours(obj):
        return
    mod = obj.modifiers[MODIFIER]
    tree = mod.node_group
    obj.modifiers.remove(mod)
    if tree is not None and tree.users == 0:
        import bpy

        bpy.data.node_groups.remove(tree)
        modifier_tree.prune_groups()


def plan(obj, gathered, depsgraph, version, source=None):
    """The modifier ``obj`` needs (a ModifierPlan), or None where it is not the modifier's
    job: no classic material, or Blender's split or custom normals needed on 4.2 (the numpy
    bake's). Raises StateError naming the object for what the modifier cannot do.
    ``source``: the instances its tree realizes first (``instances.source_of``), whose
    materials it lights too."""
    mats = [s.material for s in obj.material_slots]
    extra = source.materials if source is not None else [
        s.material.original for s in obj.evaluated_get(depsgraph).material_slots
        if s.material is not None] if instance_sources.user_nodes(obj) else []
    # (what its Geometry Nodes draw: realized instances, Set Material)
    mats += [m for m in extra if m.name not in {x.name for x in mats if x is not None}]
    known = {m.name for m in gathered.state.materials}  # (an instance's, gathered since)
    classic = [m for m in mats if m is not None and m.classic_shading.use and m.name in known]
    lit = [m for m in classic if attributes.needs_bake(m)]
    if not lit:
        return None
    if obj.type != "MESH":
        return None  # warned by the caller
    if obj.library is not None or getattr(obj, "override_library", None) is not None:
        raise StateError(obj.name, "object", obj.name,
                         "is linked from another file (read-only): make it local to add the "
                         "Classic Shading modifier")
    mod = obj.modifiers.get(MODIFIER)
    if mod is not None and not ours(obj):
        raise StateError(obj.name, "modifier", MODIFIER,
                         "exists but was not made by Classic Shading; rename it")
    own = set(obj.data.get(attributes.OWN, []))
    for name in attribute_names(gathered.state, lit):
        if name in obj.data.attributes and name not in own:
            raise StateError(obj.name, "attribute", name,
                             "exists on the mesh but was not made by Classic Shading; "
                             "rename it")
    mesh = obj.evaluated_get(depsgraph).data
    normals_domain = mesh.normals_domain if source is None else source.normals_domain
    own_normals = [m for m in lit if attributes.reads_corner_normals(m)]
    if own_normals and normals_domain == "CORNER" and not _corner_normals():
        return None  # split or custom normals on 4.2: the numpy bake reads them
    gouraud = [m for m in lit if m.classic_shading.mode == "GOURAUD"]
    domain = "CORNER"
    if len({m.name for m in gouraud}) == 1 and _whole(mats, gouraud[0], mesh, source) and (
            normals_domain == "POINT" or gouraud[0].classic_shading.vertex_normals != "BLENDER") \
            and not fragment_nodes.corner_colors(obj, mats):
        domain = "POINT"
    return ModifierPlan(obj, gathered, mats, domain, normals_domain, version, source)


_CORNER_NORMALS = []


def _corner_normals() -> bool:
    if not _CORNER_NORMALS:
        _CORNER_NORMALS.append(corner_normals_in_nodes())
    return _CORNER_NORMALS[0]


def _whole(mats, material, mesh, source) -> bool:
    """Whether ``material`` covers every face: realized instances (``source``) only when it is
    the one material of all (their faces' slots are the realized mesh's, not the object's)."""
    if source is not None:
        return {m.name for m in mats if m is not None} == {material.name}
    return _covers_all(mats, material, mesh)


def _covers_all(mats, material, mesh) -> bool:
    slots = [i for i, m in enumerate(mats) if m is not None and m.name == material.name]
    if len(mats) <= 1 or len(slots) == len(mats):
        return True
    import numpy as np

    index = np.empty(len(mesh.polygons), np.int32)
    mesh.polygons.foreach_get("material_index", index)
    return bool(np.isin(np.clip(index, 0, len(mats) - 1), slots).all())


def attribute_names(state, lit):
    lm = state.light_model
    sep = lm.color_control == SEPARATE_SPECULAR_COLOR
    names = []
    if any(m.classic_shading.mode == "GOURAUD" for m in lit):
        names += [attributes.GOURAUD] + ([attributes.GOURAUD_SPECULAR] if sep else []) + \
            ([attributes.GOURAUD_BACK] if lm.two_side else []) + \
            ([attributes.GOURAUD_BACK_SPECULAR] if sep and lm.two_side else [])
    if any(m.classic_shading.mode == "FLAT" for m in lit):
        names += [attributes.FACE_POINT, attributes.FACE_NORMAL]
    if any(m.classic_shading.mode == "FLAT" and m.classic_shading.color_material.use
           for m in lit):
        names.append(fragment_nodes.FACE_COLOR)
    for mode, name in (("GOURAUD", attributes.GOURAUD_ALPHA), ("FLAT", attributes.FACE_ALPHA)):
        if any(m.classic_shading.mode == mode and attributes.needs_vertex_alpha(m) for m in lit):
            names.append(name)
    if any(attributes.pixel_normals(m) is not None for m in lit):
        names.append(attributes.NORMAL)
    return names
