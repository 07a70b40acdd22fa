"""The verdicts of tests/mutation_equivalent.json hold without a mutation run: each has a
reason, each is pinned to lines that are still in the code (the function, the original
lines and their neighbours), no place is judged twice; and the matcher tells places apart
that the file, function and diff alone would not (scripts/harness/mutant_verdicts.py, which
scripts/mutation.py applies to every run)."""

import os

import pytest

from harness import mutant_verdicts as mv

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ENTRIES = mv.load(os.path.join(ROOT, "tests", "mutation_equivalent.json"))


def test_every_verdict_has_its_keys_a_reason_and_one_place():
    assert ENTRIES, "no verdicts read"
    assert mv.problems(ENTRIES) == []


def test_every_verdict_is_pinned_to_code_that_is_there():
    assert mv.missing_from_source(ENTRIES, ROOT) == []


def test_the_run_and_the_test_lists_are_apart():
    import mutation

    assert not set(mutation.TESTS) & set(mutation.NOT_RUN)
    for name in list(mutation.TESTS) + list(mutation.NOT_RUN):
        assert name.startswith("test_") and name.endswith(".py"), name
    for name in mutation.TESTS:
        assert mutation.test_path(name) is not None, name  # in a tier folder
    assert all(len(why) > 10 for why in mutation.NOT_RUN.values())


SOURCE = '''def f(a, b):
    x = a + b
    y = a * b
    x = a + b
    return x, y
'''


def _entry(place, why="the same value on every input the code can get"):
    return dict(file=place.file, function=place.function, above=place.above, diff=place.diff,
                below=place.below, why=why)


def test_identical_lines_with_other_neighbours_are_two_places(tmp_path):
    lines = SOURCE.splitlines()
    first = list(lines)
    first[1] = "    x = a - b"
    second = list(lines)
    second[3] = "    x = a - b"
    p1, i1 = mv.place_in(lines, first, "m.py", "x_f")
    p2, i2 = mv.place_in(lines, second, "m.py", "x_f")
    assert (i1, i2) == (1, 3) and p1.diff == p2.diff and p1 != p2
    assert (p1.above, p1.below) == ("def f(a, b):", "y = a * b")
    assert (p2.above, p2.below) == ("y = a * b", "return x, y")
    (tmp_path / "m.py").write_text(SOURCE)
    source = mv.functions(str(tmp_path / "m.py"), {})["f"]
    assert mv.line_of(p1, source) == 2 and mv.line_of(p2, source) == 4
    assert mv.missing_from_source([_entry(p1), _entry(p2)], str(tmp_path)) == []


def test_a_verdict_without_a_reason_or_with_a_second_one_is_refused():
    lines = SOURCE.splitlines()
    mutant = list(lines)
    mutant[2] = "    y = a / b"
    place, _ = mv.place_in(lines, mutant, "m.py", "x_f")
    assert any("no reason" in p for p in mv.problems([_entry(place, why="")]))
    assert any("no reason" in p for p in mv.problems([_entry(place, why="equivalent")]))
    assert any("second verdict" in p for p in mv.problems([_entry(place), _entry(place)]))
    assert any("keys must be" in p for p in mv.problems([{"file": "m.py", "why": "x" * 30}]))


@pytest.mark.parametrize("edit", ["neighbour", "line", "function"])
def test_a_verdict_whose_code_changed_matches_nothing(tmp_path, edit):
    lines = SOURCE.splitlines()
    mutant = list(lines)
    mutant[2] = "    y = a / b"
    place, _ = mv.place_in(lines, mutant, "m.py", "x_f")
    changed = {"neighbour": SOURCE.replace("x = a + b\n    y", "x = a + 2 * b\n    y"),
               "line": SOURCE.replace("y = a * b", "y = b * a"),
               "function": SOURCE.replace("def f(", "def g(")}[edit]
    (tmp_path / "m.py").write_text(changed)
    assert len(mv.missing_from_source([_entry(place)], str(tmp_path))) == 1
