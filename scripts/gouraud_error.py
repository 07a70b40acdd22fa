"""Where Gouraud misses, headless: the heatmap image, a per-face table and the advice.

    python scripts/gouraud_error.py SCENE.blend --output OUT.png [--budget B] [--scale S]
        [--resolution W H] [--check-advice]
    blender -b SCENE.blend --python scripts/gouraud_error.py -- --output OUT.png [options]

Every classic material is shaded Gouraud with *Show Gouraud Error* and rendered by Cycles:
OUT.png is |per-pixel - Gouraud| (the largest over R, G, B) through the heatmap's ramp (0
black, blue, green, yellow, red at ``--scale`` and above; colour units, 1 = a channel's whole
range), with the legend below it. OUT.csv beside it has one row per face: the face's largest
error (the attribute ``classic_shading.gouraud_error`` writes), whether it is over
``--budget``, the fewest subdivisions that bring it under and the error predicted there
(for a face that no subdivision up to the last level brings under: "at least" an error above
the budget there).
The advice line is printed. ``--check-advice`` then adds a Subdivision modifier at the
advised level to every object over the budget and prints the measured worst error beside
the predicted one: the estimate on the subdivided mesh and the largest difference of a
per-pixel and a Gouraud render. Nothing is saved into the .blend file.
"""

import contextlib
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np

from harness import classic_loader

SUBDIVISION = "Gouraud Advice Subdivision"  # the modifier --check-advice adds
BACKGROUND = np.array([0.10, 0.10, 0.12])
LEGEND_HEIGHT = 26


def classic_objects(scene):
    """The rendered mesh objects with a classic material, by name."""
    from classic_shading.addon.interface import gouraud_error_op
    from classic_shading.addon.scene import gather

    return sorted((o for o in scene.objects if gouraud_error_op.has_classic(o)
                   and gather.renders(o, None)), key=lambda o: o.name)


def measure(scene, budget, search=None):
    """Per object (ObjectError): the faces' errors and, with a ``budget``, the advice, for
    the scene as it is (``search``: the estimate's settings, default its own)."""
    import bpy

    from classic_shading.addon.interface import gouraud_error_op
    from classic_shading.addon.scene import gather

    bpy.context.view_layer.update()
    gathered = gather.gather(scene)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    return [gouraud_error_op.measure_object(o, gathered, depsgraph, budget, search=search)
            for o in classic_objects(scene)]


def _classic_materials():
    import bpy

    return [m for m in bpy.data.materials if m.classic_shading.use and m.library is None]


@contextlib.contextmanager
def shading(mode, heatmap=False, scale=0.1):
    """Every classic material in ``mode`` (heatmap on or off) meanwhile; restored after."""
    import bpy

    mats = _classic_materials()
    saved = [(m.classic_shading.mode, m.classic_shading.show_gouraud_error,
              m.classic_shading.gouraud_error_scale) for m in mats]
    try:
        for m in mats:
            m.classic_shading.mode = mode
            m.classic_shading.show_gouraud_error = heatmap
            m.classic_shading.gouraud_error_scale = scale
        bpy.ops.classic_shading.update_materials()
        yield
    finally:
        for m, (mode_, show, scale_) in zip(mats, saved):
            m.classic_shading.mode = mode_
            m.classic_shading.show_gouraud_error = show
            m.classic_shading.gouraud_error_scale = scale_
        bpy.ops.classic_shading.update_materials()


def render(scene, size=None):
    """Cycles' float render (H, W, 4), one sample, float64."""
    from harness import measure as measure_mod

    image = measure_mod.render_exr(scene, engine="cycles", resolution=size)
    if not np.isfinite(image).all():
        raise SystemExit("gouraud_error.py: error: a render holds NaN or infinity")
    return image.astype(np.float64)


def heatmap(scene, scale, size=None):
    """The heatmap render (H, W, 4) of every classic material."""
    with shading("GOURAUD", heatmap=True, scale=scale):
        return render(scene, size)


def two_renders(scene, size=None):
    """max over RGB of |per-pixel - Gouraud| from two renders, and the pixels both cover."""
    with shading("PIXEL"):
        pixel = render(scene, size)
    with shading("GOURAUD"):
        gouraud = render(scene, size)
    covered = (pixel[..., 3] > 0.999) & (gouraud[..., 3] > 0.999)
    return np.abs(pixel[..., :3] - gouraud[..., :3]).max(axis=2), covered


def ramp_colors(values):
    """The heatmap ramp (addon/heatmap_tree.RAMP, linear between its stops) at ``values``
    (fractions of the scale, clamped to [0, 1]): (..., 3)."""
    from classic_shading.addon.trees.heatmap_tree import RAMP

    x = np.clip(np.asarray(values, np.float64), 0.0, 1.0)
    stops = np.array([p for p, _ in RAMP])
    colors = np.array([c[:3] for _, c in RAMP])
    return np.stack([np.interp(x, stops, colors[:, k]) for k in range(3)], axis=-1)


def legend(width, scale):
    """A strip (LEGEND_HEIGHT, width, 3): the ramp from 0 to ``scale`` with its figures."""
    from harness import font

    strip = np.ones((LEGEND_HEIGHT, width, 3))
    margin = 4
    bar = ramp_colors(np.linspace(0.0, 1.0, width - 2 * margin))
    strip[2:10, margin:width - margin] = bar[None]
    for frac in (0.0, 0.5, 1.0):
        text = f"{frac * scale:.3g}" + ("+" if frac == 1.0 else "")
        w, _ = font.text_size(text)
        x = int(margin + frac * (width - 2 * margin - 1) - (w if frac == 1.0 else
                                                              w // 2 if frac else 0))
        font.draw(strip, max(x, 0), 14, text, (0.0, 0.0, 0.0))
    return strip


def picture(image, scale):
    """A heatmap render over the background, the legend below."""
    rgb = image[..., :3] + (1.0 - image[..., 3:4]) * BACKGROUND
    return np.concatenate([rgb, legend(rgb.shape[1], scale)], axis=0)


def write_table(path, results, budget):
    """One row per face of every measured object (written whole, then renamed)."""
    from classic_shading.addon.lighting.gouraud_advice import MAX_LEVEL

    with classic_loader.atomic_output(path) as partial:
        with open(partial, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["object", "face", "gouraud_error", "over_budget", "budget",
                        "subdivisions_needed", "predicted_error_there"])
            for r in results:
                a = r.advice
                for face, err in enumerate(r.faces):
                    level, there = "", ""
                    if a is not None:  # beyond MAX_LEVEL: "more", with the error at
                        # MAX_LEVEL, or more (the advice stops at a sample over the budget)
                        at = min(int(a.face_level[face]), len(a.errors) - 1)
                        beyond = a.face_level[face] > MAX_LEVEL
                        level = f"more than {MAX_LEVEL}" if beyond else int(a.face_level[face])
                        there = ("at least " if beyond else "") + f"{a.errors[at][face]:.6g}"
                    w.writerow([r.name, face, f"{err:.6g}", int(err > budget), budget,
                                level, there])


def advised_level(results):
    """The uniform level advised for the objects over the budget (None if none is)."""
    levels = [r.advice.level for r in results if r.advice is not None and len(r.advice.over)]
    return max(levels) if levels else None


def subdivide(scene, results, level):
    """A Subdivision modifier (Catmull-Clark) at ``level`` on every object over the budget,
    before the Classic Shading modifier (the update puts that last again)."""
    import bpy

    for r in results:
        if r.advice is None or not len(r.advice.over):
            continue
        obj = scene.objects[r.name]
        mod = obj.modifiers.get(SUBDIVISION) or obj.modifiers.new(SUBDIVISION, "SUBSURF")
        mod.levels = mod.render_levels = level
    bpy.ops.classic_shading.update_materials()


def check_advice(scene, results, level):
    """Subdivide at ``level`` (``subdivide``) and measure the subdivided meshes' errors, with
    the search the advice used for pieces of that level (they are as small)."""
    from classic_shading.addon.lighting.gouraud_advice import piece_search

    subdivide(scene, results, level)
    return measure(scene, None, search=piece_search(level))


def parse(argv):
    p = classic_loader.ArgumentParser(prog="gouraud_error.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_scene()
    p.add_argument("--output", required=True, help="OUT.png; the table goes to OUT.csv")
    p.add_argument("--budget", type=float, help="the error budget, colour units (default: "
                   "the scene's Error Budget, 0.01 in a new scene)")
    p.add_argument("--scale", type=float, default=0.1,
                   help="the error shown red, the legend's top (default 0.1)")
    p.add_resolution()
    p.add_argument("--check-advice", action="store_true",
                   help="subdivide at the advised level and print the measured worst error")
    args = p.parse_args(argv)
    p.check_ending(args, (".png",))
    for name in ("budget", "scale"):
        value = getattr(args, name)
        if value is not None and not (np.isfinite(value) and value > 0):
            p.error(f"--{name} must be a positive number, not {value}")
    p.check_resolution(args)
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    output = classic_loader.check_output(args.output, "gouraud_error.py")  # before any work
    from harness import png

    scene = classic_loader.open_camera_scene(args.scene, "gouraud_error.py")
    from classic_shading.addon.interface import gouraud_error_op
    from classic_shading.addon.lighting.gouraud_advice import MAX_LEVEL
    from classic_shading.addon.lighting.state import StateError

    budget = args.budget or float(scene.classic_shading.gouraud_error_budget)
    size = tuple(args.resolution) if args.resolution else None
    try:
        results = measure(scene, budget)
        if not results:
            raise SystemExit("gouraud_error.py: error: no rendered mesh has a classic material")
        image = heatmap(scene, args.scale, size)
    except StateError as exc:
        raise SystemExit(f"gouraud_error.py: error: {exc}") from None
    png.write_png(output, picture(image, args.scale))
    table = os.path.splitext(output)[0] + ".csv"
    write_table(table, results, budget)
    print(f"gouraud_error.py: wrote {output} and {table}")
    print(gouraud_error_op.summary(results, budget))
    level = advised_level(results)
    if args.check_advice and level is not None and level <= MAX_LEVEL:
        predicted = max(r.advice.predicted for r in results if r.advice is not None)
        after = check_advice(scene, results, level)
        err, covered = two_renders(scene, size)
        print(f"after Subdivision level {level}: predicted worst {predicted:.4g}; measured "
              f"{max(r.faces.max() for r in after):.4g} (estimate on the subdivided mesh), "
              f"{err[covered].max():.4g} (per-pixel render - Gouraud render, pixel centres)")


if __name__ == "__main__":
    classic_loader.run_main(main)
