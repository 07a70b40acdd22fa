"""Reading a mesh object's evaluated mesh into numpy (``foreach_get`` only: fast, and it
never invalidates Blender's cached normals)."""

from __future__ import annotations

import numpy as np

from ..lighting.mesh_geometry import MeshArrays, PolyMesh


class MeshReadError(ValueError):
    pass


def _get(collection, attr, width, dtype):
    out = np.empty(len(collection) * width, dtype=dtype)
    if len(collection):
        collection.foreach_get(attr, out)
    return out.reshape(-1, width) if width > 1 else out


def arrays_of(mesh, name, matrix_world) -> MeshArrays:
    """MeshArrays of a bpy Mesh (already evaluated)."""
    pos = mesh.attributes.get("position")
    if pos is not None and pos.domain == "POINT" and pos.data_type == "FLOAT_VECTOR":
        co = _get(pos.data, "vector", 3, np.float32)
    else:
        co = _get(mesh.vertices, "co", 3, np.float32)
    loop_start = _get(mesh.polygons, "loop_start", 1, np.int64)
    loop_total = _get(mesh.polygons, "loop_total", 1, np.int64)
    corner_vert = _get(mesh.loops, "vertex_index", 1, np.int64)
    poly_material = _get(mesh.polygons, "material_index", 1, np.int64)
    corner_normals = _get(mesh.corner_normals, "vector", 3, np.float32) \
        if len(mesh.loops) else np.zeros((0, 3), np.float32)
    mesh.calc_loop_triangles()
    tri_corners = _get(mesh.loop_triangles, "loops", 3, np.int64).reshape(-1, 3)
    tri_poly = _get(mesh.loop_triangles, "polygon_index", 1, np.int64)
    return MeshArrays(
        name=name,
        poly=PolyMesh(co.astype(np.float64), loop_start, loop_total, corner_vert),
        corner_normals=corner_normals.astype(np.float64),
        poly_material=poly_material,
        tri_corners=tri_corners,
        tri_poly=tri_poly,
        matrix_world=np.array(matrix_world, dtype=np.float64),
    )


def read_evaluated(obj, depsgraph) -> MeshArrays:
    """The object's mesh as it renders (modifiers applied), object space."""
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return arrays_of(mesh, obj.name, obj.matrix_world)
    finally:
        evaluated.to_mesh_clear()
