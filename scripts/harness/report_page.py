"""The page of ``scripts/report.py`` (error against run time): its Markdown, its CSV and its
plot, written from the measured rows alone. ``report.py`` measures; this turns the numbers into
words and pictures, so that a page can be made (and tested) from any set of rows."""

from __future__ import annotations

import csv
import math
import os
import statistics
from dataclasses import dataclass

import numpy as np

# The error levels the page judges against (what "cheapest under each level" means), and how
# close a highlight's peak must come to count as found.
RMSE_LEVELS = (3e-2, 1e-2, 3e-3, 1e-3, 3e-4)
MAX_LEVELS = (1e-1, 3e-2, 1e-2, 3e-3)
PEAK_VALUE_OK = 0.01  # luminance
PEAK_POSITION_OK = 1.0  # pixels
MODES = ("flat", "gouraud", "pixel")  # the order the conclusions name them in
PAGE, CSV, PLOT = "report.md", "report.csv", "report.png"  # what ``write`` makes


@dataclass
class Run:
    """What the page says about the sweep besides its rows: the machine, the options, the
    time it took and what became of EEVEE."""

    machine: str
    bpy: str
    command: str  # how the sweep was made, as a user types it
    repeat: int
    supersample: int
    seconds: float
    load: tuple  # (at the start, at the end)
    eevee: bool  # asked for
    eevee_ok: bool = True
    eevee_why: str = ""
    eevee_gpu: str | None = None
    eevee_modes: tuple = ()
    eevee_levels: tuple = ()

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


def _intro(run):
    return [
        "# Classic Shading: accuracy against cost",
        "",
        f"Machine: {run.machine}. Load average {run.load[0]:.2f} at the start, "
        f"{run.load[1]:.2f} at the end (other work on the machine shows in the times). Cycles "
        f"on the CPU, every thread; {run.repeat} timed runs per point after one warm-up run, "
        f"the median reported; the whole sweep took {run.seconds:.0f} s.",
        "",
        "**What is timed**: `classic_shading.update_materials` (building the node tree and, "
        "for flat and Gouraud, baking the mesh attributes) plus the render and reading its "
        "EXR back. **What is compared**: the render against the float64 image of the *ideal* "
        "surface (ray-quadric intersection, exact normal, the same equation in numpy), not "
        "against the tessellated mesh. 1 sample per pixel (Box filter 0.01) against "
        "pixel-centre rays; 4 and 16 samples (Box filter of width 1) against the pixel's "
        f"area average ({run.supersample}x{run.supersample} rays). RMSE and max abs error "
        "(RGB) over the pixels that both the ideal surface and the mesh cover fully "
        "(ideal coverage 1, alpha >= 0.999); the silhouette is counted apart: "
        "*coverage err* is the sum over the image of |alpha - ideal coverage|, in pixels (a "
        "coarse mesh lies inside the surface). *Peak value err*: the render's brightest "
        "luminance minus the ideal's, within "
        f"12 % of the image size of the ideal highlight; *peak pos err*: the distance between "
        "the two peaks' centroids (pixels within 5 % of the peak), in pixels.",
        "",
    ]


def _eevee_line(run):
    if not run.eevee:
        return ["EEVEE: not run (`--no-eevee` or `--quick`).", ""]
    if not run.eevee_ok:
        return [f"EEVEE: **does not run here** ({run.eevee_why}); Cycles only.", ""]
    return [f"EEVEE: {', '.join(run.eevee_modes)} at "
            f"{', '.join(f'{a}x{b}' for a, b in run.eevee_levels)}, 1 sample "
            f"(filter 0.01), GPU: {run.eevee_gpu or 'unknown'}; its first "
            "run, which compiles the shaders, is in the CSV (`first_s`).", ""]


def _plot_legend(rows, specs, plot_name):
    lines = [f"![error against time]({plot_name})", "",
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
    return lines + [""]


def _eevee_conclusion(rows):
    ee = [r for r in rows if r.engine == "eevee"]
    if not ee:
        return []
    cy = {(r.scene, r.mode, r.segments, r.spp): r for r in rows if r.engine == "cycles"}
    ratios = [r.time_s / cy[(r.scene, r.mode, r.segments, 1)].time_s for r in ee
              if (r.scene, r.mode, r.segments, 1) in cy]
    deltas = [r.err.rmse - cy[(r.scene, r.mode, r.segments, 1)].err.rmse for r in ee
              if (r.scene, r.mode, r.segments, 1) in cy]
    return ["### EEVEE", "",
            f"- EEVEE takes {statistics.median(r.time_s for r in ee):.2f} s a point "
            f"(median; {statistics.median(ratios):.0f}x Cycles at the same point), its "
            f"first run {statistics.median(r.first_s for r in ee):.1f} s; its RMSE "
            f"differs from Cycles' by {min(deltas):+.1e} to {max(deltas):+.1e} (half "
            "float EXR, 10-bit normals): the tessellation error is the same."]


def _conclusions_section(rows, specs):
    lines = ["## Conclusions", ""]
    for spec in specs:
        rs = [r for r in rows if r.scene == spec.name]
        lines += [f"### {spec.name}", ""]
        lines += [f"- {s}" for s in conclusions(rs)]
        lines.append("")
    return lines + _eevee_conclusion(rows) + [""]


def _cheapest_table(spec, rows):
    cyc = [r for r in rows if r.scene == spec.name and r.engine == "cycles"]
    lines = [f"## Cheapest point under each error level: {spec.name}", "",
             "| level | RMSE: cheapest | RMSE: Gouraud | RMSE: flat | max abs: cheapest |",
             "|---|---|---|---|---|"]
    for lv in sorted(set(RMSE_LEVELS) | set(MAX_LEVELS), reverse=True):
        cells = [fmt_row(cheapest(cyc, lv, lambda r: r.err.rmse)),
                 fmt_row(cheapest([r for r in cyc if r.mode == "gouraud"], lv,
                                  lambda r: r.err.rmse)),
                 fmt_row(cheapest([r for r in cyc if r.mode == "flat"], lv,
                                  lambda r: r.err.rmse)),
                 fmt_row(cheapest(cyc, lv, lambda r: r.err.max_abs))]
        lines.append(f"| {lv:g} | " + " | ".join(cells) + " |")
    return lines + [""]


def _scene_table(spec, rows):
    rs = [r for r in rows if r.scene == spec.name]
    if not rs:
        return []
    r0 = rs[0]
    return [f"## {spec.name}: semi-axes {' x '.join(f'{x:g}' for x in spec.radii)}, "
            f"shininess {spec.material['shininess']:g}, {r0.width}x{r0.height} px", "",
            *md_table(rs), ""]


def markdown(run, rows, specs, plot_name=PLOT, csv_name=CSV):
    """The page's Markdown from the sweep's ``rows`` (``report.Row``: the figures of each
    point) and ``specs`` (each scene's name, ``radii`` and ``material['shininess']``)."""
    lines = _intro(run) + _eevee_line(run) + _plot_legend(rows, specs, plot_name)
    lines += _conclusions_section(rows, specs)
    for spec in specs:
        lines += _cheapest_table(spec, rows)
    for spec in specs:
        lines += _scene_table(spec, rows)
    lines += [f"CSV: `{csv_name}` (the same rows). Made by `{run.command}` "
              f"on bpy {run.bpy}.", ""]
    return "\n".join(lines)


def write(folder, run, rows, specs):
    """``folder``/report.csv, report.png and report.md from the measured rows."""
    write_csv(os.path.join(folder, CSV), rows)
    plot(os.path.join(folder, PLOT), rows, specs)
    with open(os.path.join(folder, PAGE), "w") as fh:
        fh.write(markdown(run, rows, specs))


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
