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


def _import_graph():
    """{module: modules of the project it imports}, over addon/ (with addon/lighting/) and
    node_groups/, read with ast: every import, at the top or inside a function, counts."""
    import ast

    paths = {}
    # the extension's modules by their names in the package, the scripts' by theirs with
    # scripts/ on sys.path (bench_trees, harness.png, scenes.scaling): the two do not collide
    scripts = os.path.join(ROOT, "scripts")
    for top, base in ((os.path.join(ROOT, "addon"), ROOT),
                      (os.path.join(ROOT, "node_groups"), ROOT), (scripts, scripts)):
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


def test_no_module_imports_a_module_that_imports_it_back():
    """No import cycle among the extension's modules (addon/, node_groups/) and the scripts'
    (scripts/, its harness/ and scenes/), direct or through others, counting imports inside
    functions too: each module can be read, and tested, after the ones it uses."""
    graph = _import_graph()
    assert {"addon.live", "addon.update", "addon.lighting.equation",
            "node_groups.node_backend", "bench_trees", "harness.tree_counts",
            "scenes.scaling"} <= set(graph)
    assert "addon.refresh_guard" in graph["addon.update"]  # relative imports are resolved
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
