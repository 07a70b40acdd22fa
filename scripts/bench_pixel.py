"""What a per-pixel classic material costs Cycles at every sample: its nodes and its render
time against Cycles' floor and against a Principled BSDF. Prints figures; asserts nothing.

    python scripts/bench_pixel.py [--repeat N] [--samples N] [--resolution N]

The lone sphere under 8 lights of ``bench_trees.py`` (3 points, 3 spots, 2 suns; Blinn-Phong,
shininess 40), per-pixel:

- nodes: what the tree compiles (``harness/tree_counts.py``: groups inlined, wrappers
  dissolved) and of those the ones on the per-sample path (what Cycles cannot fold into
  constants); on Blender 4.x also Cycles' own compilation summary of the material (the SVM
  program's length in nodes' words, and how many nodes Cycles merged as duplicates), read
  from its log in a child process (``GLOG_v``; 5.x logs otherwise and says nothing there);
- render time, Cycles CPU, ``--samples`` samples (default 16) at ``--resolution`` (256):
  the classic material, one constant Emission material (Cycles' floor: scene sync, BVH,
  camera rays, film, the file), a Principled BSDF with Cycles' default light paths, in
  alternating runs (classic, floor, Principled, classic, ...), medians of ``--repeat``.

Written to out/bench/pixel.md.
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader
from harness.bench_host import counts_at_least_one, machine, out_option, write_report

# the three materials rendered, by the names the report gives them
CLASSIC, FLOOR, PRINCIPLED = "classic per-pixel", "constant Emission (the floor)", \
    "Principled BSDF"


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench_pixel.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=5, help="alternating runs (default 5)")
    p.add_argument("--samples", type=int, default=16, help="Cycles samples (default 16)")
    p.add_argument("--resolution", type=int, default=256, help="square image side (256)")
    p.add_argument("--svm-child", action="store_true", help=argparse.SUPPRESS)
    out_option(p, "pixel.md")
    args = p.parse_args(argv)
    counts_at_least_one(p, args, ("repeat", "samples", "resolution"))
    return args


def scene_and_material():
    import bpy

    import bench_trees
    from classic_shading.addon import live

    with live.suspended():
        scene, mat = bench_trees.eight_light_scene()
        bpy.ops.classic_shading.update_materials()
    return scene, mat


def svm_child(args):
    """In a fresh process with Cycles' log on: one tiny render of the scene."""
    from harness import render_setup

    scene, _ = scene_and_material()
    render_setup.configure(scene, "cycles", (16, 16), 1)
    with tempfile.TemporaryDirectory() as tmp:
        render_setup.render_to(scene, os.path.join(tmp, "svm.exr"))
    sys.stdout.flush()


def cycles_summary(material_name):
    """(SVM words of the material, nodes Cycles merged as duplicates) from Cycles' log, or
    None where it says nothing (Blender 5.x)."""
    import bpy

    here = os.path.abspath(__file__)
    cmd = [sys.executable, here, "--svm-child"]
    if bpy.app.binary_path and "python" not in os.path.basename(bpy.app.binary_path):
        cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python", here, "--",
               "--svm-child"]
    env = dict(os.environ, GLOG_v="5", GLOG_logtostderr="1")
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    log = r.stdout + r.stderr
    m = re.search(rf"Shader name: {re.escape(material_name)}\s*\nNumber of SVM nodes: (\d+)",
                  log)
    dedup = sum(int(x) for x in re.findall(r"Deduplicated (\d+) nodes", log))
    return (int(m.group(1)), dedup) if m else None


def measure(args):
    """The lone sphere's per-pixel tree counted (compiled nodes, per-sample nodes, Cycles' SVM
    summary) and rendered with the classic material, a constant Emission (the floor) and a
    Principled BSDF in alternating runs: a dict of figures (``page`` writes them)."""
    import bench
    import bench_trees
    from harness import render_setup
    from harness.tree_counts import compiled_nodes

    load0 = bench.load_average()
    scene, mat = scene_and_material()
    nodes = compiled_nodes(mat.node_tree)
    per_sample = sum(1 for *_, varying in nodes if varying)
    lights = sum(1 for o in scene.objects if o.type == "LIGHT")
    summary = cycles_summary(mat.name)

    res = (args.resolution, args.resolution)
    classic_slots = [(slot, slot.material) for o in scene.objects if o.type == "MESH"
                     for slot in o.material_slots]
    bench_trees.to_constant_emission(scene)
    constant = [(slot, slot.material) for slot, _ in classic_slots]
    bench_trees.restore_materials(classic_slots)  # by the classic materials' names:
    bench_trees.to_principled(scene)  # also gives the lights physical powers
    principled = [(slot, slot.material) for slot, _ in classic_slots]

    def classic():
        bench_trees.restore_materials(classic_slots)
        render_setup.configure(scene, "cycles", res, args.samples)

    def floor():
        bench_trees.restore_materials(constant)
        render_setup.configure(scene, "cycles", res, args.samples)

    def physical():
        bench_trees.restore_materials(principled)
        render_setup.configure(scene, "cycles", res, args.samples)
        bench_trees.default_light_paths(scene)

    variants = ((CLASSIC, classic), (FLOOR, floor), (PRINCIPLED, physical))
    times = {label: [] for label, _ in variants}
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "p.exr")
        for _label, setup in variants:  # warm-ups: each material's first compile
            setup()
            render_setup.render_to(scene, path)
        for _ in range(args.repeat):
            for label, setup in variants:
                setup()
                t0 = time.perf_counter()
                render_setup.render_to(scene, path)
                times[label].append(time.perf_counter() - t0)
    return {"machine": machine(), "load": (load0, bench.load_average()), "lights": lights,
            "nodes": len(nodes), "per_sample": per_sample, "summary": summary,
            "resolution": res, "samples": args.samples, "repeat": args.repeat,
            "times": times, "median": {k: statistics.median(v) for k, v in times.items()}}


def page(f):
    """The report's Markdown lines from ``measure``'s figures."""
    res, med, lights, per_sample = f["resolution"], f["median"], f["lights"], f["per_sample"]
    base = med[FLOOR]
    lines = ["# Classic Shading: per-pixel nodes per sample", "",
             f"Machine: {f['machine']}. Load average (1 min) {f['load'][0]} at the start, "
             f"{f['load'][1]} at the end.", "",
             f"The lone sphere of `bench_trees.py` under {lights} lights, per-pixel. See the "
             "docstring of `scripts/bench_pixel.py`.", "",
             "| nodes | count |", "|---|---|",
             f"| compiled (groups inlined, wrappers dissolved) | {f['nodes']} |",
             f"| on the per-sample path (Cycles cannot fold them) | {per_sample} |",
             f"| ... per light | {per_sample / lights:.1f} |"]
    if f["summary"]:
        lines += [f"| Cycles' SVM program of the material (words; its compilation summary) | "
                  f"{f['summary'][0]} |",
                  f"| nodes Cycles merged as duplicates (its log) | {f['summary'][1]} |"]
    else:
        lines += ["| Cycles' SVM program | n/a (Blender 5.x: Cycles' log is not read) |"]
    lines += ["", f"Cycles CPU, {res[0]}x{res[1]}, {f['samples']} samples, median of "
              f"{f['repeat']} alternating runs:", "",
              "| material | median s | runs s | ratio to the floor |", "|---|---|---|---|"]
    for label in (CLASSIC, FLOOR, PRINCIPLED):
        lines.append(f"| {label} | {med[label]:.3f} | "
                     f"{', '.join(f'{t:.3f}' for t in f['times'][label])} | "
                     f"**{med[label] / base:.2f}x** |")
    c, p = med[CLASSIC], med[PRINCIPLED]
    lines += ["", f"Classic above the floor: {c - base:.3f} s, "
              f"{1e6 * (c - base) / (res[0] * res[1] * f['samples']):.3f} us a sample of "
              f"a pixel (every pixel counted); Principled / classic {p / c:.2f}x.", ""]
    return lines


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    if args.svm_child:
        classic_loader.ensure_registered()
        return svm_child(args)
    out_path = classic_loader.check_output(args.out, "bench_pixel.py")
    classic_loader.ensure_registered()
    write_report(page(measure(args)), out_path)


if __name__ == "__main__":
    classic_loader.run_main(main)
