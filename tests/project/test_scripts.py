"""The command-line tools, run as a user runs them: ``python scripts/X.py ...``."""

import os
import subprocess
import sys

import numpy as np
import pytest

from harness import measure
from scenes import builders as scenes
from script_runs import run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def saved_scene(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    path = tmp_path / "three.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(path))
    return path


def test_render_py_writes_the_exr_the_reference_predicts(saved_scene, tmp_path, bpy_clean):
    out = tmp_path / "r.exr"
    r = run("render.py", str(saved_scene), "--mode", "pixel", "--engine", "cycles",
            "--resolution", "48", "40", "--samples", "1", "--output", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    img = measure.read_exr(out)
    assert img.shape == (40, 48, 4)
    render = bpy_clean.context.scene.render
    render.resolution_x, render.resolution_y = 48, 40
    ref = measure.reference_of(bpy_clean.context.scene)
    inner = ref.interior() & (img[..., 3] > 0.999)
    assert inner.sum() > 100
    assert np.abs(img[..., :3] - ref.color)[inner].max() <= 3e-4


def test_render_py_png(saved_scene, tmp_path):
    out = tmp_path / "r.png"
    r = run("render.py", str(saved_scene), "--output", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args, message", [
    (["missing.blend", "--output", "x.exr"], "no such file: missing.blend"),
    (["SCENE", "--output", "x.tiff"], "--output must end in .exr or .png"),
    (["SCENE", "--output", "x.exr", "--samples", "0"], "--samples must be at least 1"),
    (["SCENE"], "the following arguments are required: --output"),
])
def test_render_py_refuses_bad_arguments(saved_scene, args, message):
    args = [str(saved_scene) if a == "SCENE" else a for a in args]
    r = run("render.py", *args)
    assert r.returncode != 0
    assert message in r.stderr, r.stderr[-2000:]


def test_render_py_names_a_bad_light(bpy_clean, tmp_path):
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    bpy_clean.data.lights["Spot"].classic_shading["quadratic_attenuation"] = -2.0
    path = tmp_path / "bad.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(path))
    out = tmp_path / "never.exr"
    r = run("render.py", str(path), "--output", str(out))
    assert r.returncode != 0
    assert "Spot: quadratic_attenuation = -2.0 is negative" in r.stderr, r.stderr[-2000:]
    assert not out.exists()


PUBLIC = sorted(f for f in os.listdir(os.path.join(ROOT, "scripts"))
                if f.endswith(".py") and not f.startswith("_"))


@pytest.mark.parametrize("script", PUBLIC)
def test_every_public_script_answers_help(script):
    """Every public scripts/*.py is a command-line tool (helpers are _private.py)."""
    r = run(script, "--help", timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.startswith(f"usage: {script}"), r.stdout[:300]


def test_helpers_are_private():
    """The modules scripts and tests import that are not tools: in the packages
    scripts/harness/ and scripts/scenes/, not beside the tools (``png`` there is
    ``harness.png``: it cannot shadow PyPI's pypng)."""
    scripts = os.path.join(ROOT, "scripts")
    assert {"png.py", "classic_loader.py"} <= set(os.listdir(os.path.join(scripts, "harness")))
    assert {"builders.py", "stability_cases.py"} <= set(os.listdir(os.path.join(scripts,
                                                                                "scenes")))
    names = set(os.listdir(scripts))
    assert not {"png.py", "classic_loader.py", "scenes.py", "stability_cases.py"} & names


def test_pure_package_never_imports_bpy():
    """Every module of the pure core (addon/lighting/) imports with bpy and mathutils
    blocked: listed from the folder, so a new module is checked without being named here."""
    folder = os.path.join(ROOT, "addon", "lighting")
    modules = sorted(f[:-3] for f in os.listdir(folder) if f.endswith(".py") and f != "__init__.py")
    assert {"reference", "metrics", "tree_keys", "gouraud_error", "gouraud_advice"} <= set(modules)
    code = (
        "import sys; sys.modules['bpy'] = None; sys.modules['mathutils'] = None\n"
        f"sys.path.insert(0, {os.path.join(ROOT, 'scripts')!r})\n"
        "from harness import classic_loader; classic_loader.load()\n"
        + "".join(f"import classic_shading.addon.lighting.{m}\n" for m in modules)
        + "print('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def _import_graph(root=ROOT):
    """{module: modules of the project it imports}, over addon/ (with addon/lighting/),
    node_groups/ and scripts/ under ``root``, read with ast: every import, at the top or
    inside a function, relative or absolute (``classic_shading.addon.X``), counts."""
    import ast

    paths = {}
    # the extension's modules by their names in the package, the scripts' by theirs with
    # scripts/ on sys.path (bench_trees, harness.png, scenes.scaling): the two do not collide
    scripts = os.path.join(root, "scripts")
    for top, base in ((os.path.join(root, "addon"), root),
                      (os.path.join(root, "node_groups"), root), (scripts, scripts)):
        for dirpath, _dirs, files in os.walk(top):
            for f in files:
                if f.endswith(".py"):
                    rel = os.path.relpath(os.path.join(dirpath, f), base)[:-3].split(os.sep)
                    paths[".".join(rel[:-1] if rel[-1] == "__init__" else rel)] = \
                        os.path.join(dirpath, f)
    graph = {}
    for name, path in paths.items():
        package = name if path.endswith("__init__.py") else name.rpartition(".")[0]
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read(), path)
        found = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = package.split(".")
                    base = ".".join(parts[:len(parts) - node.level + 1] + (
                        [node.module] if node.module else []))
                else:
                    base = (node.module or "").removeprefix("classic_shading.")
                found |= {f"{base}.{a.name}" if f"{base}.{a.name}" in paths else base
                          for a in node.names}
            elif isinstance(node, ast.Import):
                found |= {a.name.removeprefix("classic_shading.") for a in node.names}
        graph[name] = {m for m in found if m in paths and m != name}
    return graph


# The extension's rooms, bottom to top: a module may import its own room and the rooms below
# it, never one above (addon/__init__.py, which registers the interface, sits above them all).
ROOMS = ("addon.lighting", "node_groups", "addon.scene", "addon.trees", "addon.modifier",
         "addon.refresh", "addon.files", "addon.interface")


def room_of(module, rooms=ROOMS):
    """The room ``module`` (a dotted name under the extension) is in: its index in ``rooms``,
    len(rooms) for the package itself (``addon``), None for a module in no room."""
    if module == "addon":
        return len(rooms)
    for i, room in enumerate(rooms):
        if module == room or module.startswith(room + "."):
            return i
    return None


def layer_violations(graph, rooms=ROOMS) -> list:
    """Every import of ``graph`` (``_import_graph``'s) that goes up the rooms, and every
    module of the extension outside a room, as readable lines."""
    found = []
    for name in sorted(graph):
        if not name.startswith(("addon", "node_groups")):
            continue  # the scripts: they may use any room
        here = room_of(name, rooms)
        if here is None:
            found.append(f"{name} is in no room (addon/<room>/)")
            continue
        for dep in sorted(graph[name]):
            there = room_of(dep, rooms)
            if there is not None and there > here:
                found.append(f"{name} ({rooms[here]}) imports {dep} ({rooms[there]}), "
                             "a room above it")
    return found


def test_every_room_imports_only_the_rooms_below_it():
    """The rooms' order (ROOMS) holds for every import of the extension, inside functions
    too: each room can be read, and changed, knowing only the rooms below it."""
    graph = _import_graph()
    assert {"addon.scene.gather", "addon.trees.fragment_nodes", "addon.refresh.bake",
            "addon.interface.ui"} <= set(graph)
    assert not layer_violations(graph), "\n".join(layer_violations(graph))
    for room in ROOMS[2:]:  # each room says in one line what it holds
        with open(os.path.join(ROOT, *room.split("."), "__init__.py"), encoding="utf-8") as f:
            doc = f.read().strip()
        assert doc.startswith('"""') and doc.endswith('"""') and "\n" not in doc, room


def test_the_layer_check_catches_a_planted_upward_import(tmp_path):
    """A tiny extension whose scene room imports the interface (inside a function, once
    relative and once absolute) and has a module outside any room: the checker names all
    three, and the same tree without them passes."""
    files = {
        "addon/__init__.py": "from .interface import panel\n",
        "addon/lighting/__init__.py": "",
        "addon/lighting/equation.py": "",
        "addon/scene/__init__.py": "",
        "addon/scene/reader.py": "from ..lighting import equation\n\n\ndef read():\n"
                                 "    from ..interface import panel\n    return panel\n",
        "addon/scene/other.py": "def f():\n    import classic_shading.addon.interface.panel\n",
        "addon/interface/__init__.py": "",
        "addon/interface/panel.py": "from ..scene import reader\n",
        "addon/loose.py": "",
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text, encoding="utf-8")
    found = layer_violations(_import_graph(str(tmp_path)))
    print("\n".join(found))  # the planted imports, as the checker reports them
    assert found == [
        "addon.loose is in no room (addon/<room>/)",
        "addon.scene.other (addon.scene) imports addon.interface.panel (addon.interface), "
        "a room above it",
        "addon.scene.reader (addon.scene) imports addon.interface.panel (addon.interface), "
        "a room above it"]
    (tmp_path / "addon/loose.py").unlink()
    (tmp_path / "addon/scene/other.py").write_text("", encoding="utf-8")
    (tmp_path / "addon/scene/reader.py").write_text("from ..lighting import equation\n",
                                                    encoding="utf-8")
    assert layer_violations(_import_graph(str(tmp_path))) == []


def test_no_module_imports_a_module_that_imports_it_back():
    """No import cycle among the extension's modules (addon/, node_groups/) and the scripts'
    (scripts/, its harness/ and scenes/), direct or through others, counting imports inside
    functions too: each module can be read, and tested, after the ones it uses."""
    graph = _import_graph()
    assert {"addon.refresh.live", "addon.refresh.update", "addon.lighting.equation",
            "node_groups.node_backend", "bench_trees", "harness.tree_counts",
            "scenes.scaling"} <= set(graph)
    # relative imports are resolved
    assert "addon.refresh.refresh_guard" in graph["addon.refresh.update"]
    assert "harness.tree_counts" in graph["scenes.scaling"]  # imports inside functions too
    cycles, done = [], set()

    def visit(name, path):
        if name in path:
            cycles.append(path[path.index(name):] + [name])
            return
        if name in done:
            return
        for dep in sorted(graph[name]):
            visit(dep, path + [name])
        done.add(name)

    for name in sorted(graph):
        visit(name, [])
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_gouraud_error_py_writes_the_heatmap_the_table_and_the_advice(bpy_clean, tmp_path):
    scenes.highlight_sphere_scene(8, 4, resolution=(64, 64))
    bpy_clean.ops.classic_shading.update_materials()
    path = tmp_path / "sphere.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(path))
    out = tmp_path / "h.png"
    r = run("gouraud_error.py", str(path), "--output", str(out), "--budget", "0.3")
    assert r.returncode == 0, r.stderr[-2000:]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    import csv

    rows = list(csv.DictReader(open(tmp_path / "h.csv")))
    assert len(rows) == 32 and {row["object"] for row in rows} == {"Sphere"}
    errors = [float(row["gouraud_error"]) for row in rows]
    over = sum(int(row["over_budget"]) for row in rows)
    assert over == sum(e > 0.3 for e in errors) > 0
    assert f"Gouraud error: worst {max(errors):.3g} on Sphere face" in r.stdout
    assert "Subdivision level" in r.stdout
    bad = run("gouraud_error.py", str(path), "--output", str(out), "--budget", "0")
    assert bad.returncode != 0 and "--budget must be a positive number, not 0.0" in bad.stderr


def _bench_figures():
    """A bench.py run's figures as ``bench.Bench`` returns them, with round numbers."""
    MB = 2 ** 20
    step = {"s": 0.5, "cpu": 0.5, "peak": MB}
    steps = {k: dict(step) for k in ("gather", "read", "key", "light", "agree", "write",
                                      "plan", "rest")}
    steps["total"] = {"s": 2.0, "cpu": 3.0, "peak": 48 * MB}
    names = {k: [f"bake.{k}"] for k in ("gather", "read", "key", "plan", "agree", "light",
                                         "write")}
    lit = {"s": 0.25, "cpu": 0.5, "runs": [0.25], "peak": 8 * MB}
    cell = {"s": 0.01, "cpu": 0.02, "runs": 3, "peak": 480000}
    timing = {"s": 0.5, "best": 0.4, "cpu": 1.6, "runs": [0.5, 0.4]}
    return {
        "machine": "TEST MACHINE", "lights": 8, "own_bytes": 24, "seconds": 99.4,
        "command": "--quick", "load": ("1.00", "2.00"),
        "bake": {"vertices": 1_000_000, "corners": 3_992_004, "repeat": 2, "runs": [2.0, 2.1],
                 "peak": 48 * MB, "steps": steps, "names": names, "agree_ran": False,
                 "light_input": "float32", "lighting": {"straightforward": lit},
                 "lighting_repeat": 2, "block": 65536, "block_diff": 0.0, "build_s": 1.0,
                 "op_s": 2.0, "refresh_s": 0.001, "refresh_repeat": 2},
        "cycles": {"vertices": 1_000_000, "repeat": 1, "s": 30.0, "cpu": 60.0, "runs": [30.0],
                   "ours_s": 2.0, "ours_cpu": 3.0, "ours_repeat": 2, "warmup_vertices": 900,
                   "warmup_s": 1.0, "domain": "POINT", "diff_max": 2.6e-5, "diff_mean": 1e-6,
                   "bound": 1e-4, "ours_min": 0.2, "ours_max": 1.0, "clamped": 0.125,
                   "block": 65536},
        "scaling": {"sizes": [{"size": "10k", "vertices": 10_000,
                               "cells": {k: dict(cell) for k in (1, 2, 4, 8)}}],
                    "light_counts": (1, 2, 4, 8), "main_size": "1M", "reused": False},
        "modifier": {"vertices": 1_000_000, "repeat": 2, "build_s": 0.05, "build_nodes": 300,
                     "modifier": timing, "overhead": timing,
                     "numpy": dict(timing, s=1.0), "domain": "POINT", "diff": 3e-7,
                     "finite": True, "memory": {"modifier": {"peak": 96 * MB, "after": MB,
                                                             "rss": 500 * MB}},
                     "memory_vertices": 1_000_000},
        "limit": {"vertices": 1_000_000, "error": None, "flags": "-O3", "threads": 2,
                  "repeat": 2, "s": 0.1, "cpu": 0.8, "runs": [0.1, 0.1], "diff": 1e-7,
                  "peak": 12 * MB},
    }


def test_bench_page_is_written_from_the_given_figures():
    from harness import bench_page

    lines = bench_page.markdown(_bench_figures()).splitlines()
    assert lines[0] == "# Classic Shading: bake benchmark" and "Machine: TEST MACHINE." in lines
    # every cell below worked out by hand from the figures above
    assert "| **total** (`update.bake_objects`) | 2.000 | 3.000 | 100% | 48.0 |" in lines
    assert "| gather the scene state (`bake.gather`) | 0.500 | 0.500 | 25% | 1.0 |" in lines
    assert "| the rest (`view_layer.update`, checks) | 0.500 | 0.500 | 25% |  |" in lines
    assert not any(line.startswith("| ... of which") for line in lines)  # agree did not run
    assert any(line.startswith("**Peak extra memory of the bake: 48.0 MB = 50 B per vertex = "
                               "2.1x the mesh's own") for line in lines)
    assert "| **ratio Cycles / ours** | **15.0x** | 20.0x |  |" in lines
    assert "| our colours: range; share clamped at 1 | 0.200 .. 1.000; 12.5% |  |  |" in lines
    assert "| 10,000 | 0.010 / 0.020 (3) | 0.010 / 0.020 (3) | 0.010 / 0.020 (3) | " \
           "0.010 / 0.020 (3) | 1000 / 2000 | 0.5 | 48 | 2.0x |" in lines
    assert "| numpy bake (`bake_objects`, no modifier) | 1.000 | 0.400 | 1.600 | 0.50, 0.40 |" \
        in lines
    i = next(i for i, line in enumerate(lines) if line.startswith("| backend | median wall s"))
    assert [line.split(" | ")[1:] for line in lines[i + 2:i + 6]] == [  # limit ... Cycles
        ["0.100", "0.800", "**1.0x**", "1.0x", "12.0", "0.5x |"],
        ["0.500", "1.600", "**5.0x**", "2.0x", "96.0", "4.2x |"],
        ["1.000", "1.600", "**10.0x**", "2.0x", "n/a", " |"],
        ["30.00", "60.00", "**300.0x**", "75.0x", "n/a", " |"]]
    assert lines[-1].startswith("Whole benchmark: 99 s (`scripts/bench.py --quick`); load "
                                "average (1 min) 1.00 at the start, 2.00 at the end")


def test_bench_measures_finite_figures_on_a_small_grid(bpy_clean):
    """bench.py's section 1 and 3 measurements on a 20 x 20 grid (the benchmark's 1M
    replaced), their figures all there and finite, and the page's sections made of them."""
    import math

    import bench
    from classic_shading.addon.refresh import live
    from harness import bench_page

    b = bench.Bench(bench.parse(["--repeat", "1", "--sizes", "10k"]))
    try:
        with live.suspended():
            b.setup(side=20)
            bake = b.measure_bake()
            scaling = b.measure_scaling()
    finally:
        bench.light_with_modifier(True)  # the benchmark's patch of the modifier's plan undone
    assert bake["vertices"] == 400 and bake["repeat"] == 1
    assert set(bake["steps"]) == {"total", "gather", "read", "key", "light", "agree", "plan",
                                  "write", "rest"}
    for step in bake["steps"].values():
        assert math.isfinite(step["s"]) and step["s"] >= 0 and math.isfinite(step["cpu"])
    assert bake["steps"]["total"]["s"] > 0 and bake["peak"] > 0
    assert set(bake["lighting"]) == {"blocked, float32 in", "blocked, float64 in",
                                     "straightforward"}
    for variant in bake["lighting"].values():
        assert variant["s"] > 0 and variant["peak"] > 0 and len(variant["runs"]) == 1
    # both lit in float32 from the same arrays: they agree to float32 rounding
    assert 0 <= bake["block_diff"] <= 1e-5
    assert all(math.isfinite(bake[k]) and bake[k] > 0 for k in ("build_s", "op_s",
                                                                  "refresh_s"))
    [row] = scaling["sizes"]
    assert row["vertices"] == 10_000 and set(row["cells"]) == set(bench.LIGHT_COUNTS)
    for cell in row["cells"].values():
        assert cell["s"] > 0 and math.isfinite(cell["cpu"]) and cell["runs"] == 1
    assert row["cells"][bench.MAIN_LIGHTS]["peak"] > 0
    facts = {"lights": bench.MAIN_LIGHTS, "own_bytes": bench.OWN_BYTES}
    page = bench_page.section_bake(bake, facts) + bench_page.section_scaling(scaling, facts)
    assert page[0] == "## 1. Gouraud bake: 400 vertices (1,444 corners), 8 point lights"
    assert "| 10,000 |" in "\n".join(page)


def test_bench_pixel_page_is_written_from_the_given_figures():
    import bench_pixel

    times = {bench_pixel.CLASSIC: [0.3], bench_pixel.FLOOR: [0.2],
             bench_pixel.PRINCIPLED: [0.9]}
    lines = bench_pixel.page({
        "machine": "TEST MACHINE", "load": ("1.00", "2.00"), "lights": 8, "nodes": 120,
        "per_sample": 40, "summary": None, "resolution": (100, 100), "samples": 10,
        "repeat": 1, "times": times, "median": {k: v[0] for k, v in times.items()}})
    # worked out by hand: 0.3 / 0.2, 0.9 / 0.2; (0.3 - 0.2) s over 100 x 100 x 10 samples
    assert "| ... per light | 5.0 |" in lines
    assert "| classic per-pixel | 0.300 | 0.300 | **1.50x** |" in lines
    assert "| Principled BSDF | 0.900 | 0.900 | **4.50x** |" in lines
    assert "Classic above the floor: 0.100 s, 1.000 us a sample of a pixel (every pixel " \
           "counted); Principled / classic 3.00x." in lines


def test_bench_nodes_page_is_written_from_the_given_figures():
    import bench_nodes

    lines = bench_nodes.page({
        "machine": "TEST MACHINE", "load": ("1.00", "2.00"), "vertices": 500_000, "lights": 8,
        "chain": 16, "repeat": 3, "modifier_s": 0.02,
        "costs": {("ShaderNodeMath", "ADD"): 0.002, ("ShaderNodeVectorMath", "SCALE"): 0.001},
        "counts": {("ShaderNodeMath", "ADD"): 3, ("GeometryNodeStoreNamedAttribute", ""): 1}})
    # worked out by hand: 2 ms a node on 0.5M points is 4 ms per 1M; 3 of them 6 ms
    assert "| Math ADD | 4.00 | 3 | 6.0 |" in lines
    assert "| Vector Math SCALE | 2.00 | 0 |  |" in lines
    assert "| GeometryNodeStoreNamedAttribute  | n/a | 1 |  |" in lines
    assert "Field nodes in the modifier's tree: 4 (1 of kinds not measured). Their estimated " \
           "sum: 6.0 ms; the modifier's evaluation after a light moved: 20.0 ms (median of " \
           "3)." in lines


def test_bench_trees_page_is_written_from_the_given_figures():
    import bench_trees

    one, eight = "one sun, diffuse only", "eight lights, specular"
    pruned_e, full_e = (0.5, 1.0, 0.6, 0.05, 0.04, 0.06, 3), (0.5, 1.2, 0.6, 0.1, 0.09, 0.11, 3)
    trees = {(one, "pruned"): ((10, 5, 20), 0.1, pruned_e),
             (one, "full"): ((40, 20, 60), 0.2, full_e),
             (eight, "pruned"): ((30, 15, 50), 0.3, None),
             (eight, "full"): ((60, 30, 90), 0.4, None),
             bench_trees.FLOOR: (None, None, (0.5, 0.6, 0.55, 0.02, 0.01, 0.03, 3))}
    text = "\n".join(bench_trees.page({
        "machine": "TEST MACHINE", "repeat": 3, "eevee_repeat": 3, "trees": trees,
        "principled": {"resolution": (256, 256), "samples": 16,
                       "scenes": [("a lone 48x24 sphere", 0.5, 2.0, 0.25)]},
        "export": {"s": 1.5, "bytes": 2_500_000}}))
    # worked out by hand from the figures above
    assert "| one sun, diffuse only | pruned | 10 | 5 | 20 | 0.100 | 0.50 | 1.00 | 0.60 | " \
           "**0.05** (0.04..0.06) |" in text
    assert "| a constant Emission material (the floor) | - | 2 (Emission, Output) |  |  |  | " \
           "0.50 | 0.60 | 0.55 | **0.02** (0.01..0.03) |" in text
    assert "one sun, diffuse only: pruned / full compiled nodes 10 / 40 = **0.25**; per-pixel " \
           "5 / 20 = 0.25; all nodes 20 / 60 = 0.33; EEVEE compile 0.05 s against 0.10 s: " \
           "2.00x faster (above the constant Emission material's 0.02 s: 0.08 s against " \
           "0.03 s)." in text
    assert "eight lights, specular: pruned / full compiled nodes 30 / 60 = **0.50**; " \
           "per-pixel 15 / 30 = 0.50; all nodes 50 / 90 = 0.56; EEVEE not run." in text
    assert "| a lone 48x24 sphere | 0.500 | 2.000 | **4.0x** | 0.250 | 8.0x |" in text
    assert "**1.50 s** (median of 3), 2.5 MB." in text
