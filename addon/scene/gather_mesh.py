"""Reading rendered meshes as world-space triangle soups for the reference renderer."""

from __future__ import annotations

import numpy as np

from ..lighting import mesh_geometry as mg
from ..lighting.reference import MeshData, mesh_data_of
from .gather import render_test
from .mesh_read import arrays_of


def _settings(slot_material):
    if slot_material is None or not slot_material.classic_shading.use:
        return None
    cs = slot_material.classic_shading
    return slot_material.name, cs.vertex_normals, cs.flat_rule


def mesh_data(obj, depsgraph) -> MeshData | None:
    """The evaluated mesh of ``obj`` in world space with, per triangle, the normals its
    material asks for and the point its flat polygon is lit at, and the UVs and colours its
    material's texture and colour material read; None if it has no faces."""
    return _evaluated_data(obj.evaluated_get(depsgraph), obj.matrix_world, obj.name)


def _evaluated_data(evaluated, matrix_world, name) -> MeshData | None:
    """``mesh_data`` of an evaluated object drawn with ``matrix_world`` (its own, or an
    instance's); its slots are the evaluated mesh's (a realized mesh's own order)."""
    mesh = evaluated.to_mesh()
    try:
        arrays = arrays_of(mesh, name, matrix_world)
        slots = [s.material for s in evaluated.material_slots]
        data = mesh_data_of(arrays, [_settings(m) for m in slots])
        if data is not None:
            _add_texture_and_colors(data, slots, mesh, arrays)
        return data
    finally:
        evaluated.to_mesh_clear()


def _corner_uvs(mesh, name):
    layer = mesh.uv_layers.get(name) if name else next(
        (uv for uv in mesh.uv_layers if uv.active_render), None)
    if layer is None:
        raise ValueError(f"{mesh.name}: no UV map {name!r}")
    out = np.empty(len(mesh.loops) * 2, np.float32)
    layer.data.foreach_get("uv", out)
    return out.reshape(-1, 2).astype(np.float64)


def _corner_colors(mesh, name, corner_vert):
    attr = mesh.attributes[name]
    out = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", out)  # linear (a byte colour decoded from sRGB)
    out = out.reshape(-1, 4).astype(np.float64)  # RGBA: the alpha is the lit alpha's source
    return out[corner_vert] if attr.domain == "POINT" else out


def _add_texture_and_colors(data, slots, mesh, arrays):
    """Per triangle corner: the UVs of each slot's texture map and its colour-material
    colours, and flat's face colours by the slot's flat rule (what the reference samples)."""
    wanted = [(i, m) for i, m in enumerate(slots) if m is not None and m.classic_shading.use
              and (m.classic_shading.texture.use or m.classic_shading.color_material.use)]
    if not wanted:
        return
    T = len(arrays.tri_corners)
    data.uvs, data.colors, data.face_colors = np.zeros((T, 3, 2)), np.zeros((T, 3, 3)), \
        np.zeros((T, 3))
    data.alphas, data.face_alphas = np.zeros((T, 3)), np.zeros(T)
    tri_slot = np.clip(arrays.poly_material[arrays.tri_poly], 0, max(len(slots) - 1, 0))
    for i, m in wanted:
        sel = tri_slot == i
        cs = m.classic_shading
        corners = arrays.tri_corners[sel]
        if cs.texture.use:
            data.uvs[sel] = _corner_uvs(mesh, cs.texture.uv_map)[corners]
        if cs.color_material.use:
            cc = _corner_colors(mesh, cs.color_material.attribute, arrays.poly.corner_vert)
            data.colors[sel], data.alphas[sel] = cc[corners, :3], cc[corners, 3]
            face = mg.face_values(arrays, cs.flat_rule, cc)[arrays.tri_poly[sel]]
            data.face_colors[sel], data.face_alphas[sel] = face[:, :3], face[:, 3]
    if np.linalg.det(arrays.matrix_world[:3, :3]) < 0:  # the winding was reversed
        data.uvs, data.colors = data.uvs[:, ::-1], data.colors[:, ::-1]
        data.alphas = data.alphas[:, ::-1]


def scene_meshes(scene, depsgraph, view_layer=None) -> list:
    """Every mesh a render of ``view_layer`` (the depsgraph's) draws, world space: the
    rendered objects' and, each where it is drawn, every instance's (collection, Geometry
    Nodes and particle instances: the depsgraph's, with their own transforms)."""
    meshes = []
    view_layer = view_layer or depsgraph.view_layer
    rendered = render_test(view_layer)
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type == "MESH" and rendered(obj):
            data = mesh_data(obj, depsgraph)
            if data is not None:
                meshes.append(data)
    count = {}
    for inst in depsgraph.object_instances:
        if not inst.is_instance or inst.object.type != "MESH" or \
                inst.object.original.hide_render:
            continue
        parent = inst.parent.original.name if inst.parent is not None else ""
        name = f"{parent} / {inst.object.original.name}"
        count[name] = count.get(name, 0) + 1
        data = _evaluated_data(inst.object, inst.matrix_world.copy(),
                               f"{name} #{count[name]}")
        if data is not None:
            meshes.append(data)
    return meshes
