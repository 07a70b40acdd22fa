"""What stored per-pixel normals and per-instance lighting cost. Prints figures; asserts
nothing.

    python scripts/bench_instances.py [--vertices 250000] [--instances 1,8,32] [--repeat 5]

1. Per-pixel on stored normals (``classic_shading_normal``): a smooth UV sphere of about
   ``--vertices`` vertices, per-pixel: the modifier's evaluation (the mesh re-evaluated, the
   median of ``--repeat`` edits), against the same object without the modifier; what it stores
   (bytes); the nodes it adds to the material tree and to the modifier's.
2. Collection instances of a Gouraud mesh (a 16,000-vertex sphere), 1 to 32 instancers: the
   update that makes their helpers, a light moved (the depsgraph re-evaluated: every helper
   lights its realized copy), the vertices realized; against as many real copies (linked
   duplicates, each with its own modifier), which cost the same per drawn mesh.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader
from harness.bench_host import machine, timed


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_instances.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_argument("--vertices", type=int, default=250_000,
                   help="section 1: the sphere's vertices (about)")
    p.add_argument("--instances", default="1,8,32",
                   help="section 2: instancer counts, comma-separated")
    p.add_argument("--repeat", type=int, default=5)
    return p.parse_args(argv)


def _sphere(name, vertices, material):
    import math

    import bpy

    import bmesh

    rings = max(4, int(math.sqrt(vertices / 2)))
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=2 * rings, v_segments=rings, radius=0.5)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    mesh.materials.append(material)
    return mesh


def _evaluation(obj, repeat):
    """Median seconds (wall clock, CPU) of the object's re-evaluation after an edit of its
    mesh (every vertex moved a little, back and forth), the automatic refresh held back."""
    import bpy

    import numpy as np

    from classic_shading.addon.refresh import refresh_guard

    mesh = obj.data
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    sign = [1.0]

    def once():
        sign[0] = -sign[0]
        mesh.vertices.foreach_set("co", co * (1.0 + 1e-3 * sign[0]))
        mesh.update()
        bpy.context.view_layer.update()

    with refresh_guard.suspended():
        once()
        wall, _, cpu = timed(once, repeat)
        return wall, cpu


def stored_normals(vertices, repeat):
    import bpy

    from classic_shading.addon.modifier import shading_modifier
    from classic_shading.addon.refresh import bake, update
    from scenes import builders

    builders.clear()
    scene = bpy.context.scene
    builders.add_camera()
    builders.add_light("Sun", "SUN", (0.0, 0.0, 5.0))
    mat = builders.add_material("Pixel", use=True, mode="PIXEL")
    obj = bpy.data.objects.new("Sphere", _sphere("Sphere", vertices, mat))
    scene.collection.objects.link(obj)
    update.update_materials(scene)
    mod = obj.modifiers[shading_modifier.MODIFIER]
    with_modifier = _evaluation(obj, repeat)
    mod.show_viewport = False
    without = _evaluation(obj, repeat)
    mod.show_viewport = True
    bpy.context.view_layer.update()
    mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    attr = mesh.attributes[bake.NORMAL]
    from classic_shading.node_groups.node_backend import generated

    tree_nodes = [n for n in mat.node_tree.nodes if generated(n)]
    return {"vertices": len(mesh.vertices), "corners": len(mesh.loops), "repeat": repeat,
            "with_modifier": with_modifier, "without": without, "domain": attr.domain,
            "stored": len(attr.data), "tree_nodes": len(tree_nodes),
            "modifier_nodes": len(mod.node_group.nodes)}


def print_stored_normals(f):
    """Section 1 printed from ``stored_normals``' figures."""
    w, wo = f["with_modifier"], f["without"]
    print(f"\n1. Per-pixel on stored normals: {f['vertices']:,} vertices, "
          f"{f['corners']:,} corners")
    print(f"   a mesh edit re-evaluated: {w[0] * 1e3:.1f} ms (CPU {w[1] * 1e3:.1f}) with the "
          f"modifier, {wo[0] * 1e3:.1f} ms (CPU {wo[1] * 1e3:.1f}) without it (medians of "
          f"{f['repeat']})")
    print(f"   stored: {f['domain'].lower()} domain, {f['stored']:,} x 12 bytes = "
          f"{f['stored'] * 12 / 2 ** 20:.1f} MiB")
    print(f"   nodes: material tree {f['tree_nodes']} (11 of them the stored normal and its "
          f"fallback), modifier tree {f['modifier_nodes']}")


def instanced(counts, repeat):
    import math
    import time

    import bpy

    from classic_shading.addon.modifier import instances
    from classic_shading.addon.refresh import refresh_guard, update
    from scenes import builders

    rows = []
    for count in counts:
        row = []
        for kind in ("helpers", "copies"):
            builders.clear()
            scene = bpy.context.scene
            builders.add_camera()
            light = builders.add_light("Point", "POINT", (2.0, -3.0, 2.0))
            mat = builders.add_material("Hide", use=True, mode="GOURAUD")
            with refresh_guard.suspended():
                mesh = _sphere("Cow", 16_000, mat)
                kit = bpy.data.collections.new("Kit")
                scene.collection.children.link(kit)
                kit.objects.link(bpy.data.objects.new("Cow", mesh))
                bpy.context.view_layer.layer_collection.children["Kit"].exclude = True
                side = max(1, math.ceil(math.sqrt(count)))
                for i in range(count):
                    if kind == "helpers":
                        obj = bpy.data.objects.new(f"Instance {i}", None)
                        obj.instance_type, obj.instance_collection = "COLLECTION", kit
                    else:
                        obj = bpy.data.objects.new(f"Copy {i}", mesh)
                    obj.location = (i % side, 0.0, i // side)
                    obj.rotation_euler.z = 0.3 * i
                    scene.collection.objects.link(obj)
                bpy.context.view_layer.update()
            t0 = time.perf_counter()
            update.update_materials(scene)
            made = time.perf_counter() - t0

            def move(light=light):
                light.location.x += 0.01
                bpy.context.view_layer.update()

            with refresh_guard.suspended():
                move()
                moved = timed(move, repeat)[2]  # CPU: less disturbed by the machine's load
            dg = bpy.context.evaluated_depsgraph_get()
            realized = sum(len(o.evaluated_get(dg).data.vertices) for o in scene.objects
                           if instances.is_helper(o))
            row += [made, moved * 1e3] + ([realized] if kind == "helpers" else [])
        rows.append((count, *row))
    return rows


def print_instanced(rows):
    """Section 2 printed from ``instanced``' rows: (drawn, helpers' update s, light moved CPU
    ms, realized vertices, copies' update s, light moved CPU ms)."""
    print("\n2. Collection instances of a Gouraud mesh (helpers) against real copies")
    print("   | drawn | helpers: update s | light moved, CPU ms | realized vertices | copies: "
          "update s | light moved, CPU ms |")
    print("   |---|---|---|---|---|---|")
    for count, *row in rows:
        print(f"   | {count} | {row[0]:.2f} | {row[1]:.1f} | {row[2]:,} | {row[3]:.2f} | "
              f"{row[4]:.1f} |")


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    classic_loader.ensure_registered()
    print(f"Machine: {machine()}")
    print_stored_normals(stored_normals(args.vertices, args.repeat))
    print_instanced(instanced([int(c) for c in args.instances.split(",")], args.repeat))


if __name__ == "__main__":
    classic_loader.run_main(main)
