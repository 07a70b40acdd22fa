"""Colours stored on a mesh against independent references: per vertex and per corner from
tests/core_reference.py (float64, the specification), the modifier's attributes against
the numpy core; TOL32 bounds the modifier's float32 (for the modifier and live-update tests)."""

import numpy as np

import core_reference
from classic_shading.addon.lighting.vertex_lighting import light_points
from classic_shading.addon.refresh import bake
from classic_shading.addon.scene import gather, mesh_read
from scenes import builders as scenes

TOL32 = 1e-5


def reference_colors(bpy, obj):
    """Per vertex, float64: core_reference.color at the evaluated world positions and unit
    world normals (Blender's vertex normals through the inverse transpose)."""
    dg = bpy.context.evaluated_depsgraph_get()
    state = gather.gather(bpy.context.scene).state
    mesh = obj.evaluated_get(dg).data
    V = len(mesh.vertices)
    co, vn = np.empty(V * 3, np.float32), np.empty(V * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    mesh.vertex_normals.foreach_get("vector", vn)
    M = np.array(obj.matrix_world, dtype=np.float64)
    P = co.reshape(-1, 3).astype(np.float64) @ M[:3, :3].T + M[:3, 3]
    n = vn.reshape(-1, 3).astype(np.float64) @ np.linalg.inv(M[:3, :3])
    n /= np.linalg.norm(n, axis=1)[:, None]
    mat = state.material(obj.material_slots[0].material.name)
    return np.array([core_reference.color(state, mat, p, q) for p, q in zip(P, n)])


def corner_reference(bpy, obj):
    dg = bpy.context.evaluated_depsgraph_get()
    state = gather.gather(bpy.context.scene).state
    mesh = obj.evaluated_get(dg).data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    corner_vert = np.empty(len(mesh.loops), np.int32)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    cn = np.empty(len(mesh.loops) * 3, np.float32)
    mesh.corner_normals.foreach_get("vector", cn)
    M = np.array(obj.matrix_world, dtype=np.float64)
    P = co.reshape(-1, 3).astype(np.float64)[corner_vert] @ M[:3, :3].T + M[:3, 3]
    n = cn.reshape(-1, 3).astype(np.float64) @ np.linalg.inv(M[:3, :3])
    n /= np.linalg.norm(n, axis=1)[:, None]
    mat = state.material(obj.material_slots[0].material.name)
    return np.array([core_reference.color(state, mat, p, q) for p, q in zip(P, n)])


def stored(bpy, obj):
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    attr = mesh.attributes[bake.GOURAUD]
    out = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", out)
    return attr.domain, out.reshape(-1, 4)[:, :3]


def faceted_scene(bpy):
    """The coarse Gouraud sphere (smooth: the modifier's) beside a copy whose every third
    edge is sharp (split normals), under a Point light animated from frame 1 to 5."""
    scene = scenes.coarse_sphere_scene("GOURAUD")
    sphere = bpy.data.objects["Sphere"]
    faceted = bpy.data.objects.new("Faceted", sphere.data.copy())
    scene.collection.objects.link(faceted)
    faceted.location = (1.4, 0.5, 0.0)
    sharp = faceted.data.attributes.new("sharp_edge", "BOOLEAN", "EDGE")
    sharp.data.foreach_set("value", [i % 3 == 0 for i in range(len(faceted.data.edges))])
    faceted.data.update()
    point = bpy.data.objects["Point"]
    point.keyframe_insert("location", frame=1)
    point.location.x -= 3.0
    point.keyframe_insert("location", frame=5)
    scene.frame_set(1)
    bpy.ops.classic_shading.update_materials()
    return scene, sphere, faceted


def check_against_numpy(bpy, obj, label):
    mesh = evaluated(bpy, obj)
    lm = bpy.context.scene.classic_shading
    worst = {}
    for dtype in (np.float32, np.float64):
        lit = numpy_vertex_colors(bpy, obj, dtype)
        expected = {bake.GOURAUD: lit.front, bake.GOURAUD_BACK: lit.back,
                    bake.GOURAUD_SPECULAR: lit.specular,
                    bake.GOURAUD_BACK_SPECULAR: lit.back_specular}
        for name, ref in expected.items():
            if ref is None:
                assert name not in mesh.attributes, name
                continue
            domain, got = values(mesh, name)
            assert domain == "POINT"
            assert np.isfinite(got).all(), name
            assert np.all(got[:, 3] == 1.0)
            err = float(np.abs(got[:, :3] - ref).max())
            worst[(name, np.dtype(dtype).name)] = err
            assert err <= TOL32, (label, name, dtype, err)
    print(f"\n{label} (two_side={lm.two_side}, {lm.color_control}, local_viewer="
          f"{lm.local_viewer}, clamp={lm.clamp}): modifier vs numpy, worst per vertex: "
          + ", ".join(f"{n[0].replace('classic_shading_', '')}/{n[1]} {e:.2g}"
                      for n, e in worst.items()))
    return worst


def evaluated(bpy, obj):
    return obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data


def values(mesh, name):
    attr = mesh.attributes[name]
    width = 4 if attr.data_type == "FLOAT_COLOR" else 3
    out = np.empty(len(attr.data) * width, np.float32)
    attr.data.foreach_get("color" if width == 4 else "vector", out)
    return attr.domain, out.reshape(-1, width)


def numpy_vertex_colors(bpy, obj, dtype):
    """The bake's per-vertex lighting of ``obj``'s evaluated mesh (any topology), by
    ``light_points`` with Blender's vertex normals: what VertexBake computes."""
    dg = bpy.context.evaluated_depsgraph_get()
    state = gather.gather(bpy.context.scene).state
    arrays = mesh_read.read_evaluated(obj, dg)
    normals = np.zeros_like(arrays.poly.positions)
    normals[arrays.poly.corner_vert] = arrays.corner_normals
    material = state.material(obj.material_slots[0].material.name)
    return light_points(state, material, arrays.poly.positions.astype(dtype),
                        normals.astype(dtype), dtype=dtype, matrix=arrays.matrix_world)
