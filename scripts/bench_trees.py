"""Benchmarks of the generated trees: pruned against full, classic against Principled, and
the export of a big scene. Prints figures; asserts nothing.

    python scripts/bench_trees.py [--quick] [--out out/bench/trees.md]

1. Pruned against full ("show every term") trees, on a one-sun diffuse-only scene and on an
   eight-light scene: node counts (what renderers compile, its per-pixel part, and every
   node incl. group wrappers), EEVEE's compile of the material alone (fresh processes, Mesa's
   shader cache off: a trivial material's render first, then the first render of 8 copies
   of the classic material, each of a distinct code, minus a warm one, over 8; a constant
   Emission material as the floor) and Cycles' render time.
2. Per-pixel classic materials against Principled BSDFs under the same lights (what a user
   would otherwise pick; Cycles defaults for them), Cycles CPU, same resolution and
   samples, on a lone sphere and on a sphere and a torus on a floor.
3. Exporting a scene of 1,000 lights and 1,000 materials.

``--scaling`` runs the scaling benchmark alone (``scenes/scaling.py``): scenes of 10, 20, 40, 80
materials x 8, 16, 32, 64 lights (``--materials``, ``--lights``), 4 objects a material; the
update, one material's and one light's change, a light moved, Cycles' render; a table in
``out/bench/scaling.md``, a log-log plot ``out/bench/scaling.png`` and the fitted exponents.
"""

import functools
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader
from harness.bench_host import machine, timed
from harness.tree_counts import compiled_nodes, node_count, per_pixel_count


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_trees.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer repeats, no EEVEE")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--eevee-repeat", type=int, default=5,
                   help="fresh EEVEE processes per tree (medians)")
    p.add_argument("--out", default=None,
                   help="the report (default out/bench/trees.md, or scaling.md)")
    p.add_argument("--scaling", action="store_true",
                   help="only the scaling benchmark of many materials and lights")
    p.add_argument("--materials", default="10,20,40,80",
                   help="--scaling: material counts, comma-separated")
    p.add_argument("--lights", default="8,16,32,64",
                   help="--scaling: light counts, comma-separated")
    p.add_argument("--cells", default=None,
                   help="--scaling: only these MxL scenes (e.g. 10x8,40x32), not the grid")
    p.add_argument("--no-render", action="store_true", help="--scaling: no renders")
    p.add_argument("--eevee", action="store_true", help="--scaling: EEVEE renders too")
    p.add_argument("--renders", default=None,
                   help="--scaling: keep the renders (EXR) in this folder")
    args = p.parse_args(argv)
    try:
        grid = [(int(m), int(l)) for m in args.materials.split(",")
                for l in args.lights.split(",")]
        if args.cells:
            grid = [tuple(int(x) for x in c.split("x")) for c in args.cells.split(",")]
    except ValueError:
        p.error(f"--materials, --lights, --cells: not counts: {args.cells or args.materials}")
    if any(len(c) != 2 for c in grid) or any(m < 1 or l < 1 for m, l in grid):
        p.error("--materials, --lights, --cells: counts are at least 1 (cells: MxL)")
    args.grid = grid
    if args.out is None:
        args.out = os.path.join(classic_loader.ROOT, "out", "bench",
                                "scaling.md" if args.scaling else "trees.md")
    return args


def median_time(fn, repeat):
    return timed(fn, repeat)[0]


def _write_report(lines, out_path):
    """Print the report and write it whole (atomically) to ``out_path``."""
    text = "\n".join(lines)
    print(text)
    with classic_loader.atomic_output(out_path) as partial:
        with open(partial, "w") as f:
            f.write(text + "\n")


def all_node_count(tree, seen=None):
    """Every node of a tree and, once each, of the groups it uses: group nodes, their Group
    Input / Output nodes, reroutes and the user's kept (disconnected) nodes included; frames
    not counted. The figure this benchmark reported first."""
    seen = set() if seen is None else seen
    count = 0
    for node in tree.nodes:
        if node.bl_idname == "NodeFrame":
            continue
        count += 1
        if node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None and \
                node.node_tree.name not in seen:
            seen.add(node.node_tree.name)
            count += all_node_count(node.node_tree, seen)
    return count


WRAPPERS = ("NodeGroupInput", "NodeGroupOutput", "ShaderNodeGroup", "NodeReroute", "NodeFrame")


def node_dump(tree):
    """One line per compiled node: type (operation) and label, groups as a path."""
    lines = []
    for path, node, varying in compiled_nodes(tree):
        op = getattr(node, "operation", "")
        where = "/".join(g.node_tree.name for g in path)
        lines.append(f"{'*' if varying else ' '} {where + ': ' if where else ''}{node.bl_idname}"
                     f"{' ' + op if op else ''} {node.label!r}")
    return lines


def one_sun_scene():
    import math

    from scenes import builders as scenes

    scenes.clear()
    scenes.add_camera(resolution=(128, 128))
    mat = scenes.add_material("Matte", use=True, diffuse=(0.7, 0.5, 0.3, 1.0),
                              ambient=(0.0, 0.0, 0.0, 1.0), specular=(0.0, 0.0, 0.0, 1.0))
    scenes.add_sphere(material=mat)
    scenes.add_light("Sun", "SUN", (0, 0, 5), rotation=(math.radians(40), 0.3, 0.0),
                     specular=(0.0, 0.0, 0.0, 1.0))
    import bpy

    bpy.context.scene.classic_shading.ambient = (0.0, 0.0, 0.0, 1.0)
    return bpy.context.scene, mat


def eight_light_scene():
    import math

    from scenes import builders as scenes

    scenes.clear()
    scenes.add_camera(resolution=(128, 128))
    mat = scenes.add_material("Shiny", use=True, diffuse=(0.7, 0.3, 0.2, 1.0),
                              specular=(0.8, 0.8, 0.8, 1.0), shininess=40.0)
    scenes.add_sphere(material=mat)
    for i in range(8):
        a = 2 * math.pi * i / 8
        kind = ("POINT", "SPOT", "SUN")[i % 3]
        scenes.add_light(f"L{i}", kind, (3 * math.cos(a), -3 + math.sin(a), 1.5),
                         rotation=(math.radians(60), 0.0, a), diffuse=(0.2, 0.2, 0.2, 1.0),
                         specular=(0.3, 0.3, 0.3, 1.0), linear_attenuation=0.1,
                         spot_exponent=4.0)
    import bpy

    return bpy.context.scene, mat


def floor_scene():
    """What a user would render: the eight lights' shiny sphere beside a gold torus on a
    matte floor (each with a classic material); the Principled BSDFs' bounces count here."""
    import math

    from scenes import builders as scenes

    scene, mat = eight_light_scene()
    gold = scenes.add_material("Gold", use=True, diffuse=(0.75, 0.61, 0.23, 1.0),
                               specular=(0.63, 0.56, 0.37, 1.0), shininess=51.2)
    matte = scenes.add_material("Floor", use=True, diffuse=(0.55, 0.6, 0.65, 1.0),
                                specular=(0.0, 0.0, 0.0, 1.0))
    import bpy

    bpy.data.objects["Sphere"].location = (-0.9, 0.3, 0.0)
    scenes.add_torus("Torus", location=(1.3, 0.6, -0.55), material=gold,
                     rotation=(math.radians(60), 0.0, math.radians(20)))
    scenes.add_plane("Floor", location=(0.0, 0.0, -1.0), size=30.0, material=matte)
    return scene, mat


PRINCIPLED = {"Shiny": ((0.7, 0.3, 0.2, 1.0), 0.3, 0.0), "Gold": ((0.75, 0.61, 0.23, 1.0),
              0.3, 1.0), "Floor": ((0.55, 0.6, 0.65, 1.0), 0.6, 0.0)}


def to_principled(scene):
    """Every classic material replaced by a Principled BSDF of its colour, the lights given
    physical powers."""
    import bpy

    for obj in scene.objects:
        if obj.type != "MESH":
            continue
        for slot in obj.material_slots:
            name = slot.material.name
            principled = bpy.data.materials.new(f"Principled {name}")
            if bpy.app.version < (5, 0, 0):
                principled.use_nodes = True
            bsdf = principled.node_tree.nodes.get("Principled BSDF")
            color, roughness, metallic = PRINCIPLED[name]
            bsdf.inputs["Base Color"].default_value = color
            bsdf.inputs["Roughness"].default_value = roughness
            bsdf.inputs["Metallic"].default_value = metallic
            slot.material = principled
    for light in bpy.data.lights:
        light.energy = 100.0 if light.type != "SUN" else 2.0
    default_light_paths(scene)


def to_constant_emission(scene):
    """Every material slot given one constant Emission material; returns what was there."""
    from scenes.builders import emission_material

    constant = emission_material("Constant Emission")
    saved = []
    for obj in scene.objects:
        for slot in obj.material_slots if obj.type == "MESH" else ():
            saved.append((slot, slot.material))
            slot.material = constant
    return saved


def restore_materials(saved):
    for slot, material in saved:
        slot.material = material


def default_light_paths(scene):
    """What a user gets: Cycles' default light paths for a Principled BSDF."""
    c = scene.cycles
    c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 12, 4, 4
    c.transmission_bounces, c.volume_bounces, c.transparent_max_bounces = 12, 0, 8


EEVEE_RESOLUTION = (32, 32)  # the smallest that works: the compile does not depend on it


EEVEE_PROBE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "harness",
                           "eevee_probe.py")  # run as a file, in a fresh process
EEVEE_COPIES = 8


def eevee_compile(blend, tmp, obj_name, mat_name, copies=EEVEE_COPIES):
    """EEVEE's compile of the classic material alone, in a fresh process: a render with a
    trivial material first (the engine's, world's and shadows' fixed costs), then the first
    render with ``copies`` copies of the classic material (each a different code, see the
    probe) and a warm one. Returns (trivial render, first classic render, warm classic
    render, (first - warm) / copies) seconds, or None."""
    # Mesa keeps compiled shaders on disk by their source: the second process would find
    # them there and compile nothing
    env = dict(os.environ, MESA_SHADER_CACHE_DISABLE="true", MESA_GLSL_CACHE_DISABLE="true")
    r = subprocess.run([sys.executable, EEVEE_PROBE, blend, os.path.join(tmp, "e.png"),
                        obj_name, mat_name, str(copies),
                        os.path.dirname(os.path.abspath(__file__))],
                       capture_output=True, text=True,
                       timeout=1800, env=env)
    line = next((ln for ln in r.stdout.splitlines() if ln.startswith("EEVEE_TIMES")), None)
    if line is None:
        print(r.stdout[-2000:], r.stderr[-2000:], file=sys.stderr)
        return None
    trivial, first, warm = (float(x) for x in line.split()[1:])
    return trivial, first, warm, (first - warm) / copies


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out_path = classic_loader.check_output(args.out, "bench_trees.py")  # before any work
    classic_loader.ensure_registered()
    if args.scaling:
        return scaling(args, out_path)
    import bpy

    from classic_shading.addon import gl_io, live
    from harness import measure, render_setup

    repeat = 1 if args.quick else args.repeat
    tmp = tempfile.mkdtemp(prefix="classic_bench_")

    # 1. pruned against full
    rows = {}
    blends = {}
    for label, build in (("one sun, diffuse only", one_sun_scene),
                         ("eight lights, specular", eight_light_scene)):
        for full in (False, True):
            with live.suspended():
                scene, mat = build()
                mat.classic_shading.full_tree = full
                bpy.ops.classic_shading.update_materials()
            counts = (node_count(mat.node_tree), per_pixel_count(mat.node_tree),
                      all_node_count(mat.node_tree))
            render_setup.configure(scene, "cycles", (128, 128), 1)
            path = os.path.join(tmp, "c.exr")
            measure.render_exr(scene, path)  # warm up (scene sync)
            cycles = median_time(functools.partial(render_setup.render_to, scene, path), repeat)
            kind = "full" if full else "pruned"
            if not args.quick:
                scene.render.resolution_x, scene.render.resolution_y = EEVEE_RESOLUTION
                blend = os.path.join(tmp, f"tree_{len(blends)}.blend")
                bpy.ops.wm.save_as_mainfile(filepath=blend)
                blends[(label, kind)] = (blend, mat.name)
            rows[(label, kind)] = [counts, cycles, []]
    # EEVEE: a fresh process per measurement, the trees taken in turn so that the machine's
    # other work falls on all of them alike; medians. The floor: copies of a constant
    # Emission material instead (what any material costs to compile)
    if blends:
        blends[FLOOR] = (blends[("one sun, diffuse only", "pruned")][0], "-")
        rows[FLOOR] = [None, None, []]
    for _ in range(0 if args.quick else args.eevee_repeat):
        for key, (blend, mat_name) in blends.items():
            e = eevee_compile(blend, tmp, "Sphere", mat_name)
            if e is not None:
                rows[key][2].append(e)
    figures = {"machine": machine(), "repeat": repeat, "eevee_repeat": args.eevee_repeat,
               "trees": {key: (counts, cycles, eevee_medians(runs))
                         for key, (counts, cycles, runs) in rows.items()}}

    # 2. classic against Principled
    res, samples = (256, 256), 16
    figures["principled"] = {"resolution": res, "samples": samples, "scenes": []}
    for label, build in (("a lone 48x24 sphere", eight_light_scene),
                         ("the sphere, a torus and a floor", floor_scene)):
        with live.suspended():
            scene, _ = build()
            bpy.ops.classic_shading.update_materials()
        render_setup.configure(scene, "cycles", res, samples)
        path = os.path.join(tmp, "p.exr")
        measure.render_exr(scene, path, resolution=res, samples=samples)  # warm up
        classic = median_time(functools.partial(render_setup.render_to, scene, path), repeat)
        saved = to_constant_emission(scene)
        measure.render_exr(scene, path, resolution=res, samples=samples)  # warm up
        constant = median_time(functools.partial(render_setup.render_to, scene, path), repeat)
        restore_materials(saved)
        to_principled(scene)
        measure.render_exr(scene, path, resolution=res, samples=samples)  # warm up
        render_setup.configure(scene, "cycles", res, samples)
        default_light_paths(scene)
        physical = median_time(functools.partial(render_setup.render_to, scene, path), repeat)
        figures["principled"]["scenes"].append((label, classic, physical, constant))

    # 3. export of a big scene
    from scenes import builders as scenes

    with live.suspended():
        scenes.clear()
        scenes.add_camera()
        for i in range(1000):
            scenes.add_light(f"L{i:04d}", ("POINT", "SPOT", "SUN")[i % 3], (i % 10, i // 100, 1),
                             diffuse=(0.01, 0.01, 0.01, 1.0))
        for i in range(1000):
            mat = scenes.add_material(f"M{i:04d}", use=True, shininess=float(i % 128))
            obj = scenes.add_plane(f"P{i:04d}", location=(i % 40, i // 40, 0), size=0.5)
            obj.data.materials.append(mat)
        out = os.path.join(tmp, "big.json")
        export = median_time(lambda: gl_io.export_file(bpy.context.scene, out), repeat)
        size = os.path.getsize(out)
    figures["export"] = {"s": export, "bytes": size}
    _write_report(page(figures), out_path)


# the EEVEE floor's row: copies of a constant Emission material instead of the classic one
FLOOR = ("a constant Emission material (the floor)", "-")


def eevee_medians(runs):
    """EEVEE's figures of one tree over its processes: the medians of (trivial render, first
    classic render, warm render, compile), then the compile's min and max, the processes;
    None where EEVEE did not run."""
    if not runs:
        return None
    return tuple(statistics.median(r[i] for r in runs) for i in range(4)) + \
        (min(r[3] for r in runs), max(r[3] for r in runs), len(runs))


def _trees_section(f):
    lines = ["## Pruned against full trees", "",
             "Nodes: **compiled** = reached through links from the material's active output, "
             "into its groups (each use of a group inlined, as renderers do), group nodes, "
             "Group Input/Output nodes, reroutes and frames not counted; **per-pixel** = those "
             "of them Cycles runs at every sample (they read the shading point, depend on a "
             "node that does, or are of a kind Cycles never folds, like Vector Rotate; it folds "
             "the rest into constants); "
             "**all** = every node incl. group wrappers and the user's kept nodes, each group's "
             "nodes once (this benchmark's first count).", "",
             f"Cycles: 128x128, 1 sample, median of {f['repeat']}. EEVEE (software GL here): "
             f"{EEVEE_RESOLUTION[0]}x{EEVEE_RESOLUTION[1]}, 1 sample, a fresh process per "
             "measurement: a render with a trivial Emission material on "
             f"{EEVEE_COPIES} small spheres first (the engine, world, shadows and objects), "
             f"then the first render with {EEVEE_COPIES} copies of the classic material on "
             "them (EEVEE shares one shader between materials of the same code, so copy k "
             "feeds its Emission strength through k + 1 Math nodes), then a warm one; "
             f"**compile = (first - warm) / {EEVEE_COPIES}**, per material; medians of "
             f"{f['eevee_repeat']} processes per tree (min..max of the compile beside it).", "",
             "| scene | tree | compiled nodes | per-pixel nodes | all nodes incl. group "
             "wrappers and kept user nodes | Cycles render s | EEVEE trivial render s | "
             "EEVEE first classic render s | EEVEE warm render s | EEVEE compile s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    trees = f["trees"]
    for (label, kind), (counts, cycles, e) in trees.items():
        e = ("not run (--quick)",) * 4 if e is None else \
            tuple(f"{x:.2f}" for x in e[:3]) + (f"**{e[3]:.2f}** ({e[4]:.2f}..{e[5]:.2f})",)
        c = ("2 (Emission, Output)",) + ("",) * 3 if counts is None else \
            (counts[0], counts[1], counts[2], f"{cycles:.3f}")
        lines.append(f"| {label} | {kind} | {' | '.join(str(x) for x in c)} | "
                     f"{' | '.join(e)} |")
    for label in ("one sun, diffuse only", "eight lights, specular"):
        pruned, full = trees[(label, "pruned")][0], trees[(label, "full")][0]
        ep, ef = trees[(label, "pruned")][2], trees[(label, "full")][2]
        ratio = f"EEVEE compile {ep[3]:.2f} s against {ef[3]:.2f} s: " \
            f"{ef[3] / max(ep[3], 1e-9):.2f}x faster" if ep and ef else "EEVEE not run"
        floor = trees[FLOOR][2] if ep and ef else None
        if floor:
            ratio += f" (above the constant Emission material's {floor[3]:.2f} s: " \
                f"{ef[3] - floor[3]:.2f} s against {ep[3] - floor[3]:.2f} s)"
        lines.append(f"\n{label}: pruned / full compiled nodes {pruned[0]} / {full[0]} = "
                     f"**{pruned[0] / full[0]:.2f}**; per-pixel {pruned[1]} / {full[1]} = "
                     f"{pruned[1] / full[1]:.2f}; all nodes {pruned[2]} / {full[2]} = "
                     f"{pruned[2] / full[2]:.2f}; {ratio}.")
    return lines + [""]


def _principled_section(f):
    res, samples = f["resolution"], f["samples"]
    lines = ["## Per-pixel classic material against a Principled BSDF", "",
             f"{res[0]}x{res[1]}, {samples} samples, Cycles CPU, median of {f['repeat']}; the "
             "Principled BSDFs with Cycles' default light paths (12 bounces, 4 diffuse, "
             "4 glossy), the classic materials with none (they are emission). Eight lights "
             "(3 points, 3 spots, 2 suns); Principled lights of 100 W (suns 2).", "",
             "The last two columns are the floor: every material a constant Emission shader "
             "(Cycles' fixed costs: scene sync, BVH, camera rays, film, the EXR), and the "
             "most any classic tree could gain against Principled.", "",
             "| scene | classic per-pixel s | Principled BSDF s | classic faster by | "
             "constant Emission s | Principled / constant Emission |",
             "|---|---|---|---|---|---|"]
    for label, classic, physical, constant in f["scenes"]:
        lines.append(f"| {label} | {classic:.3f} | {physical:.3f} | "
                     f"**{physical / classic:.1f}x** | {constant:.3f} | "
                     f"{physical / constant:.1f}x |")
    return lines + [""]


def page(f):
    """The report's Markdown lines from the figures ``main`` measured: "trees" {(scene,
    pruned or full): (node counts, Cycles s, ``eevee_medians``)}, "principled" (each scene's
    classic, Principled and constant Emission seconds), "export" (seconds, bytes)."""
    lines = ["# Classic Shading: tree benchmarks", "", f"Machine: {f['machine']}.", ""]
    lines += _trees_section(f)
    lines += _principled_section(dict(f["principled"], repeat=f["repeat"]))
    lines += ["## Export of 1,000 lights and 1,000 materials", "",
              f"`gl_io.export_file` (gather, validate, document, JSON, atomic write): "
              f"**{f['export']['s']:.2f} s** (median of {f['repeat']}), "
              f"{f['export']['bytes'] / 1e6:.1f} MB.", ""]
    return lines


def scaling(args, out_path):
    """The scaling benchmark (``scenes/scaling.py``): every scene of the grid, the table, the plot
    beside the report, the fitted exponents."""
    from scenes import scaling as _scaling

    rows = []
    if args.renders:
        os.makedirs(args.renders, exist_ok=True)
    for m, l in args.grid:
        t = time.perf_counter()
        row = _scaling.measure_cell(m, l, render=not args.no_render, eevee=args.eevee,
                                    renders_dir=args.renders, moves=5 if args.quick else 15)
        rows.append(row)
        print(f"{m} materials x {l} lights: update {row['update']:.2f} s "
              f"(scene {time.perf_counter() - t:.0f} s)", file=sys.stderr, flush=True)
    png = os.path.splitext(out_path)[0] + ".png"
    _scaling.plot(rows, png)
    lines = ["# Classic Shading: scaling with materials and lights", "",
             f"Machine: {machine()}. Checkout: {classic_loader.ROOT}.", "",
             "Scenes of `_scaling.build`: 4 small UV spheres (12x6) a material, per-pixel "
             "classic materials with specular, lights cycling point / spot / sun. update = "
             "`classic_shading.update_materials(scope='ALL')` on the fresh scene; a change = "
             "setting the property (background mode refreshes at once); light moved = "
             "`view_layer.update()` after moving one light, evaluated alone (the refresh "
             "held back) and with the automatic refresh; medians of the moves (15, 5 with "
             "`--quick`), after one move unmeasured; then the same with one material "
             "switched to Gouraud (its objects lit by the modifier). Cycles: 96x96, "
             "1 sample, the first render (scene sync, shader compile) and a second.", ""]
    lines += _scaling.table(rows)
    lines += ["", "Fitted exponents (least squares on log t):", ""] + _scaling.exponents(rows)
    lines += ["", f"Plot: `{os.path.basename(png)}`, log-log, time against materials x "
              f"lights; {_scaling.legend()}.", ""]
    _write_report(lines, out_path)


if __name__ == "__main__":
    classic_loader.run_main(main)
