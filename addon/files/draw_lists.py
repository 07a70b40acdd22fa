"""What a GL program draws of a scene: its meshes as OpenGL takes them, for the replays
(``scripts/gl_replay.py``, fixed-function or the program form) and the HTML page.

Per rendered mesh object: its model matrix (in the lighting file's axes) and, per classic
material, a ``Part``: the corners of its polygons as vertex arrays (object-space positions,
the normals of the material's vertex-normal recipe, its UV map, its colour attribute, linear)
and two triangulations over them: Blender's own (smooth materials: what Blender interpolates)
and fans ending at each polygon's last corner (flat: OpenGL's provoking vertex is the last
of each triangle, so every triangle of a polygon takes the polygon's last vertex).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..lighting.state import StateError


def fan_triangles(arrays):
    """Each polygon as triangles that all end at its last corner (corner indices), and
    their polygons."""
    start, total = arrays.poly.loop_start, arrays.poly.loop_total
    tris, polys = [], []
    for k in range(3, int(total.max(initial=3)) + 1):
        sel = np.nonzero(total == k)[0]
        if len(sel) == 0:
            continue
        s = start[sel]
        last = s + k - 1
        for i in range(k - 2):
            tris.append(np.stack([s + i, s + i + 1, last], axis=1))
            polys.append(sel)
    if not tris:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    return np.concatenate(tris), np.concatenate(polys)


@dataclass
class Part:
    """One material of one object: per corner (C rows) the vertex data, and the triangles
    (rows of 3 corner indices) of Blender's triangulation and of the provoking-vertex fans."""

    entry: dict  # the material's entry in the lighting document
    positions: np.ndarray  # (C, 3) object space
    normals: np.ndarray  # (C, 3) the material's recipe, unit
    uvs: np.ndarray | None  # (C, 2) its texture's UV map
    colors: np.ndarray | None  # (C, 4) its colour-material attribute, linear RGBA
    triangles: np.ndarray  # (T, 3) Blender's triangles
    fans: np.ndarray  # (F, 3) fans ending at each polygon's last corner

    def flat(self, mode=None) -> bool:
        return is_flat(self.entry, mode)


def is_flat(entry, mode=None) -> bool:
    """Whether a material (its document entry) is drawn flat: in ``mode`` ("pixel",
    "gouraud", "flat"), or by its own mode (``shade_model`` where the file has no mode)."""
    if mode is not None:
        return mode.lower() == "flat"
    own = entry.get("mode")
    return own.lower() == "flat" if own else entry.get("shade_model") == "FLAT"


@dataclass
class MeshDraw:
    """An object: its name (per-object lights), model matrix (the file's axes), parts."""

    name: str
    model: np.ndarray
    parts: list


def corner_extras(obj, depsgraph, entry):
    """(uv (C, 2), colour (C, 4)) per corner of the evaluated mesh, None where the material
    needs none; a missing UV map or colour attribute stops with a message naming both."""
    t, cm = entry.get("texture"), entry.get("color_material")
    if t is None and cm is None:
        return None, None
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        uv = color = None
        if t is not None:
            layer = mesh.uv_layers.get(t["uv_map"]) if t["uv_map"] else next(
                (u for u in mesh.uv_layers if u.active_render), None)
            if layer is None:
                raise StateError(obj.name, f"material {entry['name']}'s UV map",
                                 t["uv_map"] or "(active)", "is not on the mesh")
            uv = np.empty(len(mesh.loops) * 2, np.float32)
            layer.uv.foreach_get("vector", uv)
            uv = uv.reshape(-1, 2)
        if cm is not None:
            attr = mesh.attributes.get(cm["attribute"])
            if attr is None or attr.data_type not in ("FLOAT_COLOR", "BYTE_COLOR") or \
                    attr.domain not in ("POINT", "CORNER"):
                raise StateError(obj.name, f"material {entry['name']}'s colour attribute",
                                 cm["attribute"], "is not a point or corner colour of the mesh")
            values = np.empty(len(attr.data) * 4, np.float32)
            attr.data.foreach_get("color", values)  # linear, as the lighting sees it
            values = values.reshape(-1, 4)
            if attr.domain == "POINT":
                corner_vert = np.empty(len(mesh.loops), np.int64)
                mesh.loops.foreach_get("vertex_index", corner_vert)
                values = values[corner_vert]
            color = values
        return uv, color
    finally:
        evaluated.to_mesh_clear()


def mesh_draws(scene, doc):
    """Per rendered mesh object with a material of ``doc`` (in name order): a MeshDraw."""
    import bpy

    from ..lighting import gl_export, mesh_geometry as mg
    from ..scene import gather, mesh_read

    C = gl_export.TO_GL if doc["axes"] == "gl" else np.eye(4)
    materials = {m["name"]: m for m in doc["materials"]}
    depsgraph = bpy.context.evaluated_depsgraph_get()
    view_layer = bpy.context.view_layer
    out = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type != "MESH" or not gather.renders(obj, view_layer):
            continue
        arrays = mesh_read.read_evaluated(obj, depsgraph)
        fans, fan_poly = fan_triangles(arrays)
        corner_poly = arrays.poly.corner_poly
        parts = []
        for slot_index, slot in enumerate(obj.material_slots):
            mat = slot.material
            if mat is None or mat.name not in materials:
                continue
            entry = materials[mat.name]
            one = len(obj.material_slots) == 1
            poly_sel = np.ones(len(arrays.poly.loop_start), bool) if one else \
                arrays.poly_material == slot_index
            corners = np.nonzero(poly_sel[corner_poly])[0]
            if not len(corners):
                continue
            index = np.full(len(corner_poly), -1, np.int64)
            index[corners] = np.arange(len(corners))
            normals = mg.corner_normals_by(arrays, mat.classic_shading.vertex_normals)
            uv, color = corner_extras(obj, depsgraph, entry)
            parts.append(Part(
                entry, arrays.poly.positions[arrays.poly.corner_vert[corners]],
                normals[corners], None if uv is None else uv[corners],
                None if color is None else color[corners],
                index[arrays.tri_corners[poly_sel[arrays.tri_poly]]],
                index[fans[poly_sel[fan_poly]]]))
        if parts:
            out.append(MeshDraw(obj.name, C @ arrays.matrix_world, parts))
    return out
