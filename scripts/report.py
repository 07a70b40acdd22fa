"""Accuracy against cost: flat, Gouraud and per-pixel shading of surfaces whose true shape is
known, rendered by Cycles (and EEVEE), measured against the float64 image of the ideal surface.

    python scripts/report.py [--quick] [--repeat N] [--levels N] [--size W] [--no-eevee]
                             [--scenes sphere ellipsoid] [--out DIR]
    blender -b --python scripts/report.py -- [options]

Two scenes: a unit sphere (shininess 40) and an ellipsoid with semi-axes 1.5 x 0.75 x 0.9
(shininess 128, OpenGL's largest: a sharp highlight on its most curved part), each under a
Sun (diffuse only) and a Point light (diffuse and the highlight). Each surface is a UV sphere
mesh from 6 x 3 to 512 x 256 segments x rings (the ellipsoid's vertices scaled), smooth.
Every point of the sweep (mode, tessellation, samples per pixel, engine) is timed (the
extension's build + bake, then the render and reading its EXR: one warm-up run, then the
median of ``--repeat`` runs) and compared with the analytic float64 reference of the ideal
surface: a ray-quadric intersection per ray, the exact normal, lit by the same equation (numpy
backend). 1 sample per pixel (Cycles' Box filter 0.01) is compared with pixel-centre rays; 4
and 16 samples (Box filter of width 1: the pixel's square) with the pixel's area average, a
box of ``--supersample``^2 (8 x 8) rays. Errors are taken over the pixels that the mesh and
the ideal surface both cover, away from the ideal silhouette; the silhouette is a figure
apart.

Writes DIR/report.md, DIR/report.csv and DIR/report.png (DIR: out/report); progress on
stderr. Figures only: nothing is asserted. This script measures (``measure``: the rows of
figures); ``harness/report_page.py`` writes the page, the CSV and the plot from them.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np

from harness import classic_loader, report_page
from harness.bench_host import machine

LEVELS = [(6, 3), (8, 4), (12, 6), (16, 8), (24, 12), (32, 16), (64, 32), (128, 64),
          (256, 128), (512, 256)]
QUICK_LEVELS = [(8, 4), (32, 16), (128, 64)]
EEVEE_LEVELS = [(8, 4), (32, 16), (128, 64)]
EEVEE_MODES = ("pixel",)
MODES = ("flat", "gouraud", "pixel")
PIXEL_SPP = (1, 4, 16)
QUICK_SPP = (1, 4)
LUMA = np.array([0.2126, 0.7152, 0.0722])


# --- the scenes -------------------------------------------------------------------------

@dataclass
class Spec:
    """A scene whose surface is the quadric sum(((x - centre) / radii)^2) = 1."""

    name: str
    radii: tuple
    aspect: float  # image height / width
    lens: float
    material: dict
    point: dict
    sun: dict
    centre: tuple = (0.0, 0.0, 0.0)
    camera: tuple = (0.0, -6.0, 0.0)

    def resolution(self, width):
        return int(width), max(1, int(round(width * self.aspect)))


SUN = dict(rotation=(math.radians(40), math.radians(-30), 0.0), diffuse=(0.5, 0.5, 0.55, 1.0),
           specular=(0.0, 0.0, 0.0, 1.0))
SPECS = {
    "sphere": Spec(
        "sphere", radii=(1.0, 1.0, 1.0), aspect=1.0, lens=90.0,
        material=dict(ambient=(0.2, 0.2, 0.2, 1.0), diffuse=(0.6, 0.25, 0.15, 1.0),
                      specular=(0.5, 0.5, 0.5, 1.0), shininess=40.0),
        point=dict(location=(2.0, -3.0, 2.0), diffuse=(0.5, 0.5, 0.45, 1.0),
                   specular=(1.0, 1.0, 1.0, 1.0), linear_attenuation=0.05,
                   quadratic_attenuation=0.02),
        sun=SUN),
    "ellipsoid": Spec(
        "ellipsoid", radii=(1.5, 0.75, 0.9), aspect=2.0 / 3.0, lens=60.0,
        material=dict(ambient=(0.15, 0.18, 0.22, 1.0), diffuse=(0.2, 0.35, 0.5, 1.0),
                      specular=(0.45, 0.45, 0.45, 1.0), shininess=128.0),
        point=dict(location=(4.0, -3.5, 1.5), diffuse=(0.4, 0.4, 0.4, 1.0),
                   specular=(1.0, 1.0, 1.0, 1.0)),
        sun=SUN),
}


def build_scene(spec, width):
    """Camera, lights and the material of ``spec`` (no surface yet); returns the scene."""
    import bpy

    from scenes import builders as scenes

    scenes.clear()
    scenes.add_camera(location=spec.camera, rotation=(math.pi / 2, 0.0, 0.0), lens=spec.lens,
                      resolution=spec.resolution(width))
    sun = dict(spec.sun)
    scenes.add_light("Sun", "SUN", (0.0, 0.0, 5.0), **sun)
    point = dict(spec.point)
    scenes.add_light("Point", "POINT", point.pop("location"), **point)
    scenes.add_material("Surface", use=True, **spec.material)
    scene = bpy.context.scene
    scene.classic_shading.local_viewer = True
    return scene


def set_surface(spec, segments, rings):
    """Replace the surface by a UV sphere of ``segments`` x ``rings``, scaled to the quadric;
    returns (object, triangles)."""
    import bpy

    from scenes import builders as scenes

    old = bpy.data.objects.get("Surface")
    if old is not None:
        mesh = old.data
        bpy.data.objects.remove(old)
        bpy.data.meshes.remove(mesh)
    obj = scenes.add_sphere("Surface", location=spec.centre, radius=1.0, segments=segments,
                            rings=rings, material=bpy.data.materials["Surface"])
    mesh = obj.data
    if tuple(spec.radii) != (1.0, 1.0, 1.0):
        co = np.empty(len(mesh.vertices) * 3, np.float32)
        mesh.vertices.foreach_get("co", co)
        mesh.vertices.foreach_set("co", (co.reshape(-1, 3) * np.asarray(spec.radii))
                                  .astype(np.float32).ravel())
        mesh.update()
    mesh.calc_loop_triangles()
    bpy.context.view_layer.update()  # a new object is in view_layer.objects only after this
    return obj, len(mesh.loop_triangles)


# --- the float64 reference of the ideal surface ---------------------------------------------

@dataclass
class Ideal:
    color: np.ndarray  # (H, W, 3): premultiplied by coverage (what composites over black)
    coverage: np.ndarray  # (H, W): the fraction of the pixel's rays that hit the surface


def ideal_image(state, material_name, centre, radii, supersample=1, block=1 << 17):
    """The ideal quadric (``centre``, semi-axes ``radii``) rendered in float64 and lit by the
    equation through the numpy backend, exactly as the mesh reference lights a hit point.

    ``supersample`` s: every pixel is the box average of an s x s grid of rays through the
    centres of its s x s sub-pixels (s = 1: the pixel-centre ray)."""
    from classic_shading.addon.lighting.backend import NumpyBackend
    from classic_shading.addon.lighting.equation import Surface
    from classic_shading.addon.lighting.reference import camera_rays, shade_finished

    state.validate()
    cam = state.camera
    w, h = int(cam.resolution[0]), int(cam.resolution[1])
    s = int(supersample)
    origins, dirs = camera_rays(replace(cam, resolution=(w * s, h * s)))
    material = next(m for m in state.materials if m.name == material_name)
    B = NumpyBackend(state, np.float64)
    c, r = np.asarray(centre, np.float64), np.asarray(radii, np.float64)
    n_rays = len(dirs)
    color = np.zeros((n_rays, 3))
    hit = np.zeros(n_rays, bool)
    for start in range(0, n_rays, block):
        sl = slice(start, min(start + block, n_rays))
        O, D = origins[sl], dirs[sl]
        o, d = (O - c) / r, D / r  # the quadric becomes the unit sphere
        a = np.einsum("ij,ij->i", d, d)
        b = 2.0 * np.einsum("ij,ij->i", o, d)
        k = np.einsum("ij,ij->i", o, o) - 1.0
        disc = b * b - 4.0 * a * k
        sq = np.sqrt(np.maximum(disc, 0.0))
        q = -0.5 * (b + np.copysign(sq, b))  # the stable form of both roots
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = q / a, k / q
        t = np.where((t0 > 0) & ((t0 < t1) | ~(t1 > 0)), t0, t1)
        ok = (disc >= 0) & (t > 0) & np.isfinite(t)
        if not ok.any():
            continue
        P = O[ok] + t[ok, None] * D[ok]
        n = (P - c) / (r * r)  # the gradient of the quadric: the exact normal
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        surface = Surface(P=P, n=n, v=-D[ok], backfacing=np.zeros(len(P)))
        color[np.arange(start, sl.stop)[ok]] = shade_finished(B, state, material, surface)
        hit[np.arange(start, sl.stop)[ok]] = True
    color = color.reshape(h, s, w, s, 3).mean(axis=(1, 3))
    coverage = hit.reshape(h, s, w, s).mean(axis=(1, 3))
    return Ideal(color, coverage)


# --- what is measured -------------------------------------------------------------------

def luminance(rgb):
    return np.asarray(rgb, np.float64)[..., :3] @ LUMA


def highlight(lum, valid, around, radius):
    """(peak luminance, (x, y) in pixels) of the highlight within ``radius`` px of ``around``
    among ``valid`` pixels: the peak is the largest value, its position the centroid of the
    pixels within 5 % (of the window's range) of it, weighted by how far above that they are
    (sub-pixel for a smooth peak; the middle of the plateau for a flat-shaded facet)."""
    h, w = lum.shape
    yy, xx = np.mgrid[0:h, 0:w]
    cx, cy = around
    win = valid & ((xx + 0.5 - cx) ** 2 + (yy + 0.5 - cy) ** 2 <= radius * radius)
    if not win.any():
        return math.nan, (math.nan, math.nan)
    vals = lum[win]
    peak, low = float(vals.max()), float(vals.min())
    thr = peak - 0.05 * (peak - low)
    sel = win & (lum >= thr)
    wts = lum[sel] - thr + 1e-12
    x = float(((xx[sel] + 0.5) * wts).sum() / wts.sum())
    y = float(((yy[sel] + 0.5) * wts).sum() / wts.sum())
    return peak, (x, y)


def ideal_peak(ideal, radius):
    lum = luminance(ideal.color)
    full = ideal.coverage >= 1.0
    y, x = np.unravel_index(np.argmax(np.where(full, lum, -np.inf)), lum.shape)
    return highlight(lum, full, (x + 0.5, y + 0.5), radius)


@dataclass
class Errors:
    pixels: int
    rmse: float
    max_abs: float
    peak_value: float  # render peak - ideal peak (luminance)
    peak_position: float  # pixels
    coverage: float  # sum |alpha - ideal coverage| over the image, in pixels
    rmse_area: float = math.nan  # 1 spp only: the RMSE against the pixels' area average


def interior(full):
    """Pixels of ``full`` whose 8 neighbours are in ``full`` too."""
    h, w = full.shape
    padded = np.pad(full, 1, constant_values=False)
    keep = full.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            keep &= padded[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
    return keep


def errors(image, ideal, peak, radius):
    """``image`` (H, W, 4) against ``ideal``; ``peak``: the ideal's (value, (x, y)).

    Shading errors over the pixels the mesh covers fully and the ideal surface covers with
    their neighbours (the silhouette's own pixels, where the ideal normal turns without
    bound and a sub-pixel shift changes everything, are the coverage figure's)."""
    rgb = image[..., :3].astype(np.float64)
    alpha = image[..., 3].astype(np.float64)
    both = interior(ideal.coverage >= 1.0) & (alpha >= 0.999)
    d = np.abs(rgb - ideal.color)[both]
    d[~np.isfinite(d)] = np.inf
    rmse = float(np.sqrt(np.mean(d * d))) if d.size else math.nan
    max_abs = float(d.max()) if d.size else math.nan
    value, (x, y) = highlight(luminance(rgb), alpha >= 0.999, peak[1], radius)
    return Errors(int(both.sum()), rmse, max_abs, value - peak[0],
                  math.hypot(x - peak[1][0], y - peak[1][1]),
                  float(np.abs(np.nan_to_num(alpha) - ideal.coverage).sum()))


# --- timing -----------------------------------------------------------------------------

_T0 = time.perf_counter()


def log(message):
    print(f"report.py: [{time.perf_counter() - _T0:5.0f} s] {message}", file=sys.stderr,
          flush=True)


def run_once(scene, engine, spp, path):
    """One timed run: the extension's build + bake, then the render and its EXR read back."""
    import bpy

    from harness import measure, render_setup

    t0 = time.perf_counter()
    with classic_loader.quiet_stdout():
        result = bpy.ops.classic_shading.update_materials()
    t1 = time.perf_counter()
    if result != {"FINISHED"}:
        raise RuntimeError(f"update_materials returned {result}")
    render_setup.configure(scene, engine, None, spp, exr=True)
    if engine == "cycles" and spp > 1:
        scene.cycles.filter_width = 1.0  # Box filter over the pixel: its area average
    with classic_loader.quiet_stdout():
        render_setup.render_to(scene, path)
    image = measure.read_exr(path)
    t2 = time.perf_counter()
    return image, t1 - t0, t2 - t1


@dataclass
class Row:
    scene: str
    engine: str
    mode: str
    segments: int
    rings: int
    triangles: int
    spp: int
    width: int
    height: int
    runs: int
    build_s: float
    render_s: float
    time_s: float
    first_s: float
    min_s: float = math.nan
    err: Errors = field(default=None)

    @property
    def tess(self):
        return f"{self.segments}x{self.rings}"

    @property
    def curve(self):
        return (self.engine, self.mode, self.spp)


def measure_point(scene, spec, engine, mode, level, triangles, spp, repeat, refs, path):
    import bpy

    bpy.data.materials["Surface"].classic_shading.mode = mode.upper()  # rows say "pixel"
    ideal, peak, radius = refs[1 if spp == 1 else "area"]
    image, b, r = run_once(scene, engine, spp, path)  # warm-up: shader compiles, caches
    first = b + r
    builds, renders, totals = [], [], []
    for _ in range(repeat):
        image, b, r = run_once(scene, engine, spp, path)
        builds.append(b)
        renders.append(r)
        totals.append(b + r)
    w, h = scene.render.resolution_x, scene.render.resolution_y
    row = Row(spec.name, engine, mode, level[0], level[1], triangles, spp, w, h, repeat,
              statistics.median(builds), statistics.median(renders), statistics.median(totals),
              first, min(totals))
    row.err = errors(image, ideal, peak, radius)
    if spp == 1:  # how far a pixel-centre sample is from the pixel's average, for comparison
        row.err.rmse_area = errors(image, *refs["area"]).rmse
    if engine == "eevee" and not (image[..., 3] > 0.5).any():
        raise RuntimeError("EEVEE rendered an empty image")
    return row


def sweep(spec, args, eevee_state):
    """Every point of one scene: a list of Rows."""
    from classic_shading.addon import gather

    scene = build_scene(spec, args.size)
    set_surface(spec, *args.levels[0])
    state = gather.gather(scene).state
    w, h = spec.resolution(args.size)
    radius = max(4.0, 0.12 * min(w, h))
    refs = {}
    t0 = time.perf_counter()
    for key, s in ((1, 1), ("area", args.supersample)):
        ideal = ideal_image(state, "Surface", spec.centre, spec.radii, s)
        refs[key] = (ideal, ideal_peak(ideal, radius), radius)
    log(f"{spec.name}: ideal references ({w}x{h}, 1 and {args.supersample}^2 rays per pixel) "
        f"in {time.perf_counter() - t0:.1f} s; highlight peak {refs[1][1][0]:.4f} at "
        f"({refs[1][1][1][0]:.2f}, {refs[1][1][1][1]:.2f}) px")
    rows = []
    fd, path = tempfile.mkstemp(suffix=".exr")
    os.close(fd)
    try:
        for level in args.levels:
            _, triangles = set_surface(spec, *level)
            for mode in MODES:
                for spp in (args.spp if mode == "pixel" else (1,)):
                    row = measure_point(scene, spec, "cycles", mode, level, triangles, spp,
                                        args.repeat, refs, path)
                    rows.append(row)
                    log(f"{spec.name} cycles {mode:7s} {row.tess:>7s} {spp:2d} spp: "
                        f"{row.time_s:.3f} s, RMSE {row.err.rmse:.2e}, max {row.err.max_abs:.2e}")
                if args.eevee and eevee_state["ok"] and mode in EEVEE_MODES \
                        and level in args.eevee_levels:
                    try:
                        row = measure_point(scene, spec, "eevee", mode, level, triangles, 1,
                                            args.repeat, refs, path)
                    except Exception as exc:  # no GPU context, no display: say so
                        eevee_state["ok"] = False
                        eevee_state["why"] = f"{type(exc).__name__}: {exc}"
                        log(f"EEVEE does not run here: {eevee_state['why']}")
                        continue
                    rows.append(row)
                    log(f"{spec.name} eevee  {mode:7s} {row.tess:>7s}  1 spp: "
                        f"{row.time_s:.3f} s (first {row.first_s:.1f} s), RMSE "
                        f"{row.err.rmse:.2e}, max {row.err.max_abs:.2e}")
    finally:
        if os.path.exists(path):
            os.remove(path)
    return rows


def measure(args):
    """Every point of every scene asked for: (``report_page.Run``, the Rows, the specs)."""
    import bpy

    specs = [SPECS[name] for name in args.scenes]
    load0 = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    log(f"{machine()}; levels {', '.join(f'{a}x{b}' for a, b in args.levels)}; "
        f"{args.repeat} run(s) per point; EEVEE {'on' if args.eevee else 'off'}")
    eevee_state = {"ok": True, "why": ""}
    t0 = time.perf_counter()
    rows = []
    for spec in specs:
        rows += sweep(spec, args, eevee_state)
    if args.eevee and eevee_state["ok"]:
        try:
            import gpu

            eevee_state["gpu"] = f"{gpu.platform.renderer_get()} ({gpu.platform.vendor_get()})"
        except Exception:  # noqa: BLE001  (the name is only informative)
            pass
    seconds = time.perf_counter() - t0
    load1 = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    run = report_page.Run(
        machine=machine(), bpy=bpy.app.version_string,
        command=" ".join(["python scripts/report.py"] + args.argv), repeat=args.repeat,
        supersample=args.supersample, seconds=seconds, load=(load0, load1), eevee=args.eevee,
        eevee_ok=eevee_state["ok"], eevee_why=eevee_state["why"],
        eevee_gpu=eevee_state.get("gpu"), eevee_modes=EEVEE_MODES,
        eevee_levels=tuple(args.eevee_levels))
    return run, rows, specs


# --- main -------------------------------------------------------------------------------

def parse(argv):
    p = classic_loader.ArgumentParser(prog="report.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true",
                   help="3 tessellations, 1 and 4 spp, 1 timed run, 96 px wide, no EEVEE "
                        "(well under a minute)")
    p.add_argument("--repeat", type=int, metavar="N",
                   help="timed runs per point after the warm-up, the median is reported "
                        "(default 3; 1 with --quick)")
    p.add_argument("--levels", type=int, metavar="N",
                   help=f"use N tessellations, spread from the coarsest to the finest of "
                        f"{', '.join(f'{a}x{b}' for a, b in LEVELS)} (default: all), or of "
                        f"{', '.join(f'{a}x{b}' for a, b in QUICK_LEVELS)} with --quick")
    p.add_argument("--size", type=int, metavar="W",
                   help="image width in pixels (default 192; 96 with --quick)")
    p.add_argument("--supersample", type=int, default=8, metavar="S",
                   help="S x S rays per pixel for the area-averaged reference (default 8)")
    p.add_argument("--eevee", action=argparse.BooleanOptionalAction, default=None,
                   help="also render per-pixel with EEVEE at 3 tessellations, 1 sample "
                        "(default on; off with --quick)")
    p.add_argument("--scenes", nargs="+", choices=tuple(SPECS), default=list(SPECS))
    p.add_argument("--out", default=os.path.join(classic_loader.ROOT, "out", "report"),
                   help="output folder (default out/report)")
    args = p.parse_args(argv)
    args.argv = list(argv)
    if args.repeat is None:
        args.repeat = 1 if args.quick else 3
    if args.size is None:
        args.size = 96 if args.quick else 192
    if args.eevee is None:
        args.eevee = not args.quick
    for name in ("repeat", "size", "supersample", "levels"):
        value = getattr(args, name)
        if value is not None and value < 1:
            p.error(f"--{name} must be at least 1, not {value}")
    base = QUICK_LEVELS if args.quick else LEVELS
    n = len(base) if args.levels is None else min(args.levels, len(LEVELS))
    if args.levels is not None and args.levels > len(base):
        base = LEVELS
    if n == 1:
        args.levels = [base[0]]
    else:
        idx = sorted({round(i * (len(base) - 1) / (n - 1)) for i in range(n)})
        args.levels = [base[i] for i in idx]
    args.spp = QUICK_SPP if args.quick else PIXEL_SPP
    args.eevee_levels = [lv for lv in EEVEE_LEVELS if lv in args.levels] or \
        [args.levels[len(args.levels) // 2]]
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out = classic_loader.check_output_folder(args.out, "report.py")  # before any work
    classic_loader.ensure_registered()
    run, rows, specs = measure(args)
    report_page.write(out, run, rows, specs)
    log(f"wrote {out}/report.md, report.csv, report.png ({len(rows)} points, "
        f"{run.seconds:.0f} s)")


if __name__ == "__main__":
    classic_loader.run_main(main)
