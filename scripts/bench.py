"""Benchmark the Gouraud bake against plain numpy and against Cycles' own bake; print a table.

    python scripts/bench.py [--repeat N] [--quick] [options]
    blender -b --python scripts/bench.py -- [options]

1. The extension's bake (``update.bake_objects``) of a 1,000,000-vertex smooth grid lit by
   8 attenuated point lights with specular, split into its steps, with the straightforward
   float32 numpy evaluation of the same lighting (one block) beside it, and its peak memory.
2. Cycles' own bake of the equivalent per-pixel emission tree to a colour attribute
   (``bpy.ops.object.bake(type='EMIT', target='VERTEX_COLORS')``) on the same mesh, the time
   ratio, and how far the two bakes' vertex colours are apart.
3. Bake time and peak memory for 10k, 100k, 1M and 4M vertices x 1, 2, 4 and 8 lights.

Figures only (medians of repeated runs): nothing is asserted. The tables are printed and
written to out/bench/bench.md; progress goes to stderr.
"""

import argparse
import contextlib
import functools
import gc
import math
import os
import platform
import statistics
import sys
import time
import tracemalloc

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import classic_loader  # noqa: E402

SIZES = {"10k": 100, "100k": 316, "1M": 1000, "4M": 2000}  # grid side: side**2 vertices
LIGHT_COUNTS = (1, 2, 4, 8)
MAIN_SIZE, MAIN_LIGHTS = "1M", 8
WARMUP_SIDE = 30  # the little object Cycles' first (kernel-loading) bake is spent on


def parse(argv):
    p = argparse.ArgumentParser(prog="bench.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, metavar="N",
                   help="timed runs per figure, the median is reported (default 5; 2 with "
                        "--quick)")
    p.add_argument("--quick", action="store_true",
                   help="skip the 4M row and run fewer repeats (about a minute)")
    p.add_argument("--scale-repeat", type=int, metavar="N",
                   help="timed runs per cell of the scaling table (default: the smaller of "
                        "--repeat and 3; 1 for 4M, 1 for 1M with --quick)")
    p.add_argument("--cycles-repeat", type=int, default=1, metavar="N",
                   help="timed runs of Cycles' bake of the 1M mesh (default 1: it takes "
                        "tens of seconds)")
    p.add_argument("--no-cycles", action="store_true", help="leave out section 2 (Cycles)")
    p.add_argument("--sizes", nargs="+", choices=tuple(SIZES), metavar="SIZE",
                   help=f"rows of the scaling table, of {', '.join(SIZES)} (default: all; "
                        "no 4M with --quick)")
    p.add_argument("--out", default=os.path.join(classic_loader.ROOT, "out", "bench",
                                                 "bench.md"),
                   help="where the Markdown tables are written (default out/bench/bench.md)")
    args = p.parse_args(argv)
    if args.repeat is None:
        args.repeat = 2 if args.quick else 5
    for name in ("repeat", "scale_repeat", "cycles_repeat"):
        value = getattr(args, name)
        if value is not None and value < 1:
            p.error(f"--{name.replace('_', '-')} must be at least 1, not {value}")
    if args.sizes is None:
        args.sizes = [s for s in SIZES if not (args.quick and s == "4M")]
    args.sizes = [s for s in SIZES if s in args.sizes]
    return args


_T0 = time.perf_counter()


def log(message):
    print(f"bench.py: [{time.perf_counter() - _T0:5.0f} s] {message}", file=sys.stderr,
          flush=True)


# --- the machine --------------------------------------------------------------------------

def machine():
    import bpy
    import numpy as np

    model, family, number = platform.processor() or platform.machine(), None, None
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                key, _, value = line.partition(":")
                key, value = key.strip(), value.strip()
                if key == "model name":
                    model = value
                elif key == "cpu family" and family is None:
                    family = value
                elif key == "model" and number is None:
                    number = value
                if key == "" and model:
                    break
    except OSError:
        pass
    ident = f" (family {family} model {number})" if family and number else ""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (f"{model}{ident}, {os.cpu_count()} cores ({usable} usable); bpy "
            f"{bpy.app.version_string}, Python {platform.python_version()}, numpy "
            f"{np.__version__}")


# --- measuring ----------------------------------------------------------------------------

def timed(fn, repeat):
    """Seconds of ``repeat`` calls of ``fn``: (median, every run)."""
    times = []
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def _status_kb(key):
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError):
        pass
    return None


def _reset_hwm():
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")  # resets VmHWM (the peak resident set) to the current RSS
        return True
    except OSError:
        return False


def peak_memory(fn):
    """One untimed call of ``fn``: (tracemalloc peak bytes, resident-set peak growth bytes).

    tracemalloc sees every numpy array (numpy reports its data buffers to it) and Python
    object allocated during the call, not Blender's own C allocations; the peak resident
    set (VmHWM, reset through /proc/self/clear_refs) sees everything, Blender included.
    Either is None where it cannot be measured."""
    gc.collect()
    rss0 = _status_kb("VmRSS")
    hwm_ok = rss0 is not None and _reset_hwm()
    tracemalloc.start()
    try:
        fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    hwm = _status_kb("VmHWM") if hwm_ok else None
    return peak, (max(hwm - rss0, 0) if hwm is not None else None)


class Splits:
    """Seconds spent in the bake path's steps, by wrapping the functions it calls (a handful
    of calls per bake, so the wrapping costs nothing measurable)."""

    def __init__(self, update, bake_mod, gather_mod):
        self.targets = [
            ("gather", gather_mod, "gather"),
            ("read", update, "read_evaluated"),
            ("key", bake_mod, "bake_key"),
            ("plan", bake_mod, "plan"),
            ("agree", bake_mod, "_normals_agree"),
            ("light", bake_mod, "light_points"),
            ("write", bake_mod.Bake, "write"),
        ]
        self.runs = []

    @contextlib.contextmanager
    def installed(self):
        acc = {}
        originals = []

        def wrap(label, fn):
            @functools.wraps(fn)
            def wrapper(*a, **k):
                t0 = time.perf_counter()
                try:
                    return fn(*a, **k)
                finally:
                    acc[label] = acc.get(label, 0.0) + time.perf_counter() - t0
            return wrapper

        for label, owner, name in self.targets:
            fn = owner.__dict__[name]
            originals.append((owner, name, fn))
            setattr(owner, name, wrap(label, fn))
        try:
            yield acc
        finally:
            for owner, name, fn in originals:
                setattr(owner, name, fn)

    def run(self, fn):
        with self.installed() as acc:
            gc.collect()
            t0 = time.perf_counter()
            fn()
            acc["total"] = time.perf_counter() - t0
        self.runs.append(dict(acc))

    def median(self, key):
        return statistics.median(r.get(key, 0.0) for r in self.runs)

    def median_of(self, f):
        return statistics.median(f(r) for r in self.runs)


# --- the scene ----------------------------------------------------------------------------

def grid_mesh(name, side):
    """A side x side grid of smooth quads over [-2, 2]^2, curved into a shallow cap
    (z = -0.15 (x^2 + y^2)) so that the normals vary; built with foreach_set only."""
    import bpy
    import numpy as np

    u = np.linspace(-2.0, 2.0, side)
    x, y = np.meshgrid(u, u, indexing="xy")
    co = np.stack([x, y, -0.15 * (x * x + y * y)], axis=-1).astype(np.float32)
    i, j = np.meshgrid(np.arange(side - 1), np.arange(side - 1), indexing="xy")
    a = (j * side + i).ravel()
    quads = np.stack([a, a + 1, a + side + 1, a + side], axis=-1).astype(np.int32)
    F = len(a)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(side * side)
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.loops.add(4 * F)
    mesh.loops.foreach_set("vertex_index", quads.ravel())
    mesh.polygons.add(F)
    mesh.polygons.foreach_set("loop_start", np.arange(0, 4 * F, 4, dtype=np.int32))
    mesh.polygons.foreach_set("loop_total", np.full(F, 4, dtype=np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(F, dtype=bool))
    mesh.update()
    return mesh


def build_scene(side):
    """Camera, 8 attenuated point lights with specular, a shiny Gouraud material and the
    grid; returns (scene, object, material, lights)."""
    import bpy

    import scenes

    scenes.clear()
    scene = bpy.context.scene
    scenes.add_camera(location=(0.0, -3.0, 5.0), rotation=(math.radians(30), 0.0, 0.0))
    mat = scenes.add_material("Bench", use=True, mode="gouraud",
                              ambient=(0.2, 0.2, 0.2, 1.0), diffuse=(0.7, 0.5, 0.3, 1.0),
                              specular=(0.6, 0.6, 0.6, 1.0), shininess=30.0)
    lights = []
    for k in range(MAIN_LIGHTS):
        a = 2.0 * math.pi * k / MAIN_LIGHTS
        lights.append(scenes.add_light(
            f"Point {k}", "POINT", (1.5 * math.cos(a), 1.5 * math.sin(a), 0.8 + 0.1 * k),
            diffuse=(0.25, 0.22, 0.2, 1.0), specular=(0.3, 0.3, 0.3, 1.0),
            linear_attenuation=0.2, quadratic_attenuation=0.1))
    # Infinite viewer: Cycles' bake shades with the incoming direction along the normal (no
    # camera ray), so a local viewer's v would differ between the two bakes; the infinite
    # viewer's v is the camera axis in both.
    scene.classic_shading.local_viewer = False
    mesh = grid_mesh("Bench Grid", side)
    mesh.materials.append(mat)
    obj = bpy.data.objects.new("Bench Grid", mesh)
    scene.collection.objects.link(obj)
    return scene, obj, mat, lights


def replace_mesh(obj, mat, side):
    import bpy

    old = obj.data
    mesh = grid_mesh("Bench Grid", side)
    mesh.materials.append(mat)
    obj.data = mesh
    bpy.data.meshes.remove(old)
    return mesh


def use_lights(lights, count):
    for k, light in enumerate(lights):
        light.data.classic_shading.use = k < count


# --- reading results ----------------------------------------------------------------------

def read_colors(mesh, name):
    """(values (n, 4), domain) of a colour attribute."""
    import numpy as np

    attr = mesh.attributes[name]
    out = np.empty(len(attr.data) * 4, dtype=np.float32)
    attr.data.foreach_get("color", out)
    return out.reshape(-1, 4), attr.domain


def corner_vertices(mesh):
    import numpy as np

    out = np.empty(len(mesh.loops), dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", out)
    return out


@contextlib.contextmanager
def quiet_stdout():
    """Cycles' progress lines (C stdio) go to /dev/null meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


# --- formatting ---------------------------------------------------------------------------

def fmt_s(s):
    return f"{s:.3f}" if s < 10 else f"{s:.2f}"


def fmt_mb(b):
    return "n/a" if b is None else f"{b / 2**20:.1f}"


def fmt_runs(times):
    return ", ".join(f"{t:.2f}" for t in times)


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


# --- the benchmark ------------------------------------------------------------------------

def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    classic_loader.ensure_registered()
    import bpy
    import numpy as np

    from classic_shading.addon import bake as bake_mod
    from classic_shading.addon import gather as gather_mod
    from classic_shading.addon import live, render_setup, update
    from classic_shading.addon.lighting import mesh_geometry as mg
    from classic_shading.addon.lighting import vertex_lighting

    started = time.perf_counter()
    R = args.repeat
    report = ["# Classic Shading: bake benchmark", ""]
    report.append(f"Machine: {machine()}.")
    report.append("")
    report.append(
        f"Scene: an n x n grid of smooth quads, curved into a shallow cap (normals vary), "
        f"{MAIN_LIGHTS} point lights (attenuation 1, 0.2, 0.1; diffuse and specular), one "
        "material (ambient, diffuse, Blinn-Phong specular, shininess 30), infinite viewer, "
        "single colour, clamped. Times are medians of the runs named (wall clock, "
        "`time.perf_counter`); the automatic refresh is suspended (`live.suspended()`) "
        "throughout, so only what is timed runs.")
    report.append("")

    # Everything under live.suspended(): in background mode every depsgraph update would
    # otherwise run the automatic refresh at once (a read + hash of the mesh, or a bake).
    with live.suspended():
        side = SIZES[MAIN_SIZE]
        log(f"building the {side * side:,}-vertex grid")
        t0 = time.perf_counter()
        scene, obj, mat, lights = build_scene(side)
        build_s = time.perf_counter() - t0
        view_layer = bpy.context.view_layer
        log("update_materials operator (tree + one bake)")
        t0 = time.perf_counter()
        bpy.ops.classic_shading.update_materials()
        op_s = time.perf_counter() - t0
        V, C = len(obj.data.vertices), len(obj.data.loops)

        def bake():
            update.bake_objects(scene, view_layer, objects=[obj])

        # --- 1. our bake, split -----------------------------------------------------------
        log(f"section 1: bake_objects x {R}, {V:,} vertices, {MAIN_LIGHTS} lights")
        splits = Splits(update, bake_mod, gather_mod)
        for _ in range(R):
            splits.run(bake)
        log("section 1: peak memory (one traced run)")
        bake_peak, bake_rss = peak_memory(bake)
        main_cell = (splits.median("total"), list(r["total"] for r in splits.runs),
                     bake_peak, bake_rss)

        # the lighting alone, on the arrays the bake lights
        arrays = update.read_evaluated(obj, view_layer.depsgraph)
        gathered = gather_mod.gather(scene, view_layer)
        state, material = gathered.state, gathered.state.material(mat.name)
        M = arrays.matrix_world
        normals = np.zeros((V, 3))
        normals[arrays.poly.corner_vert] = mg.corner_normals_by(arrays, "BLENDER")
        world = mg.transform_points(M, arrays.poly.positions)
        world_n = mg.transform_normals(M, normals)
        P32, n32 = world.astype(np.float32), world_n.astype(np.float32)
        del arrays, normals
        light = vertex_lighting.light_points
        variants = [
            ("`light_points` as the bake calls it: float64 world arrays in, float32 blocks "
             f"of {vertex_lighting.BLOCK:,}",
             lambda: light(state, material, world, world_n, dtype=np.float32)),
            (f"`light_points`, float32 arrays in, blocks of {vertex_lighting.BLOCK:,}",
             lambda: light(state, material, P32, n32, dtype=np.float32)),
            ("straightforward float32 numpy: `light_points(..., block=N)`, float32 arrays "
             "in, one block of all N points",
             lambda: light(state, material, P32, n32, dtype=np.float32, block=V)),
        ]
        lit_rows = []
        for label, fn in variants:
            log(f"section 1: {label.split(':')[0]} x {R}")
            med, times = timed(fn, R)
            peak, _ = peak_memory(fn)
            lit_rows.append((label, med, times, peak))
        blocked = light(state, material, P32, n32, dtype=np.float32).front
        whole = light(state, material, P32, n32, dtype=np.float32, block=V).front
        block_diff = float(np.abs(blocked - whole).max())
        del blocked, whole, P32, n32, world, world_n

        log(f"section 1: the automatic refresh with nothing stale x {min(R, 3)}")
        refresh_s, refresh_times = timed(lambda: update.refresh(scene, view_layer), min(R, 3))

        own = 24 * V  # V x 3 float32 positions + V x 3 float32 vertex normals
        total = splits.median("total")
        plan_prep = splits.median_of(lambda r: r["plan"] - r["light"])
        other = splits.median_of(lambda r: r["total"] - r["gather"] - r["read"] - r["key"]
                                 - r["plan"] - r["write"])

        def share(s):
            return f"{100.0 * s / total:.0f}%"

        report += [f"## 1. Gouraud bake: {V:,} vertices ({C:,} corners), {MAIN_LIGHTS} point "
                   "lights", "",
                   f"`update.bake_objects(scene, view_layer, objects=[obj])`, median of {R} "
                   f"runs (each: {fmt_runs(splits.runs and [r['total'] for r in splits.runs])}"
                   " s). Steps timed by wrapping the functions the bake calls.", ""]
        rows = [
            ("**total** (`update.bake_objects`)", fmt_s(total), "100%"),
            ("gather the scene state (`gather.gather`)", fmt_s(splits.median("gather")),
             share(splits.median("gather"))),
            ("read the evaluated mesh (`mesh_read.read_evaluated`)",
             fmt_s(splits.median("read")), share(splits.median("read"))),
            ("bake key: hash of state + mesh arrays (`bake.bake_key`)",
             fmt_s(splits.median("key")), share(splits.median("key"))),
            ("lighting (`vertex_lighting.light_points`, float32)",
             fmt_s(splits.median("light")), share(splits.median("light"))),
            ("`bake.plan` besides lighting: world transform, corner normals to vertices, "
             "RGBA, `_normals_agree`", fmt_s(plan_prep), share(plan_prep)),
            ("... of which `bake._normals_agree`", fmt_s(splits.median("agree")),
             share(splits.median("agree"))),
            ("write the colour attribute (`Bake.write`: `foreach_set`)",
             fmt_s(splits.median("write")), share(splits.median("write"))),
            ("the rest (`view_layer.update`, checks)", fmt_s(other), share(other)),
        ]
        report += table(("step", "median s", "share"), rows)
        report += ["", "Peak extra memory of one bake (a separate, untimed run), against the "
                   f"mesh's own position + normal arrays (V x 3 float32 each = 24 B/vertex = "
                   f"{fmt_mb(own)} MB):", ""]
        mem_rows = [("tracemalloc peak (numpy arrays + Python objects made during the bake)",
                     fmt_mb(bake_peak), f"{bake_peak / V:.0f}", f"{bake_peak / own:.1f}x")]
        if bake_rss is not None:
            mem_rows.append(("peak resident set growth (VmHWM after - VmRSS before; Blender's "
                             "own allocations included)", fmt_mb(bake_rss),
                             f"{bake_rss / V:.0f}", f"{bake_rss / own:.1f}x"))
        report += table(("measure", "MB", "B/vertex", "x position+normal"), mem_rows)
        report += ["", f"The lighting alone on the same {V:,} world-space points and normals "
                   f"(median of {R}; peak: tracemalloc, separate run):", ""]
        rows = [(label, fmt_s(med), fmt_runs(times), fmt_mb(peak))
                for label, med, times, peak in lit_rows]
        report += table(("variant", "median s", "runs s", "peak extra MB"), rows)
        report += ["", f"Blocked and one-block colours differ by at most {block_diff:.1e}. "
                   f"`update_materials` operator (tree + one bake): {op_s:.2f} s, 1 run; "
                   f"building the grid: {build_s:.2f} s. The automatic refresh with nothing "
                   f"stale (`update.refresh`: mesh read + hash for the bake key, tree "
                   f"signature check), which runs on every depsgraph update: "
                   f"{fmt_s(refresh_s)} s (median of {len(refresh_times)}).", ""]

        # --- 2. Cycles' bake --------------------------------------------------------------
        if not args.no_cycles:
            report += cycles_section(args, scene, obj, mat, view_layer, total, bake_mod,
                                     render_setup, read_colors, corner_vertices)
            mat.classic_shading.mode = "gouraud"

        # --- 3. scaling -------------------------------------------------------------------
        report += scaling_section(args, scene, obj, mat, lights, view_layer, update, main_cell)

    elapsed = time.perf_counter() - started
    report += ["", f"Whole benchmark: {elapsed:.0f} s (`bench.py "
               f"{' '.join(classic_loader.script_args(argv)) or '(defaults)'}`).", ""]
    text = "\n".join(report)
    out = os.path.abspath(args.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as fh:
        fh.write(text)
    print(text)
    log(f"wrote {out}")


def cycles_section(args, scene, obj, mat, view_layer, ours_s, bake_mod, render_setup,
                   read_colors, corner_vertices):
    import bpy
    import numpy as np

    mesh = obj.data
    V = len(mesh.vertices)
    ours, domain = read_colors(mesh, bake_mod.GOURAUD)  # the last bake of section 1
    mat.classic_shading.mode = "pixel"
    log("section 2: the per-pixel tree (update_materials operator)")
    bpy.ops.classic_shading.update_materials()  # the per-pixel tree; no bake in pixel mode
    render_setup.configure(scene, "cycles", None, 1, exr=True)
    scene.render.bake.target = "VERTEX_COLORS"

    def prepare(target):
        m = target.data
        attr = m.color_attributes.get("bench_cycles") or \
            m.color_attributes.new("bench_cycles", "FLOAT_COLOR", "POINT")
        m.color_attributes.active_color = attr
        if hasattr(m.color_attributes, "active"):
            m.color_attributes.active = attr
        for o in view_layer.objects:
            o.select_set(False)
        target.select_set(True)
        view_layer.objects.active = target

    def cycles_bake():
        with quiet_stdout():
            result = bpy.ops.object.bake(type="EMIT", target="VERTEX_COLORS")
        if result != {"FINISHED"}:
            raise SystemExit(f"bench.py: error: Cycles' bake returned {result}")

    log("section 2: Cycles' first bake (warm-up object)")
    small = bpy.data.objects.new("Warm-up", grid_mesh("Warm-up", WARMUP_SIDE))
    small.data.materials.append(mat)
    scene.collection.objects.link(small)
    prepare(small)
    obj.hide_render = True  # else Cycles syncs (and builds the BVH of) the big mesh too
    warm_s, _ = timed(cycles_bake, 1)
    obj.hide_render = False
    small_mesh = small.data
    bpy.data.objects.remove(small)
    bpy.data.meshes.remove(small_mesh)
    prepare(obj)
    log(f"section 2: Cycles' bake x {args.cycles_repeat}, {V:,} vertices")
    cyc_s, cyc_times = timed(cycles_bake, args.cycles_repeat)
    log("section 2: comparing")
    theirs, _ = read_colors(mesh, "bench_cycles")
    if domain == "CORNER":
        theirs = theirs[corner_vertices(mesh)]
    diff = np.abs(ours[:, :3] - theirs[:, :3])
    note = "" if args.cycles_repeat > 1 else \
        " (1 run: --repeat is not applied to it, each run takes tens of seconds; " \
        "--cycles-repeat N for more)"
    rows = [
        (f"Cycles' bake, {V:,} vertices, {args.cycles_repeat} run(s){note}", f"{fmt_s(cyc_s)} s",
         fmt_runs(cyc_times)),
        ("our bake (section 1, total)", f"{fmt_s(ours_s)} s", ""),
        ("ratio Cycles / ours", f"{cyc_s / ours_s:.1f}x", ""),
        (f"Cycles' first bake in the process ({WARMUP_SIDE ** 2}-vertex warm-up object: "
         "kernel and shader set-up, not counted above)", f"{fmt_s(warm_s)} s", ""),
        (f"max abs difference of the colours at the vertices ({domain} domain, RGB)",
         f"{diff.max():.2e}", ""),
        ("mean abs difference", f"{diff.mean():.2e}", ""),
        ("range of our colours (min .. max; clamped to 1 at)",
         f"{ours[:, :3].min():.3f} .. {ours[:, :3].max():.3f}; "
         f"{100.0 * (ours[:, :3] >= 1.0).mean():.1f}%", ""),
    ]
    return [f"## 2. Cycles' own bake of the per-pixel tree, same mesh", "",
            "`bpy.ops.object.bake(type='EMIT', target='VERTEX_COLORS')` of the classic "
            "per-pixel (mode \"pixel\") emission tree into a FLOAT_COLOR point attribute: "
            "Cycles, CPU, 1 sample, the object selected and active. Cycles evaluates the "
            "tree at every corner at the vertex, which is the Gouraud colour of that vertex "
            "up to float32 (both clamped).", ""] + \
        table(("figure", "value", "runs s"), rows) + [""]


def scaling_section(args, scene, obj, mat, lights, view_layer, update, main_cell):
    main_V = SIZES[MAIN_SIZE] ** 2
    results = {}
    for size in args.sizes:
        side = SIZES[size]
        if args.scale_repeat is not None:
            runs = args.scale_repeat
        elif size == "4M" or (args.quick and size == "1M"):
            runs = 1
        else:
            runs = min(args.repeat, 3)
        if len(obj.data.vertices) == side * side:
            mesh = obj.data
        else:
            log(f"section 3: building the {side * side:,}-vertex grid")
            mesh = replace_mesh(obj, mat, side)
        V = len(mesh.vertices)
        for count in LIGHT_COUNTS:
            if V == main_V and count == MAIN_LIGHTS:
                results[size, count] = main_cell + (len(main_cell[1]), True)
                continue
            use_lights(lights, count)
            log(f"section 3: {V:,} vertices x {count} light(s): 1 traced + {runs} timed")

            def bake():
                update.bake_objects(scene, view_layer, objects=[obj])

            peak, rss = peak_memory(bake)  # also the warm-up run of the cell
            med, times = timed(bake, runs)
            results[size, count] = (med, times, peak, rss, runs, False)
        results[size, "V"] = V
    use_lights(lights, len(lights))

    out = ["## 3. Scaling: bake time and peak extra memory", "",
           "`update.bake_objects` of the grid, s (median of the runs in brackets; the 8-light "
           f"{MAIN_SIZE} cell is section 1's). Each cell first runs one untimed traced bake, "
           "which also warms it up.", ""]
    header = ("vertices",) + tuple(f"{k} light{'s' * (k > 1)}" for k in LIGHT_COUNTS) + \
        ("8 lights: ns per vertex",)
    rows = []
    for size in args.sizes:
        V = results[size, "V"]
        cells = [f"{fmt_s(results[size, k][0])} ({results[size, k][4]})" for k in LIGHT_COUNTS]
        rows.append((f"{V:,}",) + tuple(cells) +
                    (f"{1e9 * results[size, 8][0] / V:.0f}",))
    out += table(header, rows)
    out += ["", "Peak extra memory, MB: tracemalloc peak (numpy + Python) / resident-set "
            "growth (Blender included); B/vertex of the tracemalloc peak at 8 lights.", ""]
    header = ("vertices",) + tuple(f"{k} light{'s' * (k > 1)}" for k in LIGHT_COUNTS) + \
        ("8 lights: B/vertex", "x position+normal")
    rows = []
    for size in args.sizes:
        V = results[size, "V"]
        cells = [f"{fmt_mb(results[size, k][2])} / {fmt_mb(results[size, k][3])}"
                 for k in LIGHT_COUNTS]
        peak8 = results[size, 8][2]
        rows.append((f"{V:,}",) + tuple(cells) + (f"{peak8 / V:.0f}", f"{peak8 / (24 * V):.1f}x"))
    out += table(header, rows)
    return out


if __name__ == "__main__":
    classic_loader.run_main(main)
