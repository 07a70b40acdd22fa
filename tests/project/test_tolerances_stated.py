"""Every tolerance reads as it is: numpy's ``allclose``/``isclose``/``assert_allclose`` add a
relative tolerance (1e-5, 1e-7) to the ``atol`` written beside it, and ``pytest.approx`` adds
``rel=1e-6`` to an ``abs=`` one, so ``atol=1e-15`` alone means 1e-5 on a colour of 1 (ten
billion times looser). Each call in tests/ and scripts/ states its ``rtol`` (``rel``), 0 where
the tolerance is absolute (read with ``ast``, not run)."""

import ast
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NUMPY = {"allclose": 3, "isclose": 3, "assert_allclose": 3}  # rtol's place when positional


def unstated(source, filename="<test>"):
    """[(call, line)] of each comparison in ``source`` whose relative tolerance is numpy's
    or pytest's default."""
    found = []
    for node in ast.walk(ast.parse(source, filename)):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
        words = {k.arg for k in node.keywords}
        if name in NUMPY and "rtol" not in words and len(node.args) < NUMPY[name]:
            found.append((name, node.lineno))
        elif name == "approx" and "abs" in words and "rel" not in words and len(node.args) < 2:
            found.append((name, node.lineno))
    return found


def _sources():
    for folder in ("tests", "scripts"):
        for base, dirs, files in os.walk(os.path.join(ROOT, folder)):
            dirs[:] = [d for d in dirs if d != "__pycache__"]
            for name in sorted(files):
                if name.endswith(".py"):
                    yield os.path.join(base, name)


def test_every_tolerance_states_its_relative_part():
    found = {}
    for path in _sources():
        with open(path, encoding="utf-8") as f:
            calls = unstated(f.read(), path)
        if calls:
            found[os.path.relpath(path, ROOT)] = calls
    assert not found, ("comparisons with a default relative tolerance (pass rtol=0, or rel=0 "
                       f"beside abs=, or the rtol you mean): {found}")


def test_the_finder_sees_each_form():
    source = '''
import numpy as np, pytest
np.allclose(a, b, atol=1e-12)
np.isclose(a, b)
np.testing.assert_allclose(a, b, atol=1e-9)
a == pytest.approx(b, abs=1e-6)
np.allclose(a, b, atol=1e-12, rtol=0)
np.isclose(a, b, 0, 1e-9)
a == pytest.approx(b, abs=1e-6, rel=0)
a == pytest.approx(b)
'''
    assert unstated(source) == [("allclose", 3), ("isclose", 4), ("assert_allclose", 5),
                                ("approx", 6)]
