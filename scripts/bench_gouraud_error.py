"""Benchmark ``classic_shading.gouraud_error`` (Measure Gouraud Error) on meshes of real sizes.

    python scripts/bench_gouraud_error.py [--meshes cow bunny] [--obj FILE.obj ...]
        [--code CHECKOUT] [--repeat N]

Each mesh is a smooth, bumpy sphere (a UV sphere whose radius varies, so that the normals do
as on a scan): ``cow`` has 2,928 faces (5,734 triangles), ``bunny`` 69,168 triangles (the
scanned Stanford bunny has 69,451); ``--obj`` adds any OBJ file (Blender's importer, smooth
shaded, scaled to the sphere's size). The scene: a teapots.c gold material (shininess 51.2),
a sun and a point light with specular, local viewer, the camera 6 units away, the default
error budget 0.01. Printed per mesh: faces, triangles, the operator's wall-clock and CPU
seconds (``bpy.ops.classic_shading.gouraud_error()``, headless: the whole measurement, the
advice included), faces and triangles a second, the search alone (the per-triangle estimate,
``gouraud_error.mesh_triangle_errors``) and what the advice found.

``--code CHECKOUT`` loads another checkout of the extension instead of this one (for the
figure before a change: ``--code /work/main``); the meshes and the scene are the same. Figures
only: nothing is asserted. Other work on the machine slows the wall clock: the load average
is printed beside it, and the CPU time (all threads of the process) is less disturbed.
"""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader

MESHES = {"cow": (61, 48), "bunny": (264, 132)}  # UV sphere segments, rings
GOLD = dict(ambient=(0.24725, 0.1995, 0.0745, 1.0), diffuse=(0.75164, 0.60648, 0.22648, 1.0),
            specular=(0.628281, 0.555802, 0.366065, 1.0), shininess=51.2)


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_gouraud_error.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_argument("--meshes", nargs="*", choices=tuple(MESHES), default=list(MESHES),
                   help="the built-in meshes to measure (default: all)")
    p.add_argument("--obj", nargs="+", default=[], metavar="FILE",
                   help="OBJ files to measure as well")
    p.add_argument("--code", metavar="CHECKOUT",
                   help="load the extension from this checkout (default: this one)")
    p.add_argument("--repeat", type=int, default=1, metavar="N",
                   help="timed runs of the operator per mesh (the median is printed)")
    args = p.parse_args(argv)
    for path in args.obj:
        if not os.path.isfile(path):
            p.error(f"--obj {path}: no such file")
    if args.code and not os.path.isfile(os.path.join(args.code, "blender_manifest.toml")):
        p.error(f"--code {args.code}: not a checkout of the extension (no blender_manifest.toml)")
    if args.repeat < 1:
        p.error(f"--repeat must be at least 1, not {args.repeat}")
    return args


def bumpy_sphere(name, segments, rings, material):
    """A smooth UV sphere whose radius varies by a few percent (deterministic)."""
    import numpy as np

    from scenes import builders as scenes

    obj = scenes.add_sphere(name, segments=segments, rings=rings, material=material)
    mesh = obj.data
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    x, y, z = co.T
    r = 1.0 + 0.04 * np.sin(5 * x + 1) * np.sin(7 * y + 2) * np.sin(6 * z + 3) \
        + 0.01 * np.sin(23 * x) * np.sin(19 * y + 1) * np.sin(29 * z + 2)
    mesh.vertices.foreach_set("co", (co * r[:, None]).ravel())
    mesh.update()
    return obj


def imported(path, material):
    """An OBJ through Blender's importer, smooth shaded, centred and scaled to radius 1."""
    import bpy

    import numpy as np

    before = set(bpy.data.objects)
    bpy.ops.wm.obj_import(filepath=path)
    objs = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    if len(objs) != 1:
        raise SystemExit(f"bench_gouraud_error.py: error: {path}: {len(objs)} meshes, "
                         "not one")
    obj = objs[0]
    mesh = obj.data
    co = np.empty(len(mesh.vertices) * 3)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    co = (co - (co.max(0) + co.min(0)) / 2) / (np.linalg.norm(co.max(0) - co.min(0)) / 2)
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.update()
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    obj.location, obj.rotation_euler, obj.scale = (0, 0, 0), (0, 0, 0), (1, 1, 1)
    mesh.materials.clear()
    mesh.materials.append(material)
    return obj


def scene(make):
    """An empty scene with the camera, lights and gold material; ``make(material)`` adds the
    mesh."""
    import bpy

    from scenes import builders as scenes

    scenes.clear()
    scenes.add_camera(location=(0.0, -6.0, 0.0), lens=50.0, resolution=(160, 160))
    gold = scenes.add_material("Gold", use=True, mode="GOURAUD", **GOLD)
    obj = make(gold)
    scenes.add_light("Point", "POINT", (-3.0, -5.0, 3.0), diffuse=(0.9, 0.9, 0.9, 1.0),
                     specular=(1.0, 1.0, 1.0, 1.0))
    scenes.add_light("Sun", "SUN", (0.0, 0.0, 0.0), rotation=(math.radians(40), 0.0,
                                                              math.radians(-30)),
                     diffuse=(0.4, 0.4, 0.45, 1.0), specular=(0.6, 0.6, 0.6, 1.0))
    bpy.context.scene.classic_shading.local_viewer = True
    bpy.ops.classic_shading.update_materials()
    return obj


def measure(obj, repeat):
    """The operator's figures on ``obj``'s scene, and the search alone."""
    import statistics

    import bpy

    from classic_shading.addon.lighting import gouraud_error
    from classic_shading.addon.scene import gather, gather_mesh

    runs = []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        assert bpy.ops.classic_shading.gouraud_error() == {"FINISHED"}
        runs.append((time.perf_counter() - w, time.process_time() - c))
    wall, cpu = statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)
    line = bpy.context.scene["classic_shading_gouraud_advice"]
    bpy.context.view_layer.update()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    state = gather.gather(bpy.context.scene).state
    data = gather_mesh.mesh_data(obj, depsgraph)
    w = time.perf_counter()
    gouraud_error.mesh_triangle_errors(state, data)
    search = time.perf_counter() - w
    return dict(faces=len(obj.data.polygons), triangles=len(data.corners), wall=wall, cpu=cpu,
                search=search, line=line)


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    if args.code:
        classic_loader.ROOT = os.path.abspath(args.code)
    classic_loader.ensure_registered()
    from classic_shading.addon.refresh import live
    from harness.bench_host import machine

    code = classic_loader.ROOT
    cases = [(name, lambda m, s=MESHES[name], n=name: bumpy_sphere(n, *s, m))
             for name in args.meshes]
    cases += [(os.path.basename(p), lambda m, p=p: imported(p, m)) for p in args.obj]
    print(f"bench_gouraud_error.py: code {code}; {machine()}")
    print("| mesh | faces | triangles | operator s (wall) | CPU s | faces/s | triangles/s | "
          "search alone s | load (1 min) | the operator's line |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    with live.suspended():
        for name, make in cases:
            obj = scene(make)
            r = measure(obj, args.repeat)
            print(f"| {name} | {r['faces']:,} | {r['triangles']:,} | {r['wall']:.2f} | "
                  f"{r['cpu']:.2f} | {r['faces'] / r['wall']:,.0f} | "
                  f"{r['triangles'] / r['wall']:,.0f} | {r['search']:.2f} | "
                  f"{os.getloadavg()[0]:.2f} | {r['line']} |", flush=True)


if __name__ == "__main__":
    classic_loader.run_main(main)
