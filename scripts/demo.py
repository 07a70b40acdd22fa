"""The main job: build the demo scene, render it with Cycles, measure it against the
float64 reference, and write the pictures and the report into out/.

    python scripts/demo.py [--resolution W H] [--out DIR] [--verbose]
    blender -b --python scripts/demo.py -- [options]

It prints a summary (what was made, where, the accuracy figures); ``--verbose`` also shows
Blender's own render progress lines.

Writes out/demo.blend, out/demo.exr, out/demo.png (the lit values as an OpenGL
framebuffer holds them), out/demo_compare.png (render | reference | error x 1000) and
out/demo_report.md, and the course's pictures into out/course/ (scripts/course_pictures.py).
"""

import contextlib
import os
import platform
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader


def parse(argv):
    p = classic_loader.ArgumentParser(prog="demo.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", nargs=2, type=int, default=(480, 270), metavar=("W", "H"))
    p.add_argument("--out", default=os.path.join(classic_loader.ROOT, "out"))
    p.add_argument("--verbose", action="store_true",
                   help="show Blender's render progress lines too")
    return p.parse_args(argv)


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out = classic_loader.check_output_folder(args.out, "demo.py")  # before any work
    started = time.perf_counter()
    quiet = contextlib.nullcontext() if args.verbose else classic_loader.quiet_stdout()
    with quiet:
        report, pictures = make(args, out)
    summary = [line for line in report if not line.startswith("- `course/")]
    print("\n".join(summary).rstrip())
    print(f"\nMade in {time.perf_counter() - started:.0f} s, in {out}:")
    for name in ("demo.blend", "demo.exr", "demo.png", "demo_compare.png", "demo_report.md"):
        print(f"  {name}")
    print(f"  course/: {', '.join(name for name, _ in pictures)}")


# The demo's accuracy (480x270): measured ceilings, each about twice the worst measured
# (4.2.23 / 5.3.1, this machine): pixel-centre rays 6.6e-4 (the offset of Cycles' sample
# point, 1/2048 px, times the image's slope: largest at silhouettes and the spot cone's edge,
# a step, on 4.2.23 and 5.3.1 alike); through Cycles' sample point 3.7e-5 on 4.2.23, where only
# float32 arithmetic is left, and 1.7e-4 on 5.3.1 (its 16-bit normals, magnified by the
# highlights: tests/renders/test_cycles_pixel.py).
# tests/renders/test_demo.py asserts them; the demo's page shows them beside the figures.
BOUNDS = {"covered": {"4": 1.5e-3, "5": 1.5e-3},
          "interior": {"4": 1.5e-3, "5": 1.5e-3},
          "sample_point": {"4": 1e-4, "5": 4e-4}}


def accuracy(m, ref_centre, ref_sample):
    """The demo's comparisons: (key of BOUNDS, label, figures) for the render ``m`` against
    the reference at pixel centres and at Cycles' sample point."""
    from classic_shading.addon.lighting.metrics import figures

    img = m.image[..., :3].astype("float64")
    return [
        ("covered", "pixel-centre rays, every covered pixel",
         figures(img, ref_centre.color, m.covered)),
        ("interior", "pixel-centre rays, interior pixels (not on a silhouette)",
         figures(img, ref_centre.color, m.interior)),
        ("sample_point", "rays through Cycles' sample point (+0.0005 px), every covered pixel",
         figures(img, ref_sample.color, m.covered & ref_sample.mask)),
    ]


def make(args, out):
    """Build, render, measure and write everything into ``out``; (report lines, pictures)."""
    classic_loader.ensure_registered()
    import bpy

    import numpy as np

    from harness import measure, png
    from scenes import builders as scenes

    scene = scenes.demo_scene(tuple(args.resolution))
    t0 = time.perf_counter()
    bpy.ops.classic_shading.update_materials()
    build_s = time.perf_counter() - t0
    nodes = {m.name: len(m.node_tree.nodes) for m in bpy.data.materials if m.classic_shading.use}
    blend = os.path.join(out, "demo.blend")
    exr = os.path.join(out, "demo.exr")
    m = measure.measure(scene, "cycles", path=exr)
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    t0 = time.perf_counter()
    ref_centre = m.reference
    ref_s = time.perf_counter() - t0
    ref_sample = measure.reference_of(scene, measure.cycles_sample_offset())

    img = m.image[..., :3].astype(np.float64)
    png.write_png(os.path.join(out, "demo.png"), img)
    err = np.abs(img - ref_centre.color).max(-1)
    heat = np.clip(err * 1000.0, 0, 1)[..., None] * np.array([1.0, 0.3, 0.1])
    png.write_png(os.path.join(out, "demo_compare.png"),
                  np.concatenate([img, ref_centre.color, heat], axis=1))

    rows = accuracy(m, ref_centre, ref_sample)
    version = "4" if bpy.app.version < (5, 0, 0) else "5"
    report = [
        "# Classic Shading demo: Cycles against the float64 reference",
        "",
        f"Blender (bpy) {bpy.app.version_string}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores; {args.resolution[0]}x{args.resolution[1]}, 1 sample, "
        "Box filter 0.01, emission only.",
        "",
        f"Trees built in {build_s:.2f} s "
        f"({', '.join(f'{k}: {v} nodes' for k, v in nodes.items())}); "
        f"Cycles render + EXR {m.seconds:.2f} s.",
        "",
        "| comparison | pixels | max abs error | bound (`tests/renders/test_demo.py` asserts it) |",
        "|---|---|---|---|",
    ]
    for key, label, f in rows:
        report.append(f"| {label} | {f.pixels} | {f.max_abs:.2e} | {BOUNDS[key][version]:.2g} |")
    report += ["", "Picture: `demo.png`; render | reference | error x 1000: "
               "`demo_compare.png`.", ""]
    import course_pictures

    t0 = time.perf_counter()
    pictures = course_pictures.make_all(os.path.join(out, "course"))
    report += [f"## The course's pictures ({time.perf_counter() - t0:.1f} s)", ""]
    for name, caption in pictures:
        report += [f"- `course/{name}`: {caption}"]
    report.append("")
    with open(os.path.join(out, "demo_report.md"), "w") as fh:
        fh.write("\n".join(report))
    del ref_s
    if not np.isfinite(m.image).all():
        raise SystemExit("demo.py: error: the render holds NaN or infinity")
    return report, pictures


if __name__ == "__main__":
    classic_loader.run_main(main)
