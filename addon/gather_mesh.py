"""Reading rendered meshes as world-space triangle soups for the reference renderer."""

from __future__ import annotations

import numpy as np

from .gather import renders
from .lighting.reference import MeshData


def _array(collection, attr, width, dtype=np.float64):
    out = np.empty(len(collection) * width, dtype=np.float32 if dtype == np.float64 else dtype)
    collection.foreach_get(attr, out)
    return out.reshape(-1, width).astype(dtype)


def mesh_data(obj, depsgraph) -> MeshData | None:
    """The evaluated mesh of ``obj`` (modifiers applied) in world space, or None if empty."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        mesh.calc_loop_triangles()
        if len(mesh.loop_triangles) == 0:
            return None
        co = _array(mesh.vertices, "co", 3)
        tri_verts = _array(mesh.loop_triangles, "vertices", 3, np.int64)
        tri_loops = _array(mesh.loop_triangles, "loops", 3, np.int64)
        tri_mat = _array(mesh.loop_triangles, "material_index", 1, np.int64)[:, 0]
        corner_n = _array(mesh.corner_normals, "vector", 3)
    finally:
        evaluated.to_mesh_clear()
    M = np.array(obj.matrix_world, dtype=np.float64)
    world = co @ M[:3, :3].T + M[:3, 3]
    normal_matrix = np.linalg.inv(M[:3, :3]).T
    n = corner_n @ normal_matrix.T
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    corners = world[tri_verts]
    normals = n[tri_loops]
    if np.linalg.det(M[:3, :3]) < 0:  # a mirroring transform reverses the winding
        corners = corners[:, ::-1]
        normals = normals[:, ::-1]
    names = []
    index = np.full(len(obj.material_slots), -1, dtype=np.int64)
    for i, slot in enumerate(obj.material_slots):
        if slot.material is not None and slot.material.classic_shading.use:
            index[i] = len(names)
            names.append(slot.material.name)
    mat = index[np.clip(tri_mat, 0, len(index) - 1)] if len(index) else \
        np.full(len(tri_mat), -1, dtype=np.int64)
    return MeshData(obj.name, corners, normals, mat, names)


def scene_meshes(scene, depsgraph, view_layer=None) -> list:
    meshes = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type == "MESH" and renders(obj, view_layer):
            data = mesh_data(obj, depsgraph)
            if data is not None:
                meshes.append(data)
    return meshes
