"""Benchmarks of the generated trees: pruned against full, classic against Principled, and
the export of a big scene. Prints figures; asserts nothing.

    python scripts/bench_trees.py [--quick] [--out out/bench/trees.md]

1. Pruned against full ("show every term") trees, on a one-sun diffuse-only scene and on an
   eight-light scene: node count (the material's nodes plus those inside the groups it
   uses), EEVEE's first-compile time (a fresh process per tree: its first render minus its
   second) and Cycles' render time.
2. A per-pixel classic material against a Principled BSDF under the same lights (what a user
   would otherwise pick; Cycles defaults for it), Cycles CPU, same resolution and samples.
3. Exporting a scene of 1,000 lights and 1,000 materials.
"""

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import classic_loader  # noqa: E402


def parse(argv):
    p = argparse.ArgumentParser(prog="bench_trees.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer repeats, no EEVEE")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--out", default=os.path.join(classic_loader.ROOT, "out", "bench",
                                                 "trees.md"))
    return p.parse_args(argv)


def machine():
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            model = next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import bpy

    return f"{model}, {os.cpu_count()} cores, bpy {bpy.app.version_string}"


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def node_count(tree, seen=None):
    """Nodes of a tree and, once each, of the groups it uses (frames not counted)."""
    seen = set() if seen is None else seen
    count = 0
    for node in tree.nodes:
        if node.bl_idname == "NodeFrame":
            continue
        count += 1
        if node.bl_idname == "ShaderNodeGroup" and node.node_tree is not None and \
                node.node_tree.name not in seen:
            seen.add(node.node_tree.name)
            count += node_count(node.node_tree, seen)
    return count


def one_sun_scene():
    import math

    import scenes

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

    import scenes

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


EEVEE_PROBE = textwrap.dedent("""
    import os, sys, time
    import bpy
    bpy.ops.wm.open_mainfile(filepath=sys.argv[1], load_ui=False)
    scene = bpy.context.scene
    scene.render.engine = "BLENDER_EEVEE_NEXT" if bpy.app.version < (5, 0, 0) else "BLENDER_EEVEE"
    scene.eevee.taa_render_samples = 1
    scene.render.filepath = sys.argv[2]
    times = []
    for _ in range(2):
        t = time.perf_counter()
        bpy.ops.render.render(write_still=True)
        times.append(time.perf_counter() - t)
    print(f"EEVEE_TIMES {times[0]} {times[1]}")
    sys.stdout.flush()
    os._exit(0)
""")


def eevee_compile(blend, tmp):
    """(first render, second render, first - second) seconds in a fresh process."""
    r = subprocess.run([sys.executable, "-c", EEVEE_PROBE, blend, os.path.join(tmp, "e.png")],
                       capture_output=True, text=True, timeout=1800)
    line = next((ln for ln in r.stdout.splitlines() if ln.startswith("EEVEE_TIMES")), None)
    if line is None:
        return None
    first, second = (float(x) for x in line.split()[1:])
    return first, second, first - second


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    classic_loader.ensure_registered()
    import bpy

    from classic_shading.addon import gl_io, live, measure, render_setup

    repeat = 1 if args.quick else args.repeat
    lines = ["# Classic Shading: tree benchmarks", "", f"Machine: {machine()}.", ""]
    tmp = tempfile.mkdtemp(prefix="classic_bench_")

    # 1. pruned against full
    rows = []
    for label, build in (("one sun, diffuse only", one_sun_scene),
                         ("eight lights, specular", eight_light_scene)):
        for full in (False, True):
            with live.suspended():
                scene, mat = build()
                mat.classic_shading.full_tree = full
                bpy.ops.classic_shading.update_materials()
            count = node_count(mat.node_tree)
            render_setup.configure(scene, "cycles", (128, 128), 1)
            path = os.path.join(tmp, "c.exr")
            measure.render_exr(scene, path)  # warm up (scene sync)
            cycles = median_time(lambda: render_setup.render_to(scene, path), repeat)
            eevee = None
            if not args.quick:
                blend = os.path.join(tmp, f"tree_{full}.blend")
                bpy.ops.wm.save_as_mainfile(filepath=blend)
                eevee = eevee_compile(blend, tmp)
            rows.append((label, "full" if full else "pruned", count, cycles, eevee))
    lines += ["## Pruned against full trees (128x128, 1 sample)", "",
              "| scene | tree | nodes (with groups) | Cycles render s | EEVEE first render s | "
              "EEVEE warm render s | EEVEE compile s (first - warm) |",
              "|---|---|---|---|---|---|---|"]
    for label, kind, count, cycles, eevee in rows:
        e = ("not run (--quick)",) * 3 if eevee is None else \
            tuple(f"{x:.2f}" for x in eevee)
        lines.append(f"| {label} | {kind} | {count} | {cycles:.3f} | {e[0]} | {e[1]} | {e[2]} |")
    for label in ("one sun, diffuse only", "eight lights, specular"):
        pruned = next(r for r in rows if r[0] == label and r[1] == "pruned")
        full = next(r for r in rows if r[0] == label and r[1] == "full")
        ratio = f"{full[4][2] / max(pruned[4][2], 1e-9):.1f}x faster compile" \
            if pruned[4] and full[4] else "EEVEE not run"
        lines.append(f"\n{label}: pruned tree {pruned[2]} nodes = {pruned[2] / full[2]:.2f} of "
                     f"the full tree's {full[2]}; {ratio}.")
    lines.append("")

    # 2. classic against Principled
    res, samples = (256, 256), 16
    with live.suspended():
        scene, mat = eight_light_scene()
        bpy.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles", res, samples)
    path = os.path.join(tmp, "p.exr")
    measure.render_exr(scene, path, resolution=res, samples=samples)
    classic = median_time(lambda: render_setup.render_to(scene, path), repeat)
    principled = bpy.data.materials.new("Principled")
    if bpy.app.version < (5, 0, 0):
        principled.use_nodes = True
    bsdf = principled.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = (0.7, 0.3, 0.2, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.3
    bpy.data.objects["Sphere"].data.materials[0] = principled
    c = scene.cycles  # what a user gets: Cycles' default light paths for a Principled BSDF
    c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 12, 4, 4
    c.transmission_bounces, c.volume_bounces, c.transparent_max_bounces = 12, 0, 8
    for light in bpy.data.lights:
        light.energy = 100.0 if light.type != "SUN" else 2.0
    measure.render_exr(scene, path, resolution=res, samples=samples)  # warm up
    render_setup.configure(scene, "cycles", res, samples)
    c.max_bounces, c.diffuse_bounces, c.glossy_bounces = 12, 4, 4
    physical = median_time(lambda: render_setup.render_to(scene, path), repeat)
    lines += ["## Per-pixel classic material against a Principled BSDF", "",
              f"Eight lights, a 48x24 sphere, {res[0]}x{res[1]}, {samples} samples, Cycles CPU; "
              "the Principled BSDF with Cycles' default bounces, the classic material with "
              "none (it is emission).", "",
              "| material | render s (median) |", "|---|---|",
              f"| classic, per-pixel | {classic:.3f} |", f"| Principled BSDF | {physical:.3f} |",
              "", f"Ratio: the classic material renders **{physical / classic:.1f}x** faster.",
              ""]

    # 3. export of a big scene
    import scenes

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
    lines += ["## Export of 1,000 lights and 1,000 materials", "",
              f"`gl_io.export_file` (gather, validate, document, JSON, atomic write): "
              f"**{export:.2f} s** (median of {repeat}), {size / 1e6:.1f} MB.", ""]

    text = "\n".join(lines)
    print(text)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text + "\n")


if __name__ == "__main__":
    classic_loader.run_main(main)
