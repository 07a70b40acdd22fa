"""Every skip for a missing tool goes through tests/needs.py, which fails it under CI=true: a
bare ``pytest.skip``, ``skipif``, ``mark.skip`` or ``importorskip`` anywhere in tests/ is
refused unless it is one of the few listed here, which skip for a Blender version's own
features, not for a tool of the machine (read with ``ast``, not run)."""

import ast
import os

import suite_files

SKIPS = {"skip", "skipif", "importorskip"}

# (file, the function the skip is in): why it is no tool's skip. Each must still be there.
NOT_A_TOOL = {
    ("test_convert.py", "test_lights_temperature_exposure_normalize"):
        "Blender before 4.x's lights have no Temperature, Exposure or Normalize",
    ("test_convert.py", "test_match_cycles_renders_as_cycles_diffuse"):
        "Blender versions whose lights have no Normalize",
    ("test_locks.py", "test_this_environment_is_its_lock"):
        "a bpy version that ./dev does not test has no lock to compare with",
}


def bare_skips(source, filename="<test>"):
    """[(function, line)] of each skip in ``source`` not made by needs.mark/needs.check."""
    tree = ast.parse(source, filename)
    found = []

    def visit(node, function):
        for child in ast.iter_child_nodes(node):
            inner = child.name if isinstance(child, (ast.FunctionDef,
                                                     ast.AsyncFunctionDef)) else function
            if isinstance(child, (ast.Call, ast.Attribute)):
                name = child.func if isinstance(child, ast.Call) else child
                if isinstance(name, ast.Attribute) and name.attr in SKIPS and \
                        _root(name.value) != "needs":
                    found.append((function, child.lineno))
                    continue  # the call's own attribute is this skip, once
            visit(child, inner)

    visit(tree, "<module>")
    return sorted(found, key=lambda f: f[1])


def _root(node):
    while isinstance(node, (ast.Attribute, ast.Call)):
        node = node.value if isinstance(node, ast.Attribute) else node.func
    return node.id if isinstance(node, ast.Name) else None


def _all_bare():
    found = {}
    for path in suite_files.python_files():
        name = os.path.basename(path)
        if name != "needs.py":
            with open(os.path.join(suite_files.TESTS, path), encoding="utf-8") as f:
                for function, line in bare_skips(f.read(), name):
                    found.setdefault((name, function), []).append(line)
    return found


def test_no_skip_for_a_tool_bypasses_needs():
    bare = _all_bare()
    tools = {k: v for k, v in bare.items() if k not in NOT_A_TOOL}
    assert not tools, ("skips outside tests/needs.py (use needs.mark or needs.check, so that "
                       f"CI fails them): {tools}")
    stale = sorted(set(NOT_A_TOOL) - set(bare))
    assert not stale, f"listed as version skips but no longer skipping: {stale}"


def test_the_finder_sees_each_form_of_skip():
    source = '''
import pytest, needs
pytestmark = pytest.mark.skipif(not OK, reason="no OpenGL")
good = needs.mark(OK, needs.MESA, "why")

@pytest.mark.skip(reason="later")
def test_a():
    np = pytest.importorskip("numpy")
    needs.check(False, needs.C_COMPILER)
    if x:
        pytest.skip("no cc")
'''
    assert bare_skips(source) == [("<module>", 3), ("test_a", 6), ("test_a", 8),
                                  ("test_a", 11)]
