"""The page of ``scripts/bench.py`` (the bake benchmark) written from its figures alone.

``bench.py`` measures and returns plain dicts of numbers (one per section, see ``markdown``);
this turns them into the Markdown tables and sentences, so that a page can be made (and
tested) from any set of figures, and the measuring holds no prose."""

BACKENDS = ("limit", "modifier", "numpy", "cycles")  # the order of section 5's rows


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


def _names(names):
    return ", ".join(f"`{n}`" for n in names) or "(none)"


# --- 1. our bake, split -------------------------------------------------------------------

LIGHTING_LABELS = {
    "blocked, float32 in": "`light_points`, float32 arrays in, blocks of {block:,}",
    "blocked, float64 in": "`light_points`, float64 arrays in, blocks of {block:,}",
    "straightforward": "**straightforward float32 numpy**: `equation.shade` on the plain "
                       "`NumpyBackend`, float32 (N, 3) arrays, all N points at once",
}


def _step_rows(f):
    steps, names = f["steps"], f["names"]
    total = steps["total"]["s"]

    def row(label, key):
        s, peak = steps[key], steps[key]["peak"]
        return (label, fmt_s(s["s"]), fmt_s(s["cpu"]), f"{100.0 * s['s'] / total:.0f}%",
                "" if key == "rest" else fmt_mb(peak))

    rows = [
        row("**total** (`update.bake_objects`)", "total"),
        row(f"gather the scene state ({_names(names['gather'])})", "gather"),
        row(f"read the evaluated mesh ({_names(names['read'])})", "read"),
        row(f"bake key: hash of state + mesh ({_names(names['key'])})", "key"),
        row(f"lighting ({_names(names['light'])}, {f['light_input']} points in, float32 out)",
            "light"),
        row(f"the plan besides the lighting: transforms, normals, RGBA "
            f"({_names(names['plan'])})", "plan"),
    ]
    if f["agree_ran"]:
        rows.append(row(f"... of which {_names(names['agree'])}", "agree"))
    rows += [
        row(f"write the colour attribute ({_names(names['write'])}: `foreach_set`)", "write"),
        row("the rest (`view_layer.update`, checks)", "rest"),
    ]
    return rows


def section_bake(f, page):
    lights, V, R, peak = page["lights"], f["vertices"], f["repeat"], f["peak"]
    out = [f"## 1. Gouraud bake: {V:,} vertices ({f['corners']:,} corners), {lights} point "
           "lights", "",
           f"`update.bake_objects(scene, view_layer, objects=[obj])`: median of {R} runs "
           f"({fmt_runs(f['runs'])} s). The steps are timed by wrapping the "
           "functions the bake calls (those that ran are named); their peak memory comes "
           "from one more, untimed run under tracemalloc (the highest bytes allocated "
           "during the step above those at its start; a step's own result counts).", ""]
    out += table(("step", "median s", "CPU s", "share", "peak extra MB"), _step_rows(f))
    out += ["", "(The plan row's peak is of the whole plan, lighting included.)", ""]
    own = page["own_bytes"] * V
    out += [f"**Peak extra memory of the bake: {fmt_mb(peak)} MB = {peak / V:.0f} B per "
            f"vertex = {peak / own:.1f}x the mesh's own position + normal arrays** (V x 3 "
            f"float32 each, {page['own_bytes']} B/vertex = {fmt_mb(own)} MB). Measured with "
            "tracemalloc (numpy arrays and Python objects allocated during the bake); "
            "Blender's own allocations (the evaluated mesh, the attribute's storage) are not "
            "in it.", ""]
    out += [f"The lighting alone on the same {V:,} world-space points and vertex normals "
            f"(median of {f['lighting_repeat']}; peak: tracemalloc, one more run):", ""]
    out += table(("variant", "median s", "CPU s", "runs s", "peak extra MB"),
                 [(LIGHTING_LABELS[name].format(block=f["block"]), fmt_s(v["s"]),
                   fmt_s(v["cpu"]), fmt_runs(v["runs"]), fmt_mb(v["peak"]))
                  for name, v in f["lighting"].items()])
    out += ["", f"Blocked (recorded, replayed) and straightforward colours differ by at most "
            f"{f['block_diff']:.1e}. "
            f"Set-up, 1 run each: building the grid {f['build_s']:.2f} s; the "
            f"`update_materials` operator (tree + one bake) {f['op_s']:.2f} s. The "
            "automatic refresh with nothing stale (`update.refresh`: the mesh read and "
            "fingerprinted for the bake key, the tree signatures checked), which runs on "
            f"every depsgraph update: {fmt_s(f['refresh_s'])} s (median of "
            f"{f['refresh_repeat']}).", ""]
    return out


# --- 2. Cycles' bake ----------------------------------------------------------------------

def section_cycles(f):
    V, n = f["vertices"], f["repeat"]
    runs = f"{n} run" if n == 1 else f"median of {n} runs"
    why = " (not --repeat: one run takes tens of seconds; --cycles-repeat N for more)" \
        if n == 1 else ""
    cyc_s, cyc_cpu, ours_s, ours_cpu = f["s"], f["cpu"], f["ours_s"], f["ours_cpu"]
    rows = [
        (f"Cycles' bake, {V:,} vertices, {runs}{why}", f"{fmt_s(cyc_s)} s",
         f"{fmt_s(cyc_cpu)} s", fmt_runs(f["runs"])),
        (f"our bake (section 1, median of {f['ours_repeat']})", f"{fmt_s(ours_s)} s",
         f"{fmt_s(ours_cpu)} s", ""),
        ("**ratio Cycles / ours**", f"**{cyc_s / ours_s:.1f}x**",
         f"{cyc_cpu / ours_cpu:.1f}x", ""),
        (f"Cycles' bake of a {f['warmup_vertices']}-vertex object with the big one hidden "
         "(the process's first bake, a warm-up; its fixed cost)", f"{fmt_s(f['warmup_s'])} s",
         "", ""),
        (f"**max abs difference of the colours at the vertices** ({f['domain'].lower()} "
         f"domain, RGB; `tests/renders/test_cycles_bake.py` holds it under "
         f"{f['bound']:.2g})",
         f"**{f['diff_max']:.2e}**", "", ""),
        ("mean abs difference", f"{f['diff_mean']:.2e}", "", ""),
        ("our colours: range; share clamped at 1",
         f"{f['ours_min']:.3f} .. {f['ours_max']:.3f}; {100.0 * f['clamped']:.1f}%", "", ""),
    ]
    return ["## 2. Cycles' own bake of the per-pixel tree, same mesh", "",
            "`bpy.ops.object.bake(type='EMIT', target='VERTEX_COLORS')` of the classic "
            "per-pixel (mode PIXEL) emission tree into a FLOAT_COLOR point attribute: "
            "Cycles, CPU, 1 sample, the object selected and active, the attribute active. "
            "Cycles shades every corner at its vertex, where the per-pixel tree gives "
            "the Gouraud colour of the vertex up to float32 (both clamped). Cycles "
            "renders on every core; our bake runs numpy on up to 4 threads in blocks of "
            f"{f['block']:,} points.", ""] + \
        table(("figure", "wall clock", "CPU (all threads)", "runs s"), rows) + [""]


# --- 3. scaling ---------------------------------------------------------------------------

def section_scaling(f, page):
    lights, counts = page["lights"], f["light_counts"]
    reused = f"; the {lights}-light {f['main_size']} cell is section 1's" if f["reused"] else ""
    out = ["## 3. Scaling: bake time and peak extra memory", "",
           "`update.bake_objects` of the grid: median wall clock s / median CPU s "
           f"(the number of runs in brackets){reused}. Peak extra memory "
           f"(tracemalloc, one untimed {lights}-light run per size, which also warms "
           "the mesh up; the lights are lit in blocks, so the peak hardly depends on their "
           "number).", ""]
    header = ("vertices",) + tuple(f"{k} light{'s' * (k > 1)}" for k in counts) + \
        (f"ns/vertex, {lights} lights (wall / CPU)", "peak extra MB", "B/vertex",
         "x position+normal")
    rows = []
    for size in f["sizes"]:
        V, cells = size["vertices"], size["cells"]
        shown = [f"{fmt_s(cells[k]['s'])} / {fmt_s(cells[k]['cpu'])} ({cells[k]['runs']})"
                 for k in counts]
        main = cells[lights]
        peak = main["peak"]
        mem = (fmt_mb(peak), f"{peak / V:.0f}", f"{peak / (page['own_bytes'] * V):.1f}x")
        rows.append((f"{V:,}", *shown, f"{1e9 * main['s'] / V:.0f} / {1e9 * main['cpu'] / V:.0f}",
                     *mem))
    return out + table(header, rows) + [""]


# --- 4. the Geometry Nodes modifier -------------------------------------------------------

MEMORY_NAMES = {
    "modifier": "the Classic Shading modifier (added, built, evaluated; then a light moved, "
                "evaluated again)",
    "numpy": "the numpy bake (`update_materials`, then `bake_objects` after a light moved)",
    "cycles": "Cycles' bake (`object.bake` EMIT to a colour attribute, once: its first in "
              "the process)",
}


def memory_table(memory, V, own_bytes):
    own = own_bytes * V
    rows = [(MEMORY_NAMES[b], fmt_mb(m["peak"]), f"{m['peak'] / V:.0f}",
             f"{m['peak'] / own:.1f}x", fmt_mb(m["after"]), fmt_mb(m["rss"]))
            for b, m in memory.items()]
    return ["Peak memory beside the mesh: each backend in a fresh process of its own "
            f"(`bench.py --memory-child`): the {V:,}-vertex grid built, its trees made "
            "and the scene evaluated once in per-pixel mode, then the peak resident "
            "memory reset (Linux `/proc/self/clear_refs`); the figure is the peak "
            "(`VmHWM`) above what was resident then, everything the process allocated "
            "included (Blender's evaluated meshes, attributes, field buffers; Cycles' "
            "scene, BVH and kernels).", ""] + table(
        ("backend", "peak beside the mesh, MB", "B/vertex", "x position+normal",
         "resident after, above before, MB", "resident before, MB"), rows) + [
            "", "(Resident after: what the process still holds, freed memory the "
            "allocator keeps included.)", ""]


def section_modifier(f, page):
    def row(label, t):
        return (label, fmt_s(t["s"]), fmt_s(t["best"]), fmt_s(t["cpu"]), fmt_runs(t["runs"]))

    rows = [row("**modifier**", f["modifier"]),
            row("a Nodes modifier storing one colour field that reads the light "
                "(the cost around the equation)", f["overhead"]),
            row("numpy bake (`bake_objects`, no modifier)", f["numpy"])]
    out = ["## 4. The Classic Shading modifier (Geometry Nodes)", "",
           f"{f['vertices']:,} vertices, {page['lights']} attenuated point lights with "
           "specular: a light moved by 1e-3, then `view_layer.update()` (the depsgraph "
           "evaluates the modifier, the colours land in the evaluated mesh) against the numpy "
           f"bake of the same change. Median of {f['repeat']}; CPU time is the process's, all "
           "threads (on a busy machine the wall clock waits for other processes: compare CPU "
           "seconds there).", ""]
    out += table(("what", "median wall s", "best wall s", "CPU s", "runs (s)"), rows)
    out += ["", f"The tree (built once per change of the classic settings): "
            f"{f['build_s']:.3f} s, {f['build_nodes']} nodes. Modifier against numpy bake, "
            f"per vertex ({f['domain']} domain): max |difference| {f['diff']:.2g}; all "
            f"finite: {f['finite']}.", ""]
    if f["memory"] is not None:
        out += memory_table(f["memory"], f["memory_vertices"], page["own_bytes"])
    return out


# --- 5. against the limit -----------------------------------------------------------------

LIMIT_WHAT = {
    "modifier": "the Classic Shading modifier: a light moved -> evaluated (sec. 4)",
    "numpy": "the numpy bake of the same change (`bake_objects`, section 4)",
    "cycles": "Cycles' bake (`object.bake` EMIT, section 2)",
}


def section_limit(f, figures):
    """Section 5: the limit, and every backend that ``figures`` (the whole page's) measured as
    a ratio of it."""
    head = [f"## 5. Against the limit: {f['vertices']:,} vertices, {figures['lights']} point "
            "lights", ""]
    if f["error"] is not None:
        return head + [f"No limit: {f['error']}.", ""]
    own, med, cpu = figures["own_bytes"] * f["vertices"], f["s"], f["cpu"]
    seconds = {"limit": (med, cpu)}
    memory = {"limit": f["peak"]}
    if "modifier" in figures:
        modifier = figures["modifier"]
        for backend in ("modifier", "numpy"):
            seconds[backend] = (modifier[backend]["s"], modifier[backend]["cpu"])
        memory.update({b: m["peak"] for b, m in (modifier["memory"] or {}).items()})
    if "cycles" in figures:
        seconds["cycles"] = (figures["cycles"]["s"], figures["cycles"]["cpu"])
    what = dict(LIMIT_WHAT, limit=f"the compiled loop (`cc {f['flags']}`, {f['threads']} "
                                  "thread(s)) on the world-space float32 arrays, colours out")
    rows = []
    for backend in BACKENDS:
        if backend not in seconds:
            continue
        s, c = seconds[backend]
        m = memory.get(backend)
        mem = ("n/a", "") if m is None else (fmt_mb(m), f"{m / own:.1f}x")
        rows.append((what[backend], fmt_s(s), fmt_s(c), f"**{s / med:.1f}x**",
                     f"{c / cpu:.1f}x", *mem))
    return head + [
        "The same equation (attenuated point lights, Blinn-Phong, infinite viewer, "
        "clamped) in float32 as a compiled loop vectorized over the points and spread "
        "over every core (`scripts/harness/limit_loop.c`), called through ctypes on the "
        f"arrays as numpy holds them: what the machine can do. Median of {f['repeat']} "
        f"({fmt_runs(f['runs'])} s); the loop's colours differ from the float32 numpy "
        f"bake's by at most {f['diff']:.1e}. Peak memory: the limit's by tracemalloc (its "
        "output array; the loop allocates nothing else), the others' from section 4's "
        "fresh processes (n/a without them).", ""] + table(
        ("backend", "median wall s", "CPU s", "ratio to the limit (wall)", "(CPU)",
         "peak beside the mesh, MB", "x position+normal"), rows) + [""]


# --- the page -----------------------------------------------------------------------------

def markdown(figures):
    """The page from ``figures``: {"machine", "lights", "own_bytes" (per vertex, of the mesh's
    positions and normals), "seconds", "command", "load": (start, end)} and, for each section
    that ran, "bake", "cycles", "scaling", "modifier", "limit" (``bench.Bench``'s
    ``measure_*`` dicts)."""
    lights = figures["lights"]
    out = ["# Classic Shading: bake benchmark", "", f"Machine: {figures['machine']}.", "",
           "Scene: an n x n grid of smooth quads over 4 x 4 units, curved into a shallow "
           f"cap so that the normals vary; {lights} point lights (attenuation 1, 0.2, "
           "0.1; diffuse and specular); one material (ambient, diffuse, Blinn-Phong "
           "specular, shininess 30); infinite viewer, single colour, clamped. Times: wall "
           "clock (`time.perf_counter`). The automatic refresh is suspended "
           "(`live.suspended()`) throughout, so only what is timed runs.", ""]
    if "bake" in figures:
        out += section_bake(figures["bake"], figures)
    if "cycles" in figures:
        out += section_cycles(figures["cycles"])
    if "scaling" in figures:
        out += section_scaling(figures["scaling"], figures)
    if "modifier" in figures:
        out += section_modifier(figures["modifier"], figures)
    if "limit" in figures:
        out += section_limit(figures["limit"], figures)
    command = figures["command"]
    load0, load1 = figures["load"]
    out += [f"Whole benchmark: {figures['seconds']:.0f} s "
            f"(`scripts/bench.py{' ' + command if command else ''}`); load average (1 min) "
            f"{load0} at the start, {load1} at the end: other work on the "
            "machine slows the figures down.", ""]
    return "\n".join(out)
