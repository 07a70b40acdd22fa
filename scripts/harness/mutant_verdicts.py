"""The verdicts on mutants no test kills (``tests/mutation_equivalent.json``), pinned to
their place.

A verdict names the file, the function, the mutated lines (``diff``: ``-`` the original,
``+`` the mutant) and the source line on either side (``above``, ``below``): two identical
lines in one function with other neighbours are two places, each judged on its own, and a
verdict follows its code when the function gains a line (mutmut's mutant numbers move then).
A verdict whose place is no longer in the code, or that has no reason, is refused. Pure
Python: scripts/mutation.py applies the verdicts to a run, and
tests/project/test_mutation_verdicts.py checks them against the source without one.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import os

KEYS = ("file", "function", "above", "diff", "below", "why")
MIN_REASON = 20  # characters: a reason says why no output can tell the mutant apart


@dataclasses.dataclass(frozen=True)
class Place:
    """Where a mutant is: its file (``addon/lighting/x.py``), mutmut's function name
    (``x_name`` or ``xǁClassǁname``), the changed lines and their neighbours."""
    file: str
    function: str
    above: str
    diff: str
    below: str

    @classmethod
    def of(cls, entry):
        return cls(*(entry[k] for k in KEYS[:-1]))

    def removed(self):
        return [line[1:] for line in self.diff.splitlines() if line.startswith("-")]


def source_name(function):
    """mutmut's ``x_name`` / ``xǁClassǁname`` -> ``name`` / ``Class.name``."""
    if function.startswith("x\u01c1"):
        return ".".join(function[2:].split("\u01c1"))
    return function[2:] if function.startswith("x_") else function


_FUNCTIONS = {}  # functions()'s own cache, by path


def functions(path, cache=None):
    """{``name`` or ``Class.name``: (first line number, its source lines)} of a file
    (``cache``: a dict of earlier answers; ``{}`` reads the file afresh)."""
    cache = _FUNCTIONS if cache is None else cache
    if path not in cache:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        lines = text.splitlines()
        found = {}
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                        found[f"{node.name}.{item.name}"] = (
                            item.lineno, lines[item.lineno - 1:item.end_lineno])
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                found.setdefault(node.name, (node.lineno, lines[node.lineno - 1:node.end_lineno]))
        cache[path] = found
    return cache[path]


def place_in(orig, new, file, function):
    """The Place of a mutant from its function's lines before (``orig``) and after (``new``),
    and the index of its first changed line in ``orig``."""
    start = next((i for i, (x, y) in enumerate(zip(orig, new)) if x != y), min(len(orig), len(new)))
    end_o, end_n = len(orig), len(new)
    while end_o > start and end_n > start and orig[end_o - 1] == new[end_n - 1]:
        end_o, end_n = end_o - 1, end_n - 1
    # one hunk from the first changed line to the last: its '-' lines are consecutive
    text = "\n".join(["-" + line for line in orig[start:end_o]] +
                     ["+" + line for line in new[start:end_n]])
    above = orig[start - 1].strip() if start > 0 else ""
    below = orig[end_o].strip() if end_o < len(orig) else ""
    return Place(file, function, above, text, below), start


def load(path):
    if not os.path.isfile(path):
        return []
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def problems(entries):
    """What makes entries unusable on their own: wrong keys, an empty or token reason, a diff
    without a changed line, two verdicts for one place."""
    found, seen = [], set()
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or set(e) != set(KEYS):
            found.append(f"entry {i}: keys must be {', '.join(KEYS)}; has "
                         f"{sorted(e) if isinstance(e, dict) else type(e).__name__}")
            continue
        if not all(isinstance(e[k], str) for k in KEYS):
            found.append(f"entry {i} ({e.get('function')}): every value must be a string")
            continue
        if len(e["why"].strip()) < MIN_REASON:
            found.append(f"entry {i} ({e['file']} {e['function']}): no reason given "
                         f"({e['why']!r}); say why no output tells the mutant apart")
        if not any(line.startswith("-") for line in e["diff"].splitlines()):
            found.append(f"entry {i} ({e['file']} {e['function']}): the diff has no '-' line")
        place = Place.of(e)
        if place in seen:
            found.append(f"entry {i} ({e['file']} {e['function']}): a second verdict for "
                         f"one place:\n{e['diff']}")
        seen.add(place)
    return found


def missing_from_source(entries, root):
    """Entries whose place is not in the checkout's code: the function is gone, or its lines
    no longer hold ``above``, the original lines and ``below`` one after the other."""
    found = []
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or set(e) != set(KEYS):
            continue  # problems() names it
        place = Place.of(e)
        path = os.path.join(root, place.file)
        if not os.path.isfile(path):
            found.append(f"entry {i}: no file {place.file}")
            continue
        got = functions(path).get(source_name(place.function))
        if got is None:
            found.append(f"entry {i}: no function {source_name(place.function)} in {place.file}")
            continue
        if line_of(place, got) is None:
            found.append(f"entry {i} ({place.file} {source_name(place.function)}): its lines "
                         f"are not in the code:\n  {place.above}\n{place.diff}\n  {place.below}")
    return found


def line_of(place, function):
    """The source line number of ``place``'s first changed line in ``function`` (a value of
    ``functions``), or None where its neighbours and original lines are not found there."""
    first, lines = function
    body = [line.strip() for line in lines]
    span = [line.strip() for line in place.removed()]
    for j in range(len(body) - len(span) + 1):
        if body[j:j + len(span)] != span:
            continue
        if (body[j - 1] if j > 0 else "") != place.above:
            continue
        if (body[j + len(span)] if j + len(span) < len(body) else "") != place.below:
            continue
        return first + j
    return None
