"""The scaling benchmark of the generated trees (``bench_trees.py --scaling``): scenes of
many materials and lights, what updating, changing and moving them costs, a table, a log-log
plot and fitted exponents.

Only the extension's public interface is used (the update operator, property changes, moving
an object, rendering), so the same scenes can be measured on an older checkout: copy this
file, ``bench_trees.py`` and ``harness/tree_counts.py`` into its ``scripts/`` and run
it there.
"""

import math
import os
import statistics
import time

import numpy as np

KINDS = ("POINT", "SPOT", "SUN")


def build(materials, lights, objects=None, segments=12, rings=6):
    """``objects`` (4 x ``materials`` by default) small UV spheres on a grid sharing
    ``materials`` per-pixel classic materials (specular, each its own shininess), under
    ``lights`` lights cycling point, spot, sun (attenuated points and spots), seen from
    above. Deterministic: the same arguments make the same scene on any checkout."""
    import bpy

    from scenes import builders as scenes

    objects = 4 * materials if objects is None else objects
    scenes.clear()
    side = math.ceil(math.sqrt(objects))
    spacing = 2.5
    half = side * spacing / 2.0
    lens = 35.0
    height = 1.15 * half / (18.0 / lens)
    scenes.add_camera(location=(0.0, 0.0, height), rotation=(0.0, 0.0, 0.0), lens=lens,
                      resolution=(96, 96))
    mats = []
    for i in range(materials):
        hue = i / max(materials, 1)
        diffuse = (0.3 + 0.5 * hue, 0.6 - 0.4 * hue, 0.3 + 0.3 * math.sin(7.0 * hue) ** 2, 1.0)
        mats.append(scenes.add_material(
            f"M{i:03d}", use=True, diffuse=diffuse, ambient=(0.1, 0.1, 0.1, 1.0),
            specular=(0.5, 0.5, 0.5, 1.0), shininess=float(5 + (7 * i) % 100)))
    for j in range(objects):
        x = (j % side - (side - 1) / 2.0) * spacing
        y = (j // side - (side - 1) / 2.0) * spacing
        scenes.add_sphere(f"S{j:04d}", location=(x, y, 0.0), material=mats[j % materials],
                          segments=segments, rings=rings)
    share = 1.6 / lights
    for k in range(lights):
        kind = KINDS[k % 3]
        a = 2.0 * math.pi * k / lights
        r = half * (0.3 + 0.6 * ((k * 7) % 11) / 10.0)
        classic = dict(diffuse=(share, share, share * 0.9, 1.0),
                       specular=(share, share, share, 1.0))
        if kind != "SUN":
            classic.update(linear_attenuation=0.02, quadratic_attenuation=0.002)
        if kind == "SPOT":
            classic.update(spot_exponent=2.0, spot_size=math.radians(70.0))
        scenes.add_light(f"L{k:03d}", kind, (r * math.cos(a), r * math.sin(a), 4.0),
                         rotation=(math.radians(20.0) * math.sin(a), math.radians(20.0) *
                                   math.cos(a), 0.0), **classic)
    return bpy.context.scene


def drivers(bpy):
    """Every driver in the file: on materials' trees, node groups, lights, objects."""
    count = 0
    for coll in (bpy.data.materials, bpy.data.node_groups, bpy.data.objects, bpy.data.lights):
        for idb in coll:
            trees = [idb, getattr(idb, "node_tree", None)]
            for owner in trees:
                anim = getattr(owner, "animation_data", None) if owner is not None else None
                if anim is not None:
                    count += len(anim.drivers)
    return count


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def measure_cell(materials, lights, render=True, eevee=False, renders_dir=None, moves=15):
    """One scene of the grid: returns a dict of figures (seconds, counts)."""
    import bpy

    from classic_shading.addon.refresh import live
    from harness import render_setup
    from harness.tree_counts import node_count, per_pixel_count

    with live.suspended():
        scene = build(materials, lights)
        bpy.context.view_layer.update()
    row = {"objects": 4 * materials, "materials": materials, "lights": lights}
    row["update"] = _timed(lambda: bpy.ops.classic_shading.update_materials(scope="ALL"))
    row["drivers"] = drivers(bpy)
    mats = [bpy.data.materials[f"M{i:03d}"] for i in range(materials)]
    row["nodes_tree"] = statistics.mean(len(m.node_tree.nodes) for m in mats)
    row["nodes_compiled"] = node_count(mats[0].node_tree)
    row["nodes_per_pixel"] = per_pixel_count(mats[0].node_tree)

    light = bpy.data.objects["L000"]
    home = tuple(light.location)
    layer = bpy.context.view_layer

    def move(i, suspend):
        light.location = (home[0] + 0.3 * (i % 2 + 1), home[1], home[2])
        if suspend:
            with live.suspended():
                return _timed(layer.update)
        return _timed(layer.update)

    move(0, False)  # the first move after the update: a refresh records what is baked
    row["move_eval"] = statistics.median(move(i, True) for i in range(moves))
    row["move_refresh"] = statistics.median(move(i, False) for i in range(moves))
    light.location = home
    with live.suspended():
        layer.update()

    if render:
        render_setup.configure(scene, "cycles", (96, 96), 1)
        path = os.path.join(renders_dir or "/tmp", f"scaling_cycles_{materials}x{lights}.exr")
        row["cycles"] = _timed(lambda: render_setup.render_to(scene, path))
        row["cycles_warm"] = _timed(lambda: render_setup.render_to(scene, path))
        if eevee:
            render_setup.configure(scene, "eevee", (96, 96), 1)
            path = os.path.join(renders_dir or "/tmp",
                                f"scaling_eevee_{materials}x{lights}.exr")
            row["eevee"] = _timed(lambda: render_setup.render_to(scene, path))
            row["eevee_warm"] = _timed(lambda: render_setup.render_to(scene, path))

    # one light's classic colour changed: the automatic refresh regenerates what it feeds
    lcs = bpy.data.lights["L001" if lights > 1 else "L000"].classic_shading
    row["one_light"] = _timed(lambda: setattr(lcs, "diffuse", (0.05, 0.04, 0.03, 1.0)))
    # one material's shininess, then its mode (Gouraud: the modifier on its objects)
    mcs = mats[0].classic_shading
    row["one_material"] = _timed(lambda: setattr(mcs, "shininess", 77.0))
    row["one_gouraud"] = _timed(lambda: setattr(mcs, "mode", "GOURAUD"))
    # then a light's colour again: the modifier's light groups change in place (a checkout
    # from before the modifier's shared groups rebuilds its trees)
    row["gouraud_light"] = _timed(lambda: setattr(lcs, "diffuse", (0.06, 0.05, 0.04, 1.0)))
    # a light moved with that Gouraud material's objects lit by the modifier (re-evaluated)
    move(0, False)
    row["gouraud_move"] = statistics.median(move(i, False) for i in range(moves))
    light.location = home
    with live.suspended():
        layer.update()
    return row


COLUMNS = (("objects", "objects", "{:d}"), ("materials", "materials", "{:d}"),
           ("lights", "lights", "{:d}"), ("update", "update s", "{:.3f}"),
           ("one_material", "one material's shininess s", "{:.3f}"),
           ("one_gouraud", "one material to Gouraud s", "{:.3f}"),
           ("one_light", "one light's colour s", "{:.3f}"),
           ("gouraud_light", "one light's colour, a Gouraud material s", "{:.3f}"),
           ("move_eval", "light moved: evaluated s", "{:.5f}"),
           ("move_refresh", "light moved: evaluated + refresh s", "{:.5f}"),
           ("gouraud_move", "light moved, a Gouraud material: evaluated + refresh s",
            "{:.4f}"),
           ("cycles", "Cycles first render s", "{:.2f}"),
           ("cycles_warm", "Cycles second render s", "{:.2f}"),
           ("eevee", "EEVEE first render s", "{:.2f}"),
           ("drivers", "drivers", "{:d}"), ("nodes_tree", "nodes in a material's tree", "{:.0f}"),
           ("nodes_compiled", "compiled nodes (one material)", "{:d}"))


def table(rows):
    cols = [c for c in COLUMNS if any(c[0] in r for r in rows)]
    lines = ["| " + " | ".join(c[1] for c in cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(c[2].format(r[c[0]]) if c[0] in r else "" for c in cols)
                     + " |")
    return lines


FITTED = ("update", "one_material", "one_light", "move_eval", "move_refresh", "cycles")


def fit(rows, key):
    """log t = a + b log M + c log L, least squares: the exponents (b, c) of materials and
    lights (objects are 4 x materials, so b is theirs too); None with too few scenes."""
    pts = [(r["materials"], r["lights"], r[key]) for r in rows if r.get(key, 0) > 0]
    ms, ls = {p[0] for p in pts}, {p[1] for p in pts}
    if len(pts) < 2 or (len(ms) < 2 and len(ls) < 2):
        return None
    A = np.array([[1.0, math.log(m), math.log(l)] for m, l, _ in pts])
    y = np.array([math.log(t) for _, _, t in pts])
    if len(ms) < 2 or len(ls) < 2:  # one direction only: along the product M x L
        A = np.array([[1.0, math.log(m * l)] for m, l, _ in pts])
        (_, b), *_ = np.linalg.lstsq(A, y, rcond=None)
        return ("M x L", float(b))
    (_, b, c), *_ = np.linalg.lstsq(A, y, rcond=None)
    return (float(b), float(c))


def exponents(rows):
    lines = []
    for key in FITTED:
        f = fit(rows, key)
        if f is None:
            continue
        name = next(c[1] for c in COLUMNS if c[0] == key)
        if f[0] == "M x L":
            lines.append(f"- {name}: t ~ (materials x lights)^{f[1]:.2f}")
        else:
            lines.append(f"- {name}: t ~ materials^{f[0]:.2f} x lights^{f[1]:.2f}")
    return lines


PALETTE = ((0.85, 0.2, 0.15), (0.15, 0.45, 0.85), (0.2, 0.65, 0.25), (0.75, 0.5, 0.1),
           (0.55, 0.25, 0.7), (0.1, 0.6, 0.6))


def plot(rows, path, size=(480, 360)):
    """A log-log plot of each fitted time against materials x lights (one colour per
    figure, a dot per scene, a line through them in order), white ground, decade grid; PNG
    through harness.png (numpy only)."""
    from harness import png as _png

    w, h = size
    img = np.ones((h, w, 3))
    pad = 30
    series = [(PALETTE[i], sorted((r["materials"] * r["lights"], r[k]) for r in rows
                                  if r.get(k, 0) > 0)) for i, k in enumerate(FITTED)]
    series = [(color, p) for color, p in series if p]
    if not series:
        return
    xs = [x for _, p in series for x, _ in p]
    ys = [y for _, p in series for _, y in p]
    x0, x1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    x1, y1 = max(x1, x0 + 1), max(y1, y0 + 1)

    def at(x, y):
        u = (math.log10(x) - x0) / (x1 - x0)
        v = (math.log10(y) - y0) / (y1 - y0)
        return pad + u * (w - 2 * pad), h - pad - v * (h - 2 * pad)

    for d in range(x0, x1 + 1):
        px = int(round(at(10.0 ** d, 10.0 ** y0)[0]))
        img[pad:h - pad, max(px, 0):px + 1] = 0.8
    for d in range(y0, y1 + 1):
        py = int(round(at(10.0 ** x0, 10.0 ** d)[1]))
        img[max(py, 0):py + 1, pad:w - pad] = 0.8
    img[h - pad:h - pad + 1, pad:w - pad] = 0.0
    img[pad:h - pad, pad:pad + 1] = 0.0
    for color, pts in series:
        prev = None
        for x, y in pts:
            px, py = at(x, y)
            if prev is not None:
                for t in np.linspace(0.0, 1.0, 200):
                    qx = int(round(prev[0] + t * (px - prev[0])))
                    qy = int(round(prev[1] + t * (py - prev[1])))
                    if 0 <= qx < w and 0 <= qy < h:
                        img[qy, qx] = color
            ix, iy = int(round(px)), int(round(py))
            img[max(iy - 3, 0):iy + 4, max(ix - 3, 0):ix + 4] = color
            prev = (px, py)
    _png.write_png(path, img)


def legend():
    names = {0: "red", 1: "blue", 2: "green", 3: "orange", 4: "purple", 5: "teal"}
    return ", ".join(f"{names[i]}: {next(c[1] for c in COLUMNS if c[0] == k)}"
                     for i, k in enumerate(FITTED))
