"""Baking per-vertex (Gouraud) colours and per-face (flat) lighting points into mesh attributes.

Gouraud colours are computed by the numpy backend (float32) and written as colour
attributes; flat polygons get their lighting point and normal as face attributes (object
space), which the node tree lights live. Everything is computed before anything is written,
so a bake that fails or is cancelled leaves no half-written attribute. Only attributes of the
extension's own names are written, and only ones it made itself; the user's are never touched.
"""

from __future__ import annotations

import hashlib
import zlib

import numpy as np

from ..lighting import mesh_geometry as mg
from ..lighting.state import SEPARATE_SPECULAR_COLOR, StateError
from ..lighting.vertex_lighting import light_points
from ..scene.attributes import (
    FACE_ALPHA,
    FACE_COLOR,
    FACE_NORMAL,
    FACE_POINT,
    GOURAUD,
    GOURAUD_ALPHA,
    GOURAUD_BACK,
    GOURAUD_BACK_SPECULAR,
    GOURAUD_SPECULAR,
    MODIFIER,
    NORMAL,
    OWN,
    needs_bake,
    needs_vertex_alpha,
    pixel_normals,
    transform_free,
)
from ..scene.mesh_read import read_evaluated

KEY = "classic_shading_bake_key"  # the object's: what its stored bake was made from


def pixel_own_normals(material) -> bool:
    """Per-pixel on Blender's own normals: stored, they make it exact; where none can be
    (not a mesh, linked) the tree falls back to the renderer's shading normal, close to them
    (Blender's packed normals: 1e-4 in Cycles 5.x, 5e-3 in EEVEE)."""
    cs = material.classic_shading
    return cs.use and cs.mode == "PIXEL" and cs.vertex_normals == "BLENDER"


def _slot_materials(obj):
    return [s.material for s in obj.material_slots]


def check_bakeable(obj, depsgraph=None):
    """Raise StateError naming the object when its mesh cannot hold a bake."""
    if obj.type != "MESH":
        raise StateError(obj.name, "type", obj.type,
                         "is not a mesh: flat and Gouraud modes store lighting on mesh data; "
                         "convert it to a mesh or use per-pixel mode")
    mesh = obj.data
    if obj.library is not None or mesh.library is not None or \
            getattr(mesh, "override_library", None) is not None:
        raise StateError(obj.name, "mesh", mesh.name,
                         "is linked from another file (read-only): make it local to bake")
    sharing = _users_of(mesh)
    users = [o.name for o in sharing]
    if len(users) > 1 and not _same_bake(sharing):
        raise StateError(obj.name, "mesh", mesh.name,
                         f"is shared by {', '.join(sorted(users))}: a bake is stored on the "
                         "mesh, so make it single-user (Object > Relations > Make Single User)")


def _same_bake(objects) -> bool:
    """Whether objects sharing one mesh all store the same bake on it: object-space values
    only (no Gouraud colour, which is lit where it stands), the same materials, and no
    modifier but ours (their evaluated meshes are the mesh itself), scales of one shape
    (per-pixel normals' lengths follow it). Linked duplicates of a flat or per-pixel mesh
    share their bake so."""
    def materials(o):
        return [None if m is None else m.name for m in _slot_materials(o)]

    def metric(o):  # what per-pixel's stored normals' directions depend on: the shape
        M = np.asarray(o.matrix_world, dtype=np.float64)[:3, :3]  # of its scale (not a move,
        G = M.T @ M  # nor a uniform scale; float32 matrices: 1e-6 apart is the same)
        return G / max(np.trace(G), 1e-300)

    first = materials(objects[0])
    return all(materials(o) == first and all(
        m is None or transform_free(m) for m in _slot_materials(o)) and
        all(mod.name == MODIFIER for mod in o.modifiers) and
        np.allclose(metric(o), metric(objects[0]), rtol=0, atol=1e-6) for o in objects)


def _users_of(mesh):
    import bpy

    return [o for o in bpy.data.objects if o.type == "MESH" and o.data == mesh]


def _own(mesh):
    return set(mesh.get(OWN, []))


def _check_name_free(obj, mesh, name):
    attr = mesh.attributes.get(name)
    if attr is not None and name not in _own(mesh):
        raise StateError(obj.name, "attribute", name,
                         "exists on the mesh but was not made by Classic Shading; rename it")


class Bake:
    """What one object's bake will write: computed first, written by ``write``."""

    def __init__(self, obj):
        self.obj = obj
        self.writes = []  # (name, data_type, domain, values (N, k) float32)

    def add(self, name, data_type, domain, values):
        self.writes.append((name, data_type, domain, np.ascontiguousarray(values, np.float32)))

    def write(self):
        mesh = self.obj.data
        for name, *_ in self.writes:
            _check_name_free(self.obj, mesh, name)
        own = _own(mesh)
        wanted = {name for name, *_ in self.writes}
        for name in sorted(own - wanted):  # ours, no longer needed
            attr = mesh.attributes.get(name)
            if attr is not None:
                mesh.attributes.remove(attr)
        for name, data_type, domain, values in self.writes:
            attr = mesh.attributes.get(name)
            if attr is not None and (attr.domain != domain or attr.data_type != data_type):
                mesh.attributes.remove(attr)
                attr = None
            if attr is None:
                attr = mesh.attributes.new(name, data_type, domain)
            key = {"FLOAT_COLOR": "color", "FLOAT": "value"}.get(data_type, "vector")
            attr.data.foreach_set(key, values.ravel())
        mesh[OWN] = sorted(wanted)
        mesh.update_tag()


def _rgba(rgb):
    """RGBA float32 with alpha 1; NaN (which the model never makes) becomes 0, never a pixel."""
    out = np.ones((len(rgb), 4), np.float32)
    out[:, :3] = rgb
    np.nan_to_num(out, copy=False, nan=0.0)
    return out


def _topology_error(obj):
    mods = [m.name for m in obj.modifiers if m.show_render]
    return StateError(obj.name, "modifiers", mods,
                      "change the number of vertices or corners: the bake is stored on the "
                      "mesh, so apply them (or use per-pixel mode)")


def _fingerprint(h, arrays):
    """Cheap change detection of big arrays (CRC-32 of their bytes)."""
    for a in arrays:
        a = np.ascontiguousarray(a)
        crc = zlib.crc32(a.reshape(-1).view(np.uint8)) if a.size else 0
        h.update(f"{a.dtype}{a.shape}:{crc}".encode())


class VertexBake:
    """The fast path, for the common case: one Gouraud material on a mesh whose normals are
    per vertex (smooth, no sharp edges, no custom split normals). Reads only positions and
    vertex normals, lights them in place in float32, writes one POINT colour attribute."""

    def __init__(self, obj, gathered, material, mesh):
        self.obj, self.gathered, self.material = obj, gathered, material
        V = len(mesh.vertices)
        self.positions = np.empty((V, 3), np.float32)
        pos = mesh.attributes.get("position")
        if pos is not None and pos.domain == "POINT" and pos.data_type == "FLOAT_VECTOR":
            pos.data.foreach_get("vector", self.positions.ravel())
        else:
            mesh.vertices.foreach_get("co", self.positions.ravel())
        self.normals = np.empty((V, 3), np.float32)
        mesh.vertex_normals.foreach_get("vector", self.normals.ravel())
        self.matrix = np.array(obj.matrix_world, dtype=np.float64)

    def key(self):
        from dataclasses import asdict

        h = hashlib.blake2b(digest_size=16)
        h.update(repr(asdict(self.gathered.state)).encode())
        h.update(self.matrix.tobytes())
        cs = self.material.classic_shading
        h.update(f"{self.material.name}:{cs.mode}:{cs.vertex_normals}:vertex".encode())
        _fingerprint(h, (self.positions, self.normals))
        return h.hexdigest()

    def plan(self):
        state = self.gathered.state
        M = self.matrix
        V = len(self.positions)
        rgba = np.ones((V, 4), np.float32)  # the colours land straight in the attribute's array
        lit = light_points(state, state.material(self.material.name), self.positions,
                           self.normals, dtype=np.float32, matrix=M, front=rgba[:, :3],
                           label=f"{self.obj.name} / {self.material.name}",
                           lights=state.lights_reaching(self.obj.name))
        self.positions = self.normals = None
        bake = Bake(self.obj)  # light_points stores no NaN or infinity (and warns of any)
        bake.add(GOURAUD, "FLOAT_COLOR", "POINT", rgba)
        for name, rgb in ((GOURAUD_SPECULAR, lit.specular), (GOURAUD_BACK, lit.back),
                          (GOURAUD_BACK_SPECULAR, lit.back_specular)):
            if rgb is not None:
                bake.add(name, "FLOAT_COLOR", "POINT", _rgba(rgb))
        return bake


class GeneralBake:
    """Any mix of modes, materials, split normals and recomputed normals."""

    def __init__(self, obj, gathered, depsgraph):
        self.obj, self.gathered, self.depsgraph = obj, gathered, depsgraph
        self.arrays = read_evaluated(obj, depsgraph)
        base = obj.data
        if (len(self.arrays.poly.positions), len(self.arrays.poly.corner_vert)) != \
                (len(base.vertices), len(base.loops)):
            raise _topology_error(obj)

    def key(self):
        return bake_key(self.obj, self.gathered, self.arrays)

    def plan(self):
        return plan(self.obj, self.gathered, self.depsgraph, self.arrays)


def prepare(obj, gathered, depsgraph):
    """What it takes to bake ``obj``: ``.key()`` says whether it is needed, ``.plan()``
    computes it (nothing is written until ``Bake.write``)."""
    check_bakeable(obj)
    mats = _slot_materials(obj)
    classic = [m for m in mats if m is not None and m.classic_shading.use]
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.data
    if classic and len({m.name for m in classic}) == 1 and \
            classic[0].classic_shading.mode == "GOURAUD" and \
            not classic[0].classic_shading.color_material.use and \
            classic[0].classic_shading.vertex_normals == "BLENDER" and \
            getattr(mesh, "normals_domain", None) == "POINT":
        base = obj.data
        if (len(mesh.vertices), len(mesh.loops)) != (len(base.vertices), len(base.loops)):
            raise _topology_error(obj)
        slots = [i for i, m in enumerate(mats) if m is not None and m.name == classic[0].name]
        single = len(mats) <= 1 or len(slots) == len(mats)
        if not single:
            index = np.empty(len(mesh.polygons), np.int32)
            mesh.polygons.foreach_get("material_index", index)
            single = bool(np.isin(np.clip(index, 0, len(mats) - 1), slots).all())
        if single:
            return VertexBake(obj, gathered, classic[0], mesh)
    return GeneralBake(obj, gathered, depsgraph)


def wants_bake(obj) -> bool:
    return any(m is not None and needs_bake(m) for m in _slot_materials(obj))


def plan(obj, gathered, depsgraph, arrays=None):
    """The bake of ``obj`` for the gathered state (nothing written yet), or None."""
    mats = _slot_materials(obj)
    classic = {m.name: m for m in mats if m is not None and m.classic_shading.use}
    if not any(needs_bake(m) for m in classic.values()):
        return None
    check_bakeable(obj)
    if arrays is None:
        arrays = read_evaluated(obj, depsgraph)
    base = obj.data
    if (len(arrays.poly.positions), len(arrays.poly.corner_vert)) != \
            (len(base.vertices), len(base.loops)):
        raise _topology_error(obj)
    bake = Bake(obj)
    state = gathered.state
    M = arrays.matrix_world
    poly_slot = np.clip(arrays.poly_material, 0, max(len(mats) - 1, 0))
    corner_slot = poly_slot[arrays.poly.corner_poly] if len(arrays.poly.corner_vert) else \
        np.zeros(0, np.int64)
    normals_by = {}

    def corner_normals(method):
        if method not in normals_by:
            normals_by[method] = mg.corner_normals_by(arrays, method)
        return normals_by[method]

    gouraud_slots = [i for i, m in enumerate(mats) if m is not None and m.name in classic
                     and m.classic_shading.mode == "GOURAUD"]
    if gouraud_slots:
        _plan_gouraud(bake, arrays, state, mats, gouraud_slots, corner_slot, corner_normals, M)
    flat_slots = [i for i, m in enumerate(mats) if m is not None and m.name in classic
                  and m.classic_shading.mode == "FLAT"]
    if flat_slots:
        F = len(arrays.poly.loop_start)
        points, normals = np.zeros((F, 3)), np.zeros((F, 3))
        colors = alphas = None
        for i in flat_slots:
            cs = mats[i].classic_shading
            p, n = mg.flat_points(arrays, cs.flat_rule, corner_normals(cs.vertex_normals))
            sel = poly_slot == i
            points[sel], normals[sel] = p[sel], n[sel]
            if cs.color_material.use:
                colors = np.zeros((F, 3)) if colors is None else colors
                corner = corner_colors(obj, cs.color_material.attribute, arrays)
                colors[sel] = mg.face_values(arrays, cs.flat_rule, corner)[sel]
            if needs_vertex_alpha(mats[i]):  # the face's (the tree clamps it, as lighting)
                alphas = np.zeros((F, 1)) if alphas is None else alphas
                corner = corner_alphas(obj, cs.color_material.attribute, arrays)
                alphas[sel] = mg.face_values(arrays, cs.flat_rule, corner[:, None])[sel]
        bake.add(FACE_POINT, "FLOAT_VECTOR", "FACE", points)
        bake.add(FACE_NORMAL, "FLOAT_VECTOR", "FACE", normals)
        if colors is not None:
            bake.add(FACE_COLOR, "FLOAT_COLOR", "FACE", _rgba(colors))
        if alphas is not None:
            bake.add(FACE_ALPHA, "FLOAT", "FACE", alphas)
    pixel_slots = [i for i, m in enumerate(mats) if m is not None and m.name in classic
                   and pixel_normals(m) is not None]
    if pixel_slots:  # the normals each per-pixel tree interpolates (Blender's: its corner's)
        C = len(arrays.poly.corner_vert)
        normals = np.zeros((C, 3))
        for i in pixel_slots:
            sel = corner_slot == i
            method = pixel_normals(mats[i])
            normals[sel] = mg.interpolable_normals(M, corner_normals(method)[sel])
        bake.add(NORMAL, "FLOAT_VECTOR", "CORNER", normals)
    return bake


def _plan_gouraud(bake, arrays, state, mats, slots, corner_slot, corner_normals, M):
    """Per corner colours, or per vertex where every corner of a vertex agrees."""
    C, V = len(arrays.poly.corner_vert), len(arrays.poly.positions)
    single = len(slots) == 1 and (len(mats) == 1 or np.all(corner_slot == slots[0]))
    method = mats[slots[0]].classic_shading.vertex_normals
    per_vertex = single and (method != "BLENDER" or _normals_agree(arrays)) and \
        not _corner_color_material(bake.obj, mats[slots[0]])
    sep = state.light_model.color_control == SEPARATE_SPECULAR_COLOR
    two = state.light_model.two_side
    names = [GOURAUD] + ([GOURAUD_SPECULAR] if sep else []) + ([GOURAUD_BACK] if two else []) \
        + ([GOURAUD_BACK_SPECULAR] if sep and two else [])
    size = V if per_vertex else C
    out = {name: np.zeros((size, 3), np.float32) for name in names}
    alpha = np.zeros(size, np.float32) if any(needs_vertex_alpha(mats[i]) for i in slots) \
        else None
    world = mg.transform_points(M, arrays.poly.positions)
    lights = state.lights_reaching(bake.obj.name)
    for i in slots:
        material = state.material(mats[i].name)
        cn = corner_normals(mats[i].classic_shading.vertex_normals)
        cm = material.color_material
        corner = None if cm is None else corner_colors(bake.obj, cm.attribute, arrays)
        if per_vertex:
            normals = np.zeros((V, 3))
            normals[arrays.poly.corner_vert] = cn
            P, n, sel = world, mg.transform_normals(M, normals), slice(None)
            if corner is not None:  # a point attribute: every corner of a vertex agrees
                vc = np.zeros((V, 3))
                vc[arrays.poly.corner_vert] = corner
                corner = vc
        else:
            sel = corner_slot == i
            P = world[arrays.poly.corner_vert[sel]]
            n = mg.transform_normals(M, cn[sel])
            corner = None if corner is None else corner[sel]
        if needs_vertex_alpha(mats[i]):  # clamped per vertex, as lighting clamps it
            a = np.clip(corner_alphas(bake.obj, cm.attribute, arrays), 0.0, 1.0)
            if per_vertex:
                alpha[arrays.poly.corner_vert] = a
            else:
                alpha[sel] = a[sel]
        lit = light_points(state, material, P, n, dtype=np.float32,
                           label=f"{bake.obj.name} / {material.name}", color=corner,
                           lights=lights)
        out[GOURAUD][sel] = lit.front
        if sep:
            out[GOURAUD_SPECULAR][sel] = lit.specular
        if two:
            out[GOURAUD_BACK][sel] = lit.back
            if sep:
                out[GOURAUD_BACK_SPECULAR][sel] = lit.back_specular
    domain = "POINT" if per_vertex else "CORNER"
    for name in names:
        bake.add(name, "FLOAT_COLOR", domain, _rgba(out[name]))
    if alpha is not None:
        bake.add(GOURAUD_ALPHA, "FLOAT", domain, np.nan_to_num(alpha, nan=0.0)[:, None])


def _corner_color_material(obj, mat) -> bool:
    cm = mat.classic_shading.color_material
    attr = obj.data.attributes.get(cm.attribute) if cm.use else None
    return attr is not None and attr.domain == "CORNER"


def corner_colors(obj, name, arrays):
    """The colour attribute ``name`` of ``obj``'s mesh per face corner (C, 3), linear RGB
    (a byte colour decoded from sRGB, as the renderers and Geometry Nodes read it)."""
    attr = obj.data.attributes[name]
    values = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", values)
    values = values.reshape(-1, 4)[:, :3].astype(np.float64)
    if attr.domain == "POINT":
        return values[arrays.poly.corner_vert]
    return values


def corner_alphas(obj, name, arrays):
    """The colour attribute ``name``'s alpha per face corner (C,)."""
    attr = obj.data.attributes[name]
    values = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", values)
    values = values.reshape(-1, 4)[:, 3].astype(np.float64)
    return values[arrays.poly.corner_vert] if attr.domain == "POINT" else values


def _normals_agree(arrays) -> bool:
    cn = arrays.corner_normals
    if len(cn) == 0:
        return True
    first = np.zeros((len(arrays.poly.positions), 3))
    first[arrays.poly.corner_vert[::-1]] = cn[::-1]
    return bool(np.abs(first[arrays.poly.corner_vert] - cn).max() <= 1e-6)


def bake_key(obj, gathered, arrays) -> str:
    """Everything a bake depends on: its materials' settings and the evaluated mesh; where a
    Gouraud material is lit in it, the state (lights and camera included) and the object's
    transform too (flat and per-pixel store object-space values their trees light)."""
    from dataclasses import asdict

    h = hashlib.blake2b(digest_size=16)
    classic = [m for m in _slot_materials(obj) if m is not None and m.classic_shading.use]
    M = np.asarray(obj.matrix_world, dtype=np.float64)
    if not all(transform_free(m) for m in classic):
        h.update(repr(asdict(gathered.state)).encode())
        h.update(M.tobytes())
    elif any(pixel_normals(m) is not None for m in classic):  # (the stored normals' lengths:
        h.update((M[:3, :3].T @ M[:3, :3]).tobytes())  # the transform's scale, not a move)
    for m in _slot_materials(obj):
        if m is not None:
            cs = m.classic_shading
            h.update(f"{m.name}:{cs.use}:{cs.mode}:{cs.flat_rule}:{cs.vertex_normals}:"
                     f"{cs.color_material.use}:{cs.color_material.attribute}".encode())
    _fingerprint(h, (arrays.poly.positions, arrays.poly.loop_total, arrays.poly.corner_vert,
                     arrays.corner_normals, arrays.poly_material))
    return h.hexdigest()


def copy_bake(obj, gathered, depsgraph):
    """A ``Bake`` holding what the current modifier has already lit (its
    attributes on the evaluated mesh, copied), so that ``bake_gouraud`` does not light the
    mesh a second time; None where the evaluated mesh's topology is not the mesh's own (a
    bake stored on the mesh cannot hold it: the numpy bake refuses such a mesh by name)."""
    from ..modifier import shading_modifier

    evaluated = obj.evaluated_get(depsgraph).data
    base = obj.data
    if (len(evaluated.vertices), len(evaluated.loops), len(evaluated.polygons)) != \
            (len(base.vertices), len(base.loops), len(base.polygons)):
        return None
    lit = [s.material for s in obj.material_slots
           if s.material is not None and needs_bake(s.material)]
    out = Bake(obj)
    for name in shading_modifier.attribute_names(gathered.state, lit):
        attr = evaluated.attributes.get(name)
        if attr is None:
            return None
        width, key = {"FLOAT_COLOR": (4, "color"), "FLOAT": (1, "value")}.get(
            attr.data_type, (3, "vector"))
        values = np.empty(len(attr.data) * width, np.float32)
        attr.data.foreach_get(key, values)
        if not np.isfinite(values).all():
            raise StateError(obj.name, "attribute", name,
                             "holds a NaN or an infinity from the Classic Shading modifier "
                             "(a bug: please report it); nothing was written")
        out.add(name, attr.data_type, attr.domain, values.reshape(-1, width))
    return out
