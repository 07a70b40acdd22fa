"""Security: no Python-expression drivers, nothing evaluated from a file, JSON only, and
the manifest asks only for what is used."""

import ast
import os
import tomllib

from scenes import builders as scenes

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIPPED = ["__init__.py", "addon", "node_groups"]
FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__", "execfile"}
FORBIDDEN_MODULES = {"pickle", "marshal", "shelve", "subprocess", "ctypes"}


def shipped_sources():
    for entry in SHIPPED:
        path = os.path.join(ROOT, entry)
        if os.path.isfile(path):
            yield path
            continue
        for folder, _, files in os.walk(path):
            yield from (os.path.join(folder, f) for f in files if f.endswith(".py"))


def test_no_eval_exec_or_unsafe_modules_in_shipped_code():
    found = []
    for path in shipped_sources():
        tree = ast.parse(open(path, encoding="utf-8").read(), path)
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and \
                    node.func.id in FORBIDDEN_CALLS:
                found.append(f"{path}:{node.lineno} {node.func.id}()")
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                    [node.module or ""]
                for name in names:
                    if name.split(".")[0] in FORBIDDEN_MODULES:
                        found.append(f"{path}:{node.lineno} import {name}")
    assert not found, found


def test_generated_drivers_are_sum_drivers_without_expressions(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.context.scene.classic_shading.local_viewer = False  # the camera's axis too
    bpy_clean.ops.classic_shading.update_materials()
    trees = [m.node_tree for m in bpy_clean.data.materials if m.node_tree] + \
        list(bpy_clean.data.node_groups)  # the lights' and the camera's shared groups
    drivers = [d for t in trees if t.animation_data for d in t.animation_data.drivers]
    assert len(drivers) >= 10
    for fcurve in drivers:
        driver = fcurve.driver
        assert driver.type == "SUM", fcurve.data_path
        assert not driver.use_self
        for var in driver.variables:
            assert var.type in ("TRANSFORMS", "SINGLE_PROP"), var.type


def test_manifest_permissions_say_only_files():
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        manifest = tomllib.load(f)
    permissions = manifest.get("permissions", {})
    assert set(permissions) == {"files"}
    assert "import" in permissions["files"].lower() and "export" in permissions["files"].lower()


def test_importer_reads_json_only():
    source = open(os.path.join(ROOT, "addon", "lighting", "gl_import.py")).read()
    assert "json.loads(" in source and "parse_constant" in source  # NaN/Infinity refused
    assert "MAX_BYTES" in open(os.path.join(ROOT, "addon", "files", "gl_io.py")).read()
