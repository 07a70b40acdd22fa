"""One way to decide that a saved tree is stale: ``tree_keys.CODE_FINGERPRINT``, computed from
the source of the tree builders and every module of the extension they import. Shown on a
copy of the extension: editing any of those modules changes it, editing another does not, a
module a builder starts to import is covered without being named, and the modules Python
itself loads for the builders are all among those hashed."""

import os
import shutil
import subprocess
import sys

import pytest

from classic_shading.addon.lighting import tree_keys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.fixture
def copy(tmp_path):
    """The extension's code (its root ``__init__.py``, addon/, node_groups/) under tmp_path."""
    root = tmp_path / "ext"
    root.mkdir()
    shutil.copy(os.path.join(ROOT, "__init__.py"), root)
    for folder in ("addon", "node_groups"):
        shutil.copytree(os.path.join(ROOT, folder), root / folder,
                        ignore=shutil.ignore_patterns("__pycache__"))
    return root


def _append(path, text="\n# edited\n"):
    with open(path, "a", encoding="utf-8") as f:
        f.write(text)


def test_the_copy_has_the_running_code_s_fingerprint(copy):
    assert tree_keys.code_fingerprint(str(copy)) == tree_keys.CODE_FINGERPRINT


def test_every_module_the_builders_use_changes_it_and_no_other(copy):
    modules = tree_keys.code_modules(str(copy), tree_keys.TREE_BUILDERS)
    # among them what the hand-kept list left out (the folding shapes every tree) and the
    # Geometry Nodes side
    assert {"addon/lighting/backend.py", "addon/lighting/equation.py",
            "addon/lighting/tree_keys.py", "node_groups/node_backend.py",
            "node_groups/geometry_backend.py", "addon/modifier/modifier_tree.py",
            "addon/trees/material_builder.py", "addon/trees/light_groups.py"} <= set(modules)
    before = tree_keys.code_fingerprint(str(copy))
    seen = {before}
    for rel in modules:
        path = copy / rel
        text = path.read_text(encoding="utf-8")
        _append(path)
        got = tree_keys.code_fingerprint(str(copy))
        assert got not in seen, rel  # changed, and unlike any other module's edit
        seen.add(got)
        path.write_text(text, encoding="utf-8")
    assert tree_keys.code_fingerprint(str(copy)) == before
    # these build no tree
    for rel in ("addon/interface/ui.py", "addon/interface/operators.py", "addon/files/gl_io.py"):
        assert rel not in modules
        _append(copy / rel)
        assert tree_keys.code_fingerprint(str(copy)) == before, rel


def test_a_module_a_builder_starts_to_import_is_covered(copy):
    (copy / "addon" / "trees" / "planted.py").write_text("X = 1\n", encoding="utf-8")
    before = tree_keys.code_fingerprint(str(copy))
    assert "addon/trees/planted.py" not in tree_keys.code_modules(str(copy),
                                                                  tree_keys.TREE_BUILDERS)
    _append(copy / "addon" / "trees" / "driven_sources.py", "\n\ndef _planted():\n"
            "    from .planted import X  # inside a function: read all the same\n"
            "    return X\n")
    assert "addon/trees/planted.py" in tree_keys.code_modules(str(copy), tree_keys.TREE_BUILDERS)
    after = tree_keys.code_fingerprint(str(copy))
    _append(copy / "addon" / "trees" / "planted.py", "Y = 2\n")
    assert len({before, after, tree_keys.code_fingerprint(str(copy))}) == 3


def test_what_python_loads_for_the_builders_is_all_hashed():
    """An independent account of the builders' modules: Python's own import of them (bpy
    blocked: the builders import it only inside functions), every loaded module of the
    extension among ``code_modules`` (those imported inside functions are extra there)."""
    names = [rel[:-3].replace("/__init__", "").replace("/", ".")
             for rel in tree_keys.TREE_BUILDERS]
    code = (
        "import sys; sys.modules['bpy'] = None; sys.modules['mathutils'] = None\n"
        f"sys.path.insert(0, {os.path.join(ROOT, 'scripts')!r})\n"
        "from harness import classic_loader; classic_loader.load()\n"
        "import importlib\n"
        f"for name in {names!r}: importlib.import_module('classic_shading.' + name)\n"
        "for name, m in sorted(sys.modules.items()):\n"
        "    if name.startswith('classic_shading.'): print(m.__file__)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    loaded = {os.path.relpath(p, ROOT).replace(os.sep, "/") for p in r.stdout.split()}
    assert len(loaded) >= 20 and "addon/lighting/backend.py" in loaded, sorted(loaded)
    assert loaded <= set(tree_keys.code_modules(ROOT, tree_keys.TREE_BUILDERS)), \
        sorted(loaded - set(tree_keys.code_modules(ROOT, tree_keys.TREE_BUILDERS)))
