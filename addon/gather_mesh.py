"""Reading rendered meshes as world-space triangle soups for the reference renderer."""

from __future__ import annotations

import numpy as np

from .gather import renders
from .lighting import mesh_geometry as mg
from .lighting.reference import MeshData
from .mesh_read import read_evaluated


def _settings(slot_material):
    if slot_material is None or not slot_material.classic_shading.use:
        return None
    cs = slot_material.classic_shading
    return slot_material.name, cs.vertex_normals, cs.flat_rule


def mesh_data(obj, depsgraph) -> MeshData | None:
    """The evaluated mesh of ``obj`` in world space with, per triangle, the normals its
    material asks for and the point its flat polygon is lit at; None if it has no faces."""
    arrays = read_evaluated(obj, depsgraph)
    return mesh_data_of(arrays, [_settings(s.material) for s in obj.material_slots])


def mesh_data_of(arrays, slots) -> MeshData | None:
    """``slots``: per material slot, (material name, normal method, flat rule) or None."""
    T = len(arrays.tri_corners)
    if T == 0:
        return None
    M = arrays.matrix_world
    world = mg.transform_points(M, arrays.poly.positions)
    tri_slot = arrays.poly_material[arrays.tri_poly] if len(slots) else np.zeros(T, np.int64)
    tri_slot = np.clip(tri_slot, 0, max(len(slots) - 1, 0))
    names, index = [], np.full(max(len(slots), 1), -1, dtype=np.int64)
    normals = np.zeros((T, 3, 3))
    face_points = np.zeros((T, 3))
    face_normals = np.zeros((T, 3))
    methods = {}
    for i, s in enumerate(slots):
        if s is None:
            continue
        name, method, rule = s
        index[i] = len(names)
        names.append(name)
        sel = tri_slot == i
        if not sel.any():
            continue
        if method not in methods:
            methods[method] = mg.corner_normals_by(arrays, method)
        cn = methods[method]
        normals[sel] = mg.transform_normals(M, cn[arrays.tri_corners[sel]].reshape(-1, 3)) \
            .reshape(-1, 3, 3)
        fp, fn = mg.flat_points(arrays, rule, cn)
        face_points[sel] = mg.transform_points(M, fp[arrays.tri_poly[sel]])
        face_normals[sel] = mg.transform_normals(M, fn[arrays.tri_poly[sel]])
    corners = world[arrays.poly.corner_vert[arrays.tri_corners]]
    if np.linalg.det(M[:3, :3]) < 0:  # a mirroring transform reverses the winding
        corners, normals = corners[:, ::-1], normals[:, ::-1]
    mat = index[tri_slot] if len(slots) else np.full(T, -1, dtype=np.int64)
    return MeshData(arrays.name, corners, normals, mat, names, face_points, face_normals)


def scene_meshes(scene, depsgraph, view_layer=None) -> list:
    meshes = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type == "MESH" and renders(obj, view_layer):
            data = mesh_data(obj, depsgraph)
            if data is not None:
                meshes.append(data)
    return meshes
