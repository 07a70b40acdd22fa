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
stderr. Figures only: nothing is asserted.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np

from harness import classic_loader
from harness.bench_host import machine

LEVELS = [(6, 3), (8, 4), (12, 6), (16, 8), (24, 12), (32, 16), (64, 32), (128, 64),
          (256, 128), (512, 256)]
QUICK_LEVELS = [(8, 4), (32, 16), (128, 64)]
EEVEE_LEVELS = [(8, 4), (32, 16), (128, 64)]
EEVEE_MODES = ("pixel",)
MODES = ("flat", "gouraud", "pixel")
PIXEL_SPP = (1, 4, 16)
QUICK_SPP = (1, 4)
RMSE_LEVELS = (3e-2, 1e-2, 3e-3, 1e-3, 3e-4)
MAX_LEVELS = (1e-1, 3e-2, 1e-2, 3e-3)
PEAK_VALUE_OK = 0.01  # luminance
PEAK_POSITION_OK = 1.0  # pixels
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
    from classic_shading.addon.scene import gather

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


# --- the outputs ------------------------------------------------------------------------

CSV_FIELDS = ["scene", "engine", "mode", "segments", "rings", "triangles", "spp", "width",
              "height", "runs", "build_s", "render_s", "time_s", "first_s", "min_s", "pixels",
              "rmse", "max_abs", "peak_value_error", "peak_position_error_px",
              "coverage_error_px", "rmse_vs_area_average"]


def write_csv(path, rows):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_FIELDS)
        for r in rows:
            e = r.err
            w.writerow([r.scene, r.engine, r.mode, r.segments, r.rings, r.triangles, r.spp,
                        r.width, r.height, r.runs, f"{r.build_s:.4f}", f"{r.render_s:.4f}",
                        f"{r.time_s:.4f}", f"{r.first_s:.4f}", f"{r.min_s:.4f}", e.pixels,
                        f"{e.rmse:.6g}", f"{e.max_abs:.6g}", f"{e.peak_value:.6g}",
                        f"{e.peak_position:.4g}", f"{e.coverage:.4g}", f"{e.rmse_area:.6g}"])


CURVE_COLORS = {
    ("cycles", "flat", 1): (0.90, 0.45, 0.05),
    ("cycles", "gouraud", 1): (0.10, 0.60, 0.15),
    ("cycles", "pixel", 1): (0.10, 0.30, 0.90),
    ("cycles", "pixel", 4): (0.60, 0.20, 0.75),
    ("cycles", "pixel", 16): (0.00, 0.70, 0.80),
    ("eevee", "gouraud", 1): (0.45, 0.75, 0.10),
    ("eevee", "pixel", 1): (0.85, 0.15, 0.45),
}


def curve_label(curve):
    engine, mode, spp = curve
    name = {"flat": "flat", "gouraud": "Gouraud", "pixel": "per-pixel"}[mode]
    return f"{'Cycles' if engine == 'cycles' else 'EEVEE'} {name}" + \
        (f" {spp} spp" if mode == "pixel" else "")


def hex_color(c):
    return "#" + "".join(f"{int(round(x * 255)):02x}" for x in c)


def cheapest(rows, level, key):
    ok = [r for r in rows if math.isfinite(key(r)) and key(r) <= level]
    return min(ok, key=lambda r: r.time_s) if ok else None


def fmt_row(r):
    if r is None:
        return "not reached"
    what = {"flat": "flat", "gouraud": "Gouraud", "pixel": "per-pixel"}[r.mode]
    spp = f", {r.spp} spp" if r.mode == "pixel" else ""
    eng = "" if r.engine == "cycles" else ", EEVEE"
    return f"{what} {r.tess}{spp}{eng}: {r.time_s:.3f} s"


def slope(rows):
    """Least-squares order of convergence: RMSE ~ segments^-k over the levels from 8 to
    128 segments (coarser is not yet asymptotic, finer may reach the float32 floor)."""
    pts = [(math.log(r.segments), math.log(r.err.rmse)) for r in rows
           if 8 <= r.segments <= 128 and r.err.rmse > 0]
    if len(pts) < 2:
        return math.nan
    x, y = np.array(pts).T
    return float(-np.polyfit(x, y, 1)[0])


def _needs(rows, level, key):
    """What a curve needs to get ``key`` below ``level``: its cheapest point, or words."""
    r = cheapest(rows, level, key)
    return f"{r.tess} ({r.time_s:.3f} s)" if r else "more than the finest level swept"


def finds_highlight(rs):
    """The coarsest point of a curve from which on every finer point has the highlight's
    peak within PEAK_VALUE_OK and PEAK_POSITION_OK, or None."""
    found = None
    for r in reversed(rs):
        if abs(r.err.peak_value) <= PEAK_VALUE_OK and r.err.peak_position <= PEAK_POSITION_OK:
            found = r
        else:
            break
    return found


def conclusions(rows):
    """Sentences drawn from one scene's numbers."""
    cyc = [r for r in rows if r.engine == "cycles"]
    by = {c: sorted([r for r in cyc if r.curve == c], key=lambda r: r.segments)
          for c in sorted({r.curve for r in cyc})}
    out = []
    flat, gouraud, pixel = (by.get(("cycles", m, 1), []) for m in MODES)
    rmse, max_abs = (lambda r: r.err.rmse), (lambda r: r.err.max_abs)
    reached = [lv for lv in RMSE_LEVELS if cheapest(cyc, lv, rmse)]
    said = []  # [levels, what], levels that give the same answer told once
    for lv in reached[-4:]:
        best = cheapest(cyc, lv, rmse)
        parts = [f"the cheapest is {fmt_row(best)}"]
        if best.mode != "gouraud" and gouraud:
            parts.append("Gouraud needs " + _needs(gouraud, lv, rmse))
        if best.mode != "flat" and flat:
            parts.append("flat needs " + _needs(flat, lv, rmse))
        what = "; ".join(parts)
        if said and said[-1][1] == what:
            said[-1][0].append(lv)
        else:
            said.append([[lv], what])
    for levels, what in said:
        also = f" (and {', '.join(f'{x:g}' for x in levels[1:])})" if levels[1:] else ""
        out.append(f"RMSE below {levels[0]:g}{also}: {what}.")
    reached = [lv for lv in MAX_LEVELS if cheapest(cyc, lv, max_abs)]
    if reached:
        lv = reached[-1]
        best = cheapest(cyc, lv, max_abs)
        out.append(f"No pixel off by more than {lv:g} (max abs error): {fmt_row(best)}; "
                   f"Gouraud needs {_needs(gouraud, lv, max_abs)}, flat "
                   f"{_needs(flat, lv, max_abs)}.")
    ks = {m: slope(by.get(("cycles", m, 1), [])) for m in MODES}
    if all(math.isfinite(k) for k in ks.values()):
        out.append("Doubling the segments divides the RMSE by " + ", ".join(
            f"{2.0 ** ks[m]:.1f} ({'per-pixel' if m == 'pixel' else m}, k = {ks[m]:.2f})"
            for m in MODES) + " (RMSE ~ segments^-k, fitted from 8 to 128 segments).")
    for name, rs in (("Per-pixel (1 spp)", pixel), ("Gouraud", gouraud), ("Flat", flat)):
        if not rs:
            continue
        r, coarse = finds_highlight(rs), rs[0]
        if r is not None:
            out.append(f"{name} gets the highlight right (peak within {PEAK_VALUE_OK:g} and "
                       f"{PEAK_POSITION_OK:g} px, at this and every finer level) from "
                       f"{r.tess} on ({r.time_s:.3f} s); at {coarse.tess} its peak is off by "
                       f"{coarse.err.peak_value:+.3f} and {coarse.err.peak_position:.1f} px.")
        else:
            r = rs[-1]
            out.append(f"{name} does not get the highlight right (within {PEAK_VALUE_OK:g} "
                       f"and {PEAK_POSITION_OK:g} px) at every fine level of this sweep: at "
                       f"{r.tess} its peak is off by {r.err.peak_value:+.3f} and "
                       f"{r.err.peak_position:.1f} px.")
    p1 = {r.segments: r for r in pixel}
    spp_parts = []
    for spp in (4, 16):
        pairs = [(r, p1[r.segments]) for r in by.get(("cycles", "pixel", spp), [])
                 if r.segments in p1]
        if pairs:
            ratio = statistics.median(r.time_s / q.time_s for r, q in pairs)
            fine = pairs[-1][0]
            spp_parts.append(f"{spp} spp cost {ratio:.1f}x the time of 1 spp and stop at an "
                             f"RMSE of {fine.err.rmse:.1e} against the pixel's area average "
                             f"at {fine.tess}")
    if spp_parts and pixel:
        fine = pixel[-1]
        out.append("; ".join(spp_parts) + f". At {fine.tess} 1 spp is {fine.err.rmse:.1e} from "
                   f"the pixel-centre ideal and {fine.err.rmse_area:.1e} from the area "
                   "average: a few jittered samples estimate a pixel's average worse than its "
                   "centre does (the midpoint rule), so more samples buy antialiased "
                   "silhouettes, not shading closer to the ideal surface.")
    small = [r for r in cyc if r.triangles <= 1000 and r.spp == 1]
    if small:
        out.append(f"Up to 1000 triangles a point costs {min(r.time_s for r in small):.3f} to "
                   f"{max(r.time_s for r in small):.3f} s at 1 spp, whatever the mode (a "
                   "render's fixed cost: scene sync, EXR): there choose by accuracy alone.")
    return out


def md_table(rows):
    lines = ["| mode | tessellation | spp | engine | triangles | time (s) | build (s) | "
             "render (s) | RMSE | max abs | peak value err | peak pos err (px) | "
             "coverage err (px) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        e = r.err
        lines.append(f"| {r.mode} | {r.tess} | {r.spp} | {r.engine} | {r.triangles} | "
                     f"{r.time_s:.3f} | {r.build_s:.3f} | {r.render_s:.3f} | {e.rmse:.2e} | "
                     f"{e.max_abs:.2e} | {e.peak_value:+.4f} | {e.peak_position:.2f} | "
                     f"{e.coverage:.1f} |")
    return lines


def write_report(path, args, rows, specs, eevee_state, plot_name, seconds, load):
    import bpy

    lines = [
        "# Classic Shading: accuracy against cost",
        "",
        f"Machine: {machine()}. Load average {load[0]:.2f} at the start, {load[1]:.2f} at the "
        f"end (other work on the machine shows in the times). Cycles on the CPU, every "
        f"thread; {args.repeat} timed runs per point after one warm-up run, the median "
        f"reported; the whole sweep took {seconds:.0f} s.",
        "",
        "**What is timed**: `classic_shading.update_materials` (building the node tree and, "
        "for flat and Gouraud, baking the mesh attributes) plus the render and reading its "
        "EXR back. **What is compared**: the render against the float64 image of the *ideal* "
        "surface (ray-quadric intersection, exact normal, the same equation in numpy), not "
        "against the tessellated mesh. 1 sample per pixel (Box filter 0.01) against "
        "pixel-centre rays; 4 and 16 samples (Box filter of width 1) against the pixel's "
        f"area average ({args.supersample}x{args.supersample} rays). RMSE and max abs error "
        "(RGB) over the pixels that both the ideal surface and the mesh cover fully "
        "(ideal coverage 1, alpha >= 0.999); the silhouette is counted apart: "
        "*coverage err* is the sum over the image of |alpha - ideal coverage|, in pixels (a "
        "coarse mesh lies inside the surface). *Peak value err*: the render's brightest "
        "luminance minus the ideal's, within "
        f"12 % of the image size of the ideal highlight; *peak pos err*: the distance between "
        "the two peaks' centroids (pixels within 5 % of the peak), in pixels.",
        "",
    ]
    if not args.eevee:
        lines += ["EEVEE: not run (`--no-eevee` or `--quick`).", ""]
    elif not eevee_state["ok"]:
        lines += [f"EEVEE: **does not run here** ({eevee_state['why']}); Cycles only.", ""]
    else:
        lines += [f"EEVEE: {', '.join(EEVEE_MODES)} at "
                  f"{', '.join(f'{a}x{b}' for a, b in args.eevee_levels)}, 1 sample "
                  f"(filter 0.01), GPU: {eevee_state.get('gpu') or 'unknown'}; its first "
                  "run, which compiles the shaders, is in the CSV (`first_s`).", ""]
    lines += [f"![error against time]({plot_name})", "",
              "The plot: error against run time, log-log; columns (left to right): "
              f"{', '.join(spec.name for spec in specs)}; top RMSE, bottom max abs error. "
              "One curve per mode (per samples "
              "per pixel for per-pixel), points from coarse to fine tessellation; dashed "
              "grey lines are the error levels, a black ring marks the cheapest point under "
              "each (any mode, any engine). EEVEE curves are dashed with hollow markers.", "",
              "| colour | curve |", "|---|---|"]
    for c in sorted({r.curve for r in rows}, key=lambda c: list(CURVE_COLORS).index(c)):
        lines.append(f"| <span style=\"color:{hex_color(CURVE_COLORS[c])}\">"
                     f"{hex_color(CURVE_COLORS[c])}</span> | {curve_label(c)} |")
    lines.append("")
    lines += ["## Conclusions", ""]
    for spec in specs:
        rs = [r for r in rows if r.scene == spec.name]
        lines += [f"### {spec.name}", ""]
        for s in conclusions(rs):
            lines.append(f"- {s}")
        lines.append("")
    ee = [r for r in rows if r.engine == "eevee"]
    if ee:
        lines += ["### EEVEE", ""]
        cy = {(r.scene, r.mode, r.segments, r.spp): r for r in rows if r.engine == "cycles"}
        ratios = [r.time_s / cy[(r.scene, r.mode, r.segments, 1)].time_s for r in ee
                  if (r.scene, r.mode, r.segments, 1) in cy]
        deltas = [r.err.rmse - cy[(r.scene, r.mode, r.segments, 1)].err.rmse for r in ee
                  if (r.scene, r.mode, r.segments, 1) in cy]
        lines.append(f"- EEVEE takes {statistics.median(r.time_s for r in ee):.2f} s a point "
                     f"(median; {statistics.median(ratios):.0f}x Cycles at the same point), its "
                     f"first run {statistics.median(r.first_s for r in ee):.1f} s; its RMSE "
                     f"differs from Cycles' by {min(deltas):+.1e} to {max(deltas):+.1e} (half "
                     "float EXR, 10-bit normals): the tessellation error is the same.")
    lines.append("")
    for spec in specs:
        rs = [r for r in rows if r.scene == spec.name]
        lines += [f"## Cheapest point under each error level: {spec.name}", "",
                  "| level | RMSE: cheapest | RMSE: Gouraud | RMSE: flat | max abs: cheapest |",
                  "|---|---|---|---|---|"]
        cyc = [r for r in rs if r.engine == "cycles"]
        for lv in sorted(set(RMSE_LEVELS) | set(MAX_LEVELS), reverse=True):
            cells = [fmt_row(cheapest(cyc, lv, lambda r: r.err.rmse)),
                     fmt_row(cheapest([r for r in cyc if r.mode == "gouraud"], lv,
                                      lambda r: r.err.rmse)),
                     fmt_row(cheapest([r for r in cyc if r.mode == "flat"], lv,
                                      lambda r: r.err.rmse)),
                     fmt_row(cheapest(cyc, lv, lambda r: r.err.max_abs))]
            lines.append(f"| {lv:g} | " + " | ".join(cells) + " |")
        lines.append("")
    for spec in specs:
        rs = [r for r in rows if r.scene == spec.name]
        if not rs:
            continue
        r0 = rs[0]
        lines += [f"## {spec.name}: semi-axes {' x '.join(f'{x:g}' for x in spec.radii)}, "
                  f"shininess {spec.material['shininess']:g}, {r0.width}x{r0.height} px", ""]
        lines += md_table(rs)
        lines.append("")
    command = " ".join(["python scripts/report.py"] + args.argv)
    lines += [f"CSV: `{os.path.basename(args.csv)}` (the same rows). Made by `{command}` "
              f"on bpy {bpy.app.version_string}.", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))


# --- the plot (numpy, harness.png and harness.font: no imaging library) ---------------------


class Canvas:
    def __init__(self, w, h):
        self.img = np.ones((h, w, 3))

    def dot(self, x, y, c, r=1):
        h, w = self.img.shape[:2]
        x, y = int(round(x)), int(round(y))
        x0, x1, y0, y1 = max(x - r, 0), min(x + r + 1, w), max(y - r, 0), min(y + r + 1, h)
        if x0 < x1 and y0 < y1:
            self.img[y0:y1, x0:x1] = c

    def line(self, x0, y0, x1, y1, c, r=1, dash=0):
        from harness import plot

        plot.line(self.img, x0, y0, x1, y1, c, thick=2 * r + 1, dash=dash)

    def square(self, x, y, c, r=4, hollow=False):
        self.dot(x, y, c, r)
        if hollow:
            self.dot(x, y, (1.0, 1.0, 1.0), r - 2)

    def ring(self, x, y, c, r=9, width=2):
        for k in range(int(2 * math.pi * r * 2)):
            a = k / (2 * r)
            for dr in range(width):
                self.dot(x + (r + dr) * math.cos(a), y + (r + dr) * math.sin(a), c, 0)

    def text(self, x, y, s, c=(0.0, 0.0, 0.0), scale=2):
        from harness import font

        s = "".join(ch if ch in font.GLYPHS else " " for ch in s.upper())
        font.draw(self.img, int(x), int(y), s, c, scale)

    def rect(self, x0, y0, x1, y1, c):
        self.line(x0, y0, x1, y0, c, 0)
        self.line(x1, y0, x1, y1, c, 0)
        self.line(x1, y1, x0, y1, c, 0)
        self.line(x0, y1, x0, y0, c, 0)


def _decades(lo, hi):
    a, b = math.floor(math.log10(lo)), math.ceil(math.log10(hi))
    return a, max(b, a + 1)


def _tick_label(e, unit=""):
    v = 10.0 ** e
    if unit == "S":
        return (f"{v:g}" if e >= -3 else f"1E{e}") + "S"
    return f"1E{e}" if e < 0 else f"{v:g}"


def plot(path, rows, specs):
    """Error against time, log-log: a column per scene, a row per error figure."""
    from harness import png

    pw, ph, ml, mr, mt, mb = 470, 330, 62, 16, 30, 40
    metrics = [("RMSE", lambda r: r.err.rmse, RMSE_LEVELS),
               ("MAX ABS ERROR", lambda r: r.err.max_abs, MAX_LEVELS)]
    present = [c for c in CURVE_COLORS if any(r.curve == c for r in rows)]
    legend_h = 22 * ((len(present) + 2) // 3) + 10
    W = len(specs) * (pw + ml + mr)
    H = len(metrics) * (ph + mt + mb) + legend_h
    cv = Canvas(W, H)
    times = [r.time_s for r in rows if r.time_s > 0]
    tx0, tx1 = _decades(min(times), max(times))
    for mi, (mname, key, levels) in enumerate(metrics):
        vals = [key(r) for r in rows if math.isfinite(key(r)) and key(r) > 0]
        ey0, ey1 = _decades(min(vals + [min(levels)]), max(vals + [max(levels)]))
        for si, spec in enumerate(specs):
            ox, oy = si * (pw + ml + mr) + ml, mi * (ph + mt + mb) + mt

            def X(t, ox=ox):
                return ox + (math.log10(t) - tx0) / (tx1 - tx0) * pw

            def Y(e, oy=oy, ey0=ey0, ey1=ey1):
                return oy + ph - (math.log10(e) - ey0) / (ey1 - ey0) * ph

            grey = (0.88, 0.88, 0.88)
            for e in range(tx0, tx1):
                for m in (2, 5):
                    cv.line(X(m * 10.0 ** e), oy, X(m * 10.0 ** e), oy + ph, (0.95,) * 3, 0)
            for e in range(tx0, tx1 + 1):
                cv.line(X(10.0 ** e), oy, X(10.0 ** e), oy + ph, grey, 0)
                lab = _tick_label(e, "S")
                cv.text(int(X(10.0 ** e)) - 4 * len(lab), oy + ph + 8, lab)
            for e in range(ey0, ey1 + 1):
                cv.line(ox, Y(10.0 ** e), ox + pw, Y(10.0 ** e), grey, 0)
                lab = _tick_label(e)
                cv.text(ox - 8 * len(lab) - 6, int(Y(10.0 ** e)) - 5, lab)
            cv.rect(ox, oy, ox + pw, oy + ph, (0.3, 0.3, 0.3))
            cv.text(ox, oy - 20, f"{spec.name} {mname} vs TIME S (median)")
            srows = [r for r in rows if r.scene == spec.name]
            for lv in levels:
                cv.line(ox, Y(lv), ox + pw, Y(lv), (0.55, 0.55, 0.55), 0, dash=3)
            curves = sorted({r.curve for r in srows}, key=lambda c: list(CURVE_COLORS).index(c))
            for c in curves:
                pts = sorted([r for r in srows if r.curve == c and key(r) > 0],
                             key=lambda r: r.segments)
                col = CURVE_COLORS[c]
                for a, b in zip(pts, pts[1:]):
                    cv.line(X(a.time_s), Y(key(a)), X(b.time_s), Y(key(b)), col, 1,
                            dash=4 if c[0] == "eevee" else 0)
                for r in pts:
                    cv.square(X(r.time_s), Y(key(r)), col, 3, hollow=c[0] == "eevee")
            for lv in levels:
                best = cheapest(srows, lv, key)
                if best is not None:
                    cv.ring(X(best.time_s), Y(key(best)), (0.0, 0.0, 0.0), 7, 2)
    y = len(metrics) * (ph + mt + mb) + 6
    for i, c in enumerate(present):
        x = 20 + (i % 3) * (W // 3)
        yy = y + (i // 3) * 22
        cv.line(x, yy + 5, x + 30, yy + 5, CURVE_COLORS[c], 1, dash=4 if c[0] == "eevee" else 0)
        cv.square(x + 15, yy + 5, CURVE_COLORS[c], 3, hollow=c[0] == "eevee")
        cv.text(x + 40, yy, curve_label(c).replace("-", " "))
    png.write_png(path, cv.img)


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
    args.csv = os.path.join(out, "report.csv")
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
    write_csv(args.csv, rows)
    plot(os.path.join(out, "report.png"), rows, specs)
    write_report(os.path.join(out, "report.md"), args, rows, specs, eevee_state, "report.png",
                 seconds, (load0, load1))
    log(f"wrote {out}/report.md, report.csv, report.png ({len(rows)} points, {seconds:.0f} s)")


if __name__ == "__main__":
    classic_loader.run_main(main)
