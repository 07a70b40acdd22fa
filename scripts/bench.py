"""Benchmark the Gouraud bake against plain numpy and against Cycles' own bake; print tables.

    python scripts/bench.py [--repeat N] [--quick] [options]
    blender -b --python scripts/bench.py -- [options]

1. The extension's bake (``update.bake_objects``) of a 1,000,000-vertex smooth grid lit by
   8 attenuated point lights with specular, split into its steps, with the straightforward
   float32 numpy evaluation of the same lighting (all points at once) beside it, and its
   peak memory.
2. Cycles' own bake of the equivalent per-pixel emission tree to a colour attribute
   (``bpy.ops.object.bake(type='EMIT', target='VERTEX_COLORS')``) on the same mesh, the time
   ratio, and how far the two bakes' vertex colours are apart.
3. Bake time and peak memory for 10k, 100k, 1M and 4M vertices x 1, 2, 4 and 8 lights.
4. The Classic Shading modifier (Geometry Nodes) on the same mesh: from "light moved" to
   "evaluated mesh holds the new colours" (the depsgraph's evaluation), beside the numpy
   bake of the same change; the time the tree takes to build; how far the
   modifier's colours are from the bake's (``--modifier-only``: this section alone); and
   the peak memory beside the mesh of the modifier, the numpy bake and Cycles' bake, each
   measured in a fresh process of its own (``--no-memory`` leaves it out).
5. The limit: the same equation as a compiled loop (``harness/limit.py``, built with ``cc``
   at run time), vectorized and on every core, on the grid's float32 arrays; one table of
   the limit, the modifier, the numpy bake and Cycles' bake (seconds, CPU seconds, the ratio
   of each to the limit, peak memory beside the mesh). ``--no-limit`` leaves it out.

Figures only (medians of repeated runs): nothing is asserted. This script measures (the
``Bench.measure_*`` methods return each section's figures as a dict);
``harness/bench_page.py`` writes the tables from them, printed and written to
out/bench/bench.md; progress goes to stderr. On two busy cores (load 5) the default run took
about four minutes and --quick about 80 s, a third to a half of it Cycles' bake; --no-cycles
leaves that out. Section 4's memory table adds three fresh processes (about 30 s, and Cycles'
bake of the 1M mesh in the third; --no-memory leaves them out).
"""

import argparse
import contextlib
import functools
import gc
import json
import math
import os
import statistics
import subprocess
import sys
import time
import tracemalloc

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import bench_page, classic_loader
from harness.bench_host import machine, timed

SIZES = {"10k": 100, "100k": 316, "1M": 1000, "4M": 2000}  # grid side: side**2 vertices
LIGHT_COUNTS = (1, 2, 4, 8)
MAIN_SIZE, MAIN_LIGHTS = "1M", 8
WARMUP_SIDE = 30  # the little object Cycles' first bake (its fixed cost) is spent on
CYCLES_ATTRIBUTE = "bench_cycles"
# How far Cycles' own bake of the per-pixel tree may be from our bake at the vertices (RGB):
# a measured ceiling, about twice the worst measured (2.6e-5 on 4.2.23, 4.8e-5 on 5.3.1, 1M
# vertices): Cycles shades each vertex in float32 with its own stored normal (16-bit on 5.x).
# tests/renders/test_cycles_bake.py holds it on a small grid; section 2 shows it beside its figure.
CYCLES_BAKE_BOUND = 1e-4
OWN_BYTES = 24  # per vertex: V x 3 float32 positions + V x 3 float32 normals
MEMORY_BACKENDS = ("modifier", "numpy", "cycles")

_T0 = time.perf_counter()
_PLAN = []  # shading_modifier.plan as the extension ships it (see light_with_modifier)


def light_with_modifier(on):
    """Whether ``update_materials`` lights Gouraud with the Classic Shading modifier (what
    ships) or leaves every object to the numpy bake, as it does for a mesh the modifier
    cannot light (``shading_modifier.plan`` saying None: the benchmark's patch, not the
    extension's)."""
    from classic_shading.addon.modifier import shading_modifier

    if not _PLAN:
        _PLAN.append(shading_modifier.plan)
    shading_modifier.plan = _PLAN[0] if on else (lambda *args, **kwargs: None)


def parse(argv):
    p = classic_loader.ArgumentParser(prog="bench.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, metavar="N",
                   help="timed runs per figure of sections 1 and 3, the median is reported "
                        "(default 5; 2 with --quick)")
    p.add_argument("--quick", action="store_true",
                   help="no 4M row and fewer repeats (about a minute)")
    p.add_argument("--scale-repeat", type=int, metavar="N",
                   help="timed runs per cell of the scaling table (default: --repeat; at "
                        "most 3 for 4M)")
    p.add_argument("--cycles-repeat", type=int, default=1, metavar="N",
                   help="timed runs of Cycles' bake of the 1M mesh (default 1: one takes "
                        "tens of seconds)")
    p.add_argument("--no-cycles", action="store_true", help="leave out section 2 (Cycles)")
    p.add_argument("--no-modifier", action="store_true",
                   help="leave out section 4 (the Geometry Nodes modifier)")
    p.add_argument("--modifier-only", action="store_true",
                   help="section 4 alone (the modifier against the numpy bake)")
    p.add_argument("--no-memory", action="store_true",
                   help="leave out section 4's memory table (three fresh processes)")
    p.add_argument("--no-limit", action="store_true",
                   help="leave out section 5 (the compiled limit; it needs cc)")
    p.add_argument("--memory-child", choices=MEMORY_BACKENDS, help=argparse.SUPPRESS)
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


def log(message):
    print(f"bench.py: [{time.perf_counter() - _T0:4.0f} s] {message}", file=sys.stderr,
          flush=True)


# --- the machine --------------------------------------------------------------------------

def load_average():
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "n/a"


# --- measuring ----------------------------------------------------------------------------

def peak_memory(fn):
    """Peak bytes allocated during one (untimed) call of ``fn``, above what was allocated
    before it, as tracemalloc sees it: every numpy array (numpy reports its data buffers to
    tracemalloc) and Python object, not Blender's own C allocations."""
    gc.collect()
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


class Splits:
    """Seconds (and, in a traced run, peak memory) of the bake path's steps, by wrapping the
    functions it calls: a handful of calls per bake, so the wrapping costs nothing
    measurable. Whichever of the functions exist are wrapped (the fast path's
    ``bake.prepare`` / ``VertexBake`` and the general path's ``read_evaluated`` /
    ``bake_key`` / ``plan`` alike); a step nested in one of its own label counts once."""

    STEPS = (
        ("gather", "gather", "gather"),
        ("read", "bake", "prepare"),
        ("read", "update", "read_evaluated"),
        ("key", "bake", "VertexBake.key"),
        ("key", "bake", "GeneralBake.key"),
        ("key", "bake", "bake_key"),
        ("plan", "bake", "VertexBake.plan"),
        ("plan", "bake", "GeneralBake.plan"),
        ("plan", "bake", "plan"),
        ("agree", "bake", "_normals_agree"),
        ("light", "bake", "light_points"),
        ("write", "bake", "Bake.write"),
    )

    def __init__(self, modules):
        self.targets = []  # (label, owner, attribute name, shown name)
        for label, module, path in self.STEPS:
            owner, *rest = [modules[module]] + path.split(".")
            for part in rest[:-1]:
                owner = getattr(owner, part, None)
            if owner is not None and rest[-1] in vars(owner):
                self.targets.append((label, owner, rest[-1], f"{module}.{path}"))
        self.runs = []
        self.peaks = {}  # label -> peak bytes above the step's start (traced run)
        self.seen = {}  # label -> names of the functions that ran under it
        self.light_input = None  # dtype of the points the bake lit

    def names(self, label):
        """The functions that ran under ``label`` (those wrapped, if none ran)."""
        return self.seen.get(label) or [n for lb, _, _, n in self.targets if lb == label]

    @contextlib.contextmanager
    def installed(self, acc, traced):
        stack = []  # traced: [bytes at the step's start, highest bytes seen inside]
        depth = {}

        def enter():
            if traced:
                cur, peak = tracemalloc.get_traced_memory()
                if stack:
                    stack[-1][1] = max(stack[-1][1], peak)
                tracemalloc.reset_peak()
                stack.append([cur, cur])

        def leave(label):
            if traced:
                _, peak = tracemalloc.get_traced_memory()
                start, high = stack.pop()
                high = max(high, peak)
                self.peaks[label] = max(self.peaks.get(label, 0), high - start)
                tracemalloc.reset_peak()
                if stack:
                    stack[-1][1] = max(stack[-1][1], high)

        def wrap(label, fn, name=None):
            @functools.wraps(fn)
            def wrapper(*a, **k):
                if name is not None:
                    names = self.seen.setdefault(label, [])
                    if name not in names:
                        names.append(name)
                if label == "light" and len(a) > 2:
                    self.light_input = getattr(a[2], "dtype", None)
                if depth.get(label):
                    return fn(*a, **k)
                depth[label] = 1
                enter()
                t0, c0 = time.perf_counter(), time.process_time()
                try:
                    return fn(*a, **k)
                finally:
                    acc[label] = acc.get(label, 0.0) + time.perf_counter() - t0
                    cpu = label + " cpu"
                    acc[cpu] = acc.get(cpu, 0.0) + time.process_time() - c0
                    leave(label)
                    depth[label] = 0
            return wrapper

        originals = []
        for label, owner, attr, name in self.targets:
            fn = vars(owner)[attr]
            originals.append((owner, attr, fn))
            setattr(owner, attr, wrap(label, fn, name))
        try:
            yield wrap
        finally:
            for owner, attr, fn in originals:
                setattr(owner, attr, fn)

    def run(self, fn):
        """One timed run of ``fn``, its steps timed."""
        acc = {}
        with self.installed(acc, traced=False) as wrap:
            gc.collect()
            wrap("total", fn)()
        self.runs.append(acc)

    def traced_run(self, fn):
        """One untimed run under tracemalloc: the peak of the whole and of every step."""
        gc.collect()
        tracemalloc.start()
        try:
            with self.installed({}, traced=True) as wrap:
                wrap("total", fn)()
        finally:
            tracemalloc.stop()
        return self.peaks["total"]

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

    from scenes import builders as scenes

    scenes.clear()
    scene = bpy.context.scene
    scenes.add_camera(location=(0.0, -3.0, 5.0), rotation=(math.radians(30), 0.0, 0.0))
    mat = scenes.add_material("Bench", use=True, mode="GOURAUD",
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


def overhead_tree(light):
    """A Nodes modifier's tree that stores Position + the light's location as a colour: what
    any modifier that depends on the light costs, without the equation."""
    import bpy

    tree = bpy.data.node_groups.new("bench overhead", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    gin, gout = tree.nodes.new("NodeGroupInput"), tree.nodes.new("NodeGroupOutput")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = light
    add = tree.nodes.new("ShaderNodeVectorMath")
    tree.links.new(tree.nodes.new("GeometryNodeInputPosition").outputs[0], add.inputs[0])
    tree.links.new(info.outputs["Location"], add.inputs[1])
    store = tree.nodes.new("GeometryNodeStoreNamedAttribute")
    store.data_type, store.domain = "FLOAT_COLOR", "POINT"
    store.inputs["Name"].default_value = "bench_overhead"
    tree.links.new(gin.outputs[0], store.inputs["Geometry"])
    tree.links.new(add.outputs[0], store.inputs["Value"])
    tree.links.new(store.outputs[0], gout.inputs[0])
    return tree


def proc_status():
    """{field: bytes} of VmRSS (resident now) and VmHWM (the peak since the last reset)."""
    out = {}
    with open("/proc/self/status") as fh:
        for line in fh:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                out[key] = int(value.split()[0]) * 1024
    return out


def reset_peak():
    """Linux: the peak resident memory (VmHWM) set back to what is resident now."""
    with open("/proc/self/clear_refs", "w") as fh:
        fh.write("5")


def memory_child(backend):
    """In a fresh process: the 1M grid built, its trees made and the scene evaluated once in
    per-pixel mode (nothing lit per vertex); the peak reset there; then ``backend`` lights
    the mesh (Gouraud) and a light move is lit again. Prints one JSON line: the resident
    memory at the reset and the peak above it, Blender's own allocations included (the
    evaluated mesh, attribute storage, field buffers, Cycles' scene and kernels)."""
    import bpy

    from classic_shading.addon.modifier import shading_modifier
    from classic_shading.addon.refresh import live, update

    with live.suspended():
        light_with_modifier(backend == "modifier")
        scene, obj, mat, lights = build_scene(SIZES[MAIN_SIZE])
        mat.classic_shading.mode = "PIXEL"
        bpy.ops.classic_shading.update_materials()
        view_layer = bpy.context.view_layer
        view_layer.update()
        if backend == "cycles":
            from harness import render_setup

            render_setup.configure(scene, "cycles", None, 1, exr=True)
            scene.render.bake.target = "VERTEX_COLORS"
            attr = obj.data.color_attributes.new(CYCLES_ATTRIBUTE, "FLOAT_COLOR", "POINT")
            obj.data.color_attributes.active_color = attr
            obj.select_set(True)
            view_layer.objects.active = obj
        gc.collect()
        reset_peak()
        base = proc_status()
        for step in range(1 if backend == "cycles" else 2):  # lit; again after a light moved
            lights[0].location.x += 1e-3 * step
            if backend == "cycles":
                with classic_loader.quiet_stdout():
                    bpy.ops.object.bake(type="EMIT", target="VERTEX_COLORS")
            elif step == 0:
                mat.classic_shading.mode = "GOURAUD"
                bpy.ops.classic_shading.update_materials()  # the modifier, or the numpy bake
            elif backend == "numpy":
                update.bake_objects(scene, view_layer, objects=[obj])
            view_layer.update()
        done = proc_status()
        modifier = obj.modifiers.get(shading_modifier.MODIFIER) is not None
    if modifier != (backend == "modifier"):
        raise SystemExit(f"bench.py: error: the {backend} child found modifier={modifier}")
    print(json.dumps({"backend": backend, "rss": base["VmRSS"],
                      "peak": done["VmHWM"] - base["VmRSS"],
                      "after": done["VmRSS"] - base["VmRSS"]}))


def measure_memory(backends):
    """{backend: memory_child's figures}, each from a fresh process of this script."""
    import bpy

    here = os.path.abspath(__file__)
    out = {}
    for backend in backends:
        log(f"section 4: peak memory of {backend} (a fresh process)")
        cmd = [sys.executable, here, "--memory-child", backend]
        if bpy.app.binary_path and "python" not in os.path.basename(bpy.app.binary_path):
            cmd = [bpy.app.binary_path, "-b", "--factory-startup", "--python", here, "--",
                   "--memory-child", backend]
        r = subprocess.run(cmd, capture_output=True, text=True)
        lines = [ln for ln in r.stdout.splitlines() if ln.startswith("{")]
        if r.returncode != 0 or not lines:
            raise SystemExit(f"bench.py: error: the {backend} memory run failed: "
                             f"{(r.stderr.strip().splitlines() or ['no output'])[-1]}")
        out[backend] = json.loads(lines[-1])
    return out


def read_colors(mesh, name):
    """(values (n, 4), domain) of a colour attribute."""
    import numpy as np

    attr = mesh.attributes[name]
    out = np.empty(len(attr.data) * 4, dtype=np.float32)
    attr.data.foreach_get("color", out)
    return out.reshape(-1, 4), attr.domain



# --- the benchmark ------------------------------------------------------------------------

def step_figures(splits):
    """Section 1's steps: {step: {"s", "cpu", "peak"}}, medians over the timed runs, the
    peak from the traced run (None where it did not run). "plan" is the plan besides the
    lighting, "rest" the total less every wrapped step."""
    def get(r, key, c):
        return r.get(key + c, 0.0)

    def prep(r, c=""):
        return get(r, "plan", c) - get(r, "light", c)

    def other(r, c=""):
        return get(r, "total", c) - sum(get(r, k, c) for k in ("gather", "read", "key",
                                                                "plan", "write"))

    out = {key: {"s": splits.median(key), "cpu": splits.median(key + " cpu"),
                 "peak": splits.peaks.get(key)}
           for key in ("total", "gather", "read", "key", "light", "agree", "write")}
    out["plan"] = {"s": splits.median_of(prep), "cpu": splits.median_of(lambda r: prep(r, " cpu")),
                   "peak": splits.peaks.get("plan")}
    out["rest"] = {"s": splits.median_of(other),
                   "cpu": splits.median_of(lambda r: other(r, " cpu")), "peak": None}
    return out


def time_figures(fn, repeat):
    """{"s": median wall clock, "best", "cpu": median CPU, "runs": every run} of ``fn``."""
    med, times, cpu = timed(fn, repeat)
    return {"s": med, "best": min(times), "cpu": cpu, "runs": times}


class Bench:
    """The benchmark's scene and its measurements: each ``measure_*`` returns one section's
    figures as a plain dict (what ``harness/bench_page.py`` writes the page from)."""

    def __init__(self, args):
        import bpy

        from classic_shading.addon.lighting import mesh_geometry, vertex_lighting
        from classic_shading.addon.refresh import bake, update
        from classic_shading.addon.scene import gather
        from harness import render_setup

        self.args, self.R = args, args.repeat
        self.bpy, self.bake_mod, self.gather_mod = bpy, bake, gather
        self.render_setup, self.update = render_setup, update
        self.mg, self.vl = mesh_geometry, vertex_lighting
        self.main_cell = None  # (median s, runs, traced peak, median CPU s) of section 1

    def bake(self):
        self.update.bake_objects(self.scene, self.view_layer, objects=[self.obj])

    def setup(self, side=SIZES[MAIN_SIZE]):
        """The scene with a ``side`` x ``side`` grid (the benchmark's 1M; a test's smaller),
        lit once by the numpy bake."""
        log(f"building the {side * side:,}-vertex grid")
        t0 = time.perf_counter()
        self.scene, self.obj, self.mat, self.lights = build_scene(side)
        self.build_s = time.perf_counter() - t0
        self.view_layer = self.bpy.context.view_layer
        log("update_materials operator (tree + one bake)")
        t0 = time.perf_counter()
        light_with_modifier(False)  # sections 1-3: the numpy bake, as before the modifier
        self.bpy.ops.classic_shading.update_materials()
        self.op_s = time.perf_counter() - t0

    def use_modifier(self, on):
        """Whether the extension lights Gouraud with the Classic Shading modifier (section 4)
        or in numpy (sections 1-3, and the numpy row of section 4)."""
        from classic_shading.addon.modifier import shading_modifier

        light_with_modifier(on)
        side = SIZES[MAIN_SIZE]
        if len(self.obj.data.vertices) != side * side:  # section 3 left another size
            replace_mesh(self.obj, self.mat, side)
        self.bpy.ops.classic_shading.update_materials()  # adds or removes the modifier
        self.view_layer.update()
        return self.obj.modifiers.get(shading_modifier.MODIFIER)

    def world_arrays(self):
        """The grid's world-space positions and vertex normals, (V, 3) float64."""
        import numpy as np

        mesh, M = self.obj.data, np.array(self.obj.matrix_world, dtype=np.float64)
        V = len(mesh.vertices)
        co, vn = np.empty((V, 3), np.float32), np.empty((V, 3), np.float32)
        mesh.vertices.foreach_get("co", co.ravel())
        mesh.vertex_normals.foreach_get("vector", vn.ravel())
        return (self.mg.transform_points(M, co.astype(np.float64)),
                self.mg.transform_normals(M, vn.astype(np.float64)))

    # --- 5. against the limit -------------------------------------------------------------
    def measure_limit(self):
        """Section 5: the compiled loop (harness/limit.py) on the grid's world-space float32
        arrays ("error" says why not, where it cannot be built)."""
        import numpy as np

        from harness import limit

        side = SIZES[MAIN_SIZE]
        if len(self.obj.data.vertices) != side * side:  # section 3 left another size
            replace_mesh(self.obj, self.mat, side)
        use_lights(self.lights, MAIN_LIGHTS)
        figures = {"vertices": side * side, "error": None}
        try:
            loop = limit.Limit()
            gathered = self.gather_mod.gather(self.scene, self.view_layer)
            params = limit.parameters(gathered.state, gathered.state.material(self.mat.name))
        except limit.LimitError as e:
            log(f"section 5: no limit: {e}")
            return dict(figures, error=str(e))
        world, world_n = self.world_arrays()
        P32, n32 = world.astype(np.float32), world_n.astype(np.float32)
        del world, world_n
        got = loop.light(P32, n32, params)  # first call: warm (pages, threads)
        numpy32 = self.vl.light_points(gathered.state, gathered.state.material(self.mat.name),
                                       P32, n32, dtype=np.float32).front
        diff = float(np.abs(got - numpy32).max())
        del numpy32
        log(f"section 5: the limit x {self.R}")
        med, times, cpu = timed(lambda: loop.light(P32, n32, params, out=got), self.R)
        peak = peak_memory(lambda: loop.light(P32, n32, params))
        return dict(figures, flags=loop.flags, threads=loop.threads, repeat=self.R, s=med,
                    cpu=cpu, runs=times, diff=diff, peak=peak)

    # --- 4. the Geometry Nodes modifier ---------------------------------------------------
    def measure_modifier(self):
        """Section 4: a light moved -> the modifier evaluated, beside a modifier that only
        reads the light and beside the numpy bake of the same change; the tree's build time;
        how far the modifier's colours are from the bake's; the peak memory of each backend
        (fresh processes, unless --no-memory)."""
        import numpy as np

        from classic_shading.addon.modifier import shading_modifier

        R, light = self.R, self.lights[0]
        use_lights(self.lights, MAIN_LIGHTS)
        mod = self.use_modifier(True)  # built and evaluated once
        assert mod is not None, "the Classic Shading modifier was not added"
        V = len(self.obj.data.vertices)
        step = [0]

        def move():
            step[0] += 1
            light.location.x += 1e-3 if step[0] % 2 else -1e-3

        def evaluate():
            move()
            self.view_layer.update()  # the depsgraph re-evaluates the modifier
        log(f"section 4: modifier, light moved -> evaluated x {R}")
        gathered = self.gather_mod.gather(self.scene, self.view_layer)
        plan = shading_modifier.plan(self.obj, gathered, self.view_layer.depsgraph,
                                     self.update.VERSION)
        tree = mod.node_group
        if tree is not None and shading_modifier.BUILD_KEY in tree:
            del tree[shading_modifier.BUILD_KEY]  # build it now, timed
        t0 = time.perf_counter()
        plan.write()
        build_s, build_nodes = time.perf_counter() - t0, len(mod.node_group.nodes)
        self.view_layer.update()  # first evaluation (compiles the tree)
        figures = {"vertices": V, "repeat": R, "build_s": build_s, "build_nodes": build_nodes,
                   "modifier": time_figures(evaluate, R)}
        ours = mod.node_group
        mod.node_group = overhead_tree(light)
        self.view_layer.update()
        figures["overhead"] = time_figures(evaluate, R)
        self.bpy.data.node_groups.remove(mod.node_group)
        mod.node_group = ours
        self.view_layer.update()
        evaluated = self.obj.evaluated_get(self.view_layer.depsgraph).data
        got, domain = read_colors(evaluated, self.bake_mod.GOURAUD)
        got = got.copy()
        del evaluated
        where = tuple(light.location)

        self.use_modifier(False)

        def numpy_bake():
            move()
            self.bake()
        log(f"section 4: numpy bake of the same change x {R}")
        figures["numpy"] = time_figures(numpy_bake, R)
        light.location = where  # where the modifier lit it
        self.bake()
        baked, _ = read_colors(self.obj.data, self.bake_mod.GOURAUD)
        figures.update(domain=domain, diff=float(np.abs(got[:, :3] - baked[:, :3]).max()),
                       finite=bool(np.isfinite(got).all()))
        self.use_modifier(True)
        figures["memory"] = None
        if not self.args.no_memory:
            figures["memory"] = measure_memory([b for b in MEMORY_BACKENDS
                                                if not (b == "cycles" and self.args.no_cycles)])
            figures["memory_vertices"] = SIZES[MAIN_SIZE] ** 2
        return figures

    # --- 1. our bake, split ---------------------------------------------------------------
    def measure_bake(self):
        """Section 1: the bake split into its steps (timed, and traced for peak memory), the
        lighting alone, and the automatic refresh with nothing stale."""
        R, V, C = self.R, len(self.obj.data.vertices), len(self.obj.data.loops)
        log(f"section 1: bake_objects x {R}, {V:,} vertices, {MAIN_LIGHTS} lights")
        splits = Splits({"bake": self.bake_mod, "gather": self.gather_mod,
                         "update": self.update})
        for _ in range(R):
            splits.run(self.bake)
        log("section 1: one traced run (tracemalloc) for the peak memory")
        peak = splits.traced_run(self.bake)
        runs = [r["total"] for r in splits.runs]
        self.main_cell = (splits.median("total"), runs, peak, splits.median("total cpu"))
        lighting, block_diff = self.measure_lighting(R)
        log(f"section 1: the automatic refresh with nothing stale x {R}")
        refresh_s, _, _ = timed(lambda: self.update.refresh(self.scene, self.view_layer), R)
        return {"vertices": V, "corners": C, "repeat": R, "runs": runs, "peak": peak,
                "steps": step_figures(splits),
                "names": {label: splits.names(label) for label, *_ in Splits.STEPS},
                "agree_ran": "agree" in splits.seen,
                "light_input": getattr(splits.light_input, "name", "?"),
                "lighting": lighting, "lighting_repeat": R, "block": self.vl.BLOCK,
                "block_diff": block_diff, "build_s": self.build_s, "op_s": self.op_s,
                "refresh_s": refresh_s, "refresh_repeat": R}

    def measure_lighting(self, repeat):
        """The lighting alone on the grid's world-space positions and vertex normals:
        ({variant: {"s", "cpu", "runs", "peak"}}, how far the blocked colours are from the
        straightforward ones)."""
        import numpy as np

        from classic_shading.addon.lighting.backend import NumpyBackend

        world, world_n = self.world_arrays()
        P32, n32 = world.astype(np.float32), world_n.astype(np.float32)
        gathered = self.gather_mod.gather(self.scene, self.view_layer)
        state, material = gathered.state, gathered.state.material(self.mat.name)
        light, vl = self.vl.light_points, self.vl

        def straightforward():
            B = NumpyBackend(state, np.float32)
            return vl.evaluate(B, state, material, P32, n32, None, state.light_model.clamp)[0]

        variants = {
            "blocked, float32 in": lambda: light(state, material, P32, n32, dtype=np.float32),
            "blocked, float64 in": lambda: light(state, material, world, world_n,
                                                 dtype=np.float32),
            "straightforward": straightforward,
        }
        out = {}
        for name, fn in variants.items():
            log(f"section 1: light_points {name} x {repeat}, and one traced run")
            med, times, cpu = timed(fn, repeat)
            out[name] = {"s": med, "cpu": cpu, "runs": times, "peak": peak_memory(fn)}
        blocked = light(state, material, P32, n32, dtype=np.float32).front
        return out, float(np.abs(blocked - straightforward()).max())

    # --- 2. Cycles' bake ------------------------------------------------------------------
    def cycles_target(self, target):
        """``target`` selected and active, with the float colour attribute Cycles bakes into
        made and active."""
        m = target.data
        attr = m.color_attributes.get(CYCLES_ATTRIBUTE) or \
            m.color_attributes.new(CYCLES_ATTRIBUTE, "FLOAT_COLOR", "POINT")
        m.color_attributes.active_color = attr
        if hasattr(m.color_attributes, "active"):
            m.color_attributes.active = attr
        for o in self.view_layer.objects:
            o.select_set(False)
        target.select_set(True)
        self.view_layer.objects.active = target

    def cycles_warm_up(self, bake):
        """Seconds of Cycles' first bake, on a small object with the big one hidden."""
        bpy, scene, mat = self.bpy, self.scene, self.mat
        log("section 2: Cycles' first bake (a small warm-up object, the big one hidden)")
        small = bpy.data.objects.new("Warm-up", grid_mesh("Warm-up", WARMUP_SIDE))
        small.data.materials.append(mat)
        scene.collection.objects.link(small)
        self.cycles_target(small)
        self.obj.hide_render = True  # else Cycles syncs (and builds the BVH of) the big mesh
        warm_s, _, _ = timed(bake, 1)
        self.obj.hide_render = False
        small_mesh = small.data
        bpy.data.objects.remove(small)
        bpy.data.meshes.remove(small_mesh)
        return warm_s

    def measure_cycles(self):
        """Section 2: Cycles' bake of the per-pixel tree on the same mesh, its time beside
        section 1's and how far its colours are from ours."""
        import numpy as np

        bpy, obj, mat = self.bpy, self.obj, self.mat
        mesh = obj.data
        V, n = len(mesh.vertices), self.args.cycles_repeat
        ours, domain = read_colors(mesh, self.bake_mod.GOURAUD)  # section 1's last bake
        mat.classic_shading.mode = "PIXEL"
        log("section 2: the per-pixel tree (update_materials operator)")
        bpy.ops.classic_shading.update_materials()  # no bake: pixel mode needs none
        self.render_setup.configure(self.scene, "cycles", None, 1, exr=True)
        self.scene.render.bake.target = "VERTEX_COLORS"

        def cycles_bake():
            with classic_loader.quiet_stdout():
                result = bpy.ops.object.bake(type="EMIT", target="VERTEX_COLORS")
            if result != {"FINISHED"}:
                raise SystemExit(f"bench.py: error: Cycles' bake returned {result}")

        warm_s = self.cycles_warm_up(cycles_bake)
        self.cycles_target(obj)
        log(f"section 2: Cycles' bake x {n}, {V:,} vertices")
        cyc_s, cyc_times, cyc_cpu = timed(cycles_bake, n)
        theirs, _ = read_colors(mesh, CYCLES_ATTRIBUTE)
        if domain == "CORNER":
            corner_vert = np.empty(len(mesh.loops), dtype=np.int32)
            mesh.loops.foreach_get("vertex_index", corner_vert)
            theirs = theirs[corner_vert]
        diff = np.abs(ours[:, :3] - theirs[:, :3])
        mesh.attributes.remove(mesh.attributes[CYCLES_ATTRIBUTE])
        mat.classic_shading.mode = "GOURAUD"  # what the bake path reads (tree left stale)
        return {"vertices": V, "repeat": n, "s": cyc_s, "cpu": cyc_cpu, "runs": cyc_times,
                "ours_s": self.main_cell[0], "ours_cpu": self.main_cell[3],
                "ours_repeat": self.R, "warmup_vertices": WARMUP_SIDE ** 2, "warmup_s": warm_s,
                "domain": domain, "diff_max": float(diff.max()), "diff_mean": float(diff.mean()),
                "bound": CYCLES_BAKE_BOUND, "ours_min": float(ours[:, :3].min()),
                "ours_max": float(ours[:, :3].max()),
                "clamped": float((ours[:, :3] >= 1.0).mean()), "block": self.vl.BLOCK}

    # --- 3. scaling -----------------------------------------------------------------------
    def measure_scaling(self):
        """Section 3: bake time for every size x light count, peak memory for every size."""
        args, main_V = self.args, SIZES[MAIN_SIZE] ** 2
        results, sizes = {}, {}
        # the main size first: its mesh is there and warm, its 8-light cell is section 1's
        order = sorted(args.sizes, key=lambda s: s != MAIN_SIZE)
        for size in order:
            side = SIZES[size]
            if args.scale_repeat is not None:
                runs = args.scale_repeat
            else:
                runs = min(args.repeat, 3) if size == "4M" else args.repeat
            if len(self.obj.data.vertices) != side * side:
                log(f"section 3: building the {side * side:,}-vertex grid")
                replace_mesh(self.obj, self.mat, side)
            V = sizes[size] = len(self.obj.data.vertices)
            if V == main_V and self.main_cell is not None:
                med, times, peak, cpu = self.main_cell
                results[size, MAIN_LIGHTS] = (med, len(times), peak, cpu)
            else:
                use_lights(self.lights, MAIN_LIGHTS)
                log(f"section 3: {V:,} vertices: one traced run (warm-up and peak memory)")
                peak = peak_memory(self.bake)
                results[size, MAIN_LIGHTS] = (None, runs, peak, None)
            for count in LIGHT_COUNTS:
                if results.get((size, count), (None,))[0] is not None:
                    continue
                use_lights(self.lights, count)
                log(f"section 3: {V:,} vertices x {count} light(s) x {runs}")
                med, _, cpu = timed(self.bake, runs)
                peak = results.get((size, count), (None, None, None))[2]
                results[size, count] = (med, runs, peak, cpu)
        use_lights(self.lights, len(self.lights))
        rows = [{"size": size, "vertices": sizes[size],
                 "cells": {k: dict(zip(("s", "runs", "peak", "cpu"), results[size, k]))
                           for k in LIGHT_COUNTS}}
                for size in args.sizes]
        return {"sizes": rows, "light_counts": LIGHT_COUNTS, "main_size": MAIN_SIZE,
                "reused": MAIN_SIZE in args.sizes}


def measure(args, bench):
    """Every section asked for, measured in the benchmark's order: {section: figures}. Run
    it under ``live.suspended()``: in background mode every depsgraph update would otherwise
    run the automatic refresh at once (a read + hash of the mesh, or a bake)."""
    figures = {}
    bench.setup()
    if not args.modifier_only:
        figures["bake"] = bench.measure_bake()
        if not args.no_cycles:
            figures["cycles"] = bench.measure_cycles()
        figures["scaling"] = bench.measure_scaling()
    if not args.no_modifier:
        figures["modifier"] = bench.measure_modifier()
    if not args.no_limit:
        figures["limit"] = bench.measure_limit()
    return figures


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    if args.memory_child:
        classic_loader.ensure_registered()
        return memory_child(args.memory_child)
    out = classic_loader.check_output(args.out, "bench.py")  # before any work
    classic_loader.ensure_registered()
    from classic_shading.addon.refresh import live

    started = time.perf_counter()
    load0 = load_average()
    bench = Bench(args)
    figures = {"machine": machine(), "lights": MAIN_LIGHTS, "own_bytes": OWN_BYTES}
    with live.suspended():
        figures.update(measure(args, bench))
    figures.update(seconds=time.perf_counter() - started, load=(load0, load_average()),
                   command=" ".join(classic_loader.script_args(argv)))
    text = bench_page.markdown(figures)
    with classic_loader.atomic_output(out) as partial:
        with open(partial, "w") as fh:
            fh.write(text)
    print(text)
    log(f"wrote {out}")


if __name__ == "__main__":
    classic_loader.run_main(main)
