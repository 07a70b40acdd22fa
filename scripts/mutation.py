"""Mutation testing of the pure core (``addon/lighting/``) with the fast tests, by mutmut.

    python scripts/mutation.py [--jobs N] [--modules equation backend ...] [--tests FILE ...]

Run it with a Python that has the pinned tool (requirements-mutation.txt), not bpy:

    python3.11 -m venv .venv-mut && .venv-mut/bin/pip install -r requirements-mutation.txt
    .venv-mut/bin/python scripts/mutation.py

Why a workspace: mutmut names a mutant after its file's path (``a/b.py`` -> ``a.b``) and
switches it on only where the running function's ``__module__`` has that name. The tests
import the checkout as ``classic_shading`` (tests/conftest.py, whatever the folder is
called), so the pure core and the fast tests are copied into ``out/mutation/work/`` with
the package under a folder of that name, where the two names agree; the tests there run
without bpy and without tests/conftest.py (they need only the package on the path, which
mutmut puts there). Nothing in the checkout is mutated.

Prints and writes ``out/mutation/report.md``: mutants made, killed, survived, timed out
(with the rest of mutmut's verdicts), per module, and each survivor with its diff. Exits 1
when a mutant survives that ``EQUIVALENT`` does not list, so a new survivor fails the run.
"""

from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "out", "mutation")
WORK = os.path.join(OUT, "work")
PACKAGE = "classic_shading"

# Where colour is computed (the exporters, metrics and tree keys are left to their tests).
MODULES = ("equation", "backend", "block_backend", "vertex_lighting", "mesh_geometry",
           "state", "texturing")  # reference.py (the ray caster, 924 mutants): --modules ... reference
# The fast tests: pure numpy, no bpy, no rendering (about 10 s together).
TESTS = ("test_equation.py", "test_block_backend.py", "test_vertex_normals.py",
         "test_nonfinite.py", "test_core_mutants.py", "test_fragment.py", "test_state_v2.py")
HELPERS = ("gl_spec.py", "core_reference.py")  # imported by the tests, not tests themselves

# Survivors judged equivalent (no colour, error or result can tell them from the original),
# each with the reason: a list of {"file", "function", "diff", "why"}, matched by function and
# diff (not by mutmut's number, which moves when a function gains a line).
EQUIVALENT_FILE = os.path.join(ROOT, "tests", "mutation_equivalent.json")


def _load_equivalent():
    if not os.path.isfile(EQUIVALENT_FILE):
        return []
    with open(EQUIVALENT_FILE, encoding="utf-8") as f:
        return json.load(f)


def _key(mutant):
    """(file, function, diff): what identifies a mutant across runs."""
    where, text = diff_of(mutant)
    return where.split(":")[0], mutant.rpartition(".")[2].rpartition("__mutmut_")[0], text


def _why(mutant, equivalent):
    file, function, text = _key(mutant)
    for e in equivalent:
        if (e["file"], e["function"], e["diff"]) == (file, function, text):
            return e["why"]
    return None


# The workspace's only conftest (tests/conftest.py, which loads bpy's way, is not copied):
# a mutant is tested with -x, so the tests that kill soonest go first.
ORDER_CONFTEST = '''"""Mutation testing's order: this core's hand-derived tests, then its random comparisons
(a fixture of cases made once per process), then the other files."""


def pytest_collection_modifyitems(items):
    def key(item):
        own = item.fspath.basename == "test_core_mutants.py"
        return (not own, "cases" in getattr(item, "fixturenames", ()))
    items.sort(key=key)
'''


def build_workspace(modules, tests):
    """out/mutation/work: classic_shading/ (the package's pure part), tests/, setup.cfg."""
    if os.path.isdir(WORK):
        shutil.rmtree(WORK)
    pkg = os.path.join(WORK, PACKAGE)
    os.makedirs(os.path.join(pkg, "addon", "lighting"))
    shutil.copy2(os.path.join(ROOT, "__init__.py"), os.path.join(pkg, "__init__.py"))
    shutil.copy2(os.path.join(ROOT, "addon", "__init__.py"),
                 os.path.join(pkg, "addon", "__init__.py"))
    lighting = os.path.join(ROOT, "addon", "lighting")
    for name in sorted(os.listdir(lighting)):
        if name.endswith(".py"):
            shutil.copy2(os.path.join(lighting, name), os.path.join(pkg, "addon", "lighting", name))
    os.makedirs(os.path.join(WORK, "tests"))
    for name in tuple(tests) + HELPERS:
        src = os.path.join(ROOT, "tests", name)
        if os.path.isfile(src):
            shutil.copy2(src, os.path.join(WORK, "tests", name))
    with open(os.path.join(WORK, "tests", "conftest.py"), "w", encoding="utf-8") as f:
        f.write(ORDER_CONFTEST)
    only = "\n    ".join(f"{PACKAGE}/addon/lighting/{m}.py" for m in modules)
    with open(os.path.join(WORK, "setup.cfg"), "w", encoding="utf-8") as f:
        f.write(f"""[mutmut]
source_paths = {PACKAGE}/
only_mutate =
    {only}
pytest_add_cli_args = -p no:cacheprovider -q -x
pytest_add_cli_args_test_selection = tests/
use_git_change_detection = false
track_dependencies = false

[tool:pytest]
testpaths = tests
python_files = test_*.py
""")


def results():
    """{mutant name: verdict} from mutmut's .meta files (its own exit-code table)."""
    from mutmut.stats import status_by_exit_code

    out = {}
    for base, _, files in os.walk(os.path.join(WORK, "mutants")):
        for name in files:
            if name.endswith(".meta"):
                with open(os.path.join(base, name), encoding="utf-8") as f:
                    meta = json.load(f)
                for key, code in meta.get("exit_code_by_key", {}).items():
                    out[key] = status_by_exit_code[code]
    return out


def _functions(path, cache={}):
    """{function name: (first line number, source lines from the def line)} of a file;
    in a mutated file, mutmut writes each mutant as a function ``x_NAME__mutmut_K`` (methods
    ``xǁCLASSǁNAME__mutmut_K``) beside the original ``..._orig``."""
    import ast

    if path not in cache:
        with open(path, encoding="utf-8") as f:
            text = f.read()
        lines = text.splitlines()
        found = {}
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef):
                for item in node.body:
                    if isinstance(item, ast.FunctionDef):
                        found[f"{node.name}.{item.name}"] = (item.lineno, lines[item.lineno - 1:item.end_lineno])
            if isinstance(node, ast.FunctionDef):
                found.setdefault(node.name, (node.lineno, lines[node.lineno - 1:node.end_lineno]))
        cache[path] = found
    return cache[path]


def diff_of(mutant):
    """(file:line, the mutated lines against the original function) of ``mutant``."""
    import difflib

    module, _, function = mutant.rpartition(".")
    mutated = _functions(os.path.join(WORK, "mutants", *module.split(".")) + ".py")
    stem = function.rpartition("__mutmut_")[0]
    orig, new = mutated.get(stem + "__mutmut_orig"), mutated.get(function)
    source = os.path.join("addon", "lighting", module.rpartition(".")[2] + ".py")
    if stem.startswith("x\u01c1"):
        key = ".".join(stem[2:].split("\u01c1"))  # xǁClassǁmethod -> Class.method
    else:
        key = stem[2:]
    here = _functions(os.path.join(ROOT, source)).get(key)
    if orig is None or new is None:
        return source, "(source not found)"
    a = [orig[1][0].replace(stem + "__mutmut_orig", stem)] + orig[1][1:]
    b = [new[1][0].replace(function, stem)] + new[1][1:]  # the def lines: the same name
    first = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
    where = f"{source}:{here[0] + first}" if here else source
    text = "\n".join(l for l in difflib.unified_diff(a, b, lineterm="", n=0)
                     if not l.startswith(("+++", "---", "@@")))
    return where, text


def module_of(mutant):
    return mutant.split(".")[3] if mutant.count(".") >= 3 else mutant


def report(verdicts, seconds, equivalent):
    per = collections.defaultdict(collections.Counter)
    for name, verdict in verdicts.items():
        per[module_of(name)][verdict] += 1
    total = collections.Counter(verdicts.values())
    columns = ["made", "killed", "survived", "timeout"] + sorted(
        set(total) - {"killed", "survived", "timeout"})
    rows = []
    for module in sorted(per) + ["total"]:
        c = total if module == "total" else per[module]
        rows.append([module, str(sum(c.values()))] + [str(c[k]) for k in columns[1:]])
    widths = [max(len(r[i]) for r in rows + [["module"] + columns]) for i in range(len(columns) + 1)]
    table = ["| " + " | ".join(h.ljust(w) for h, w in zip(["module"] + columns, widths)) + " |",
             "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    table += ["| " + " | ".join(v.ljust(w) for v, w in zip(r, widths)) + " |" for r in rows]
    survivors = sorted(n for n, v in verdicts.items() if v != "killed")
    unexplained = [n for n in survivors if _why(n, equivalent) is None]
    md = ["# Mutation testing of addon/lighting/", "",
          f"mutmut, {len(verdicts)} mutants, {seconds:.0f} s.", ""] + table + [""]
    md += ["## Not killed", ""]
    for name in survivors:
        why = _why(name, equivalent) or "NOT EXPLAINED"
        where, text = diff_of(name)
        md += [f"### {where} {name.rpartition('.')[2]} ({verdicts[name]})", "", why, "",
               "```diff", text, "```", ""]
    path = os.path.join(OUT, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(md))
    print("\n".join(table))
    print(f"{len(survivors)} not killed ({len(survivors) - len(unexplained)} judged "
          f"equivalent); {seconds:.0f} s; report: {os.path.relpath(path, ROOT)}")
    for name in unexplained:
        print(f"  not explained: {name} ({verdicts[name]})")
    return unexplained


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="mutation.py",
        description="Mutation testing of addon/lighting/ (mutmut) with the fast pure tests; "
                    "writes out/mutation/report.md and exits 1 on an unexplained survivor.")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="mutants tested at once (default: the machine's cores)")
    parser.add_argument("--modules", nargs="+", default=list(MODULES), metavar="NAME",
                        help=f"modules of addon/lighting to mutate (default: {' '.join(MODULES)})")
    parser.add_argument("--tests", nargs="+", default=list(TESTS), metavar="FILE",
                        help="test files of tests/ to run (default: %(default)s)")
    parser.add_argument("--report-only", action="store_true",
                        help="summarize the last run again without running")
    parser.add_argument("--again", action="store_true",
                        help="keep the last run's mutants and verdicts; copy the tests anew "
                             "and test again only the mutants that were not killed (mutmut "
                             "maps tests to functions by name in its first run: a test that "
                             "was changed, not added, needs a fresh run)")
    parser.add_argument("--progress", action="store_true", help="show mutmut's own output")
    parser.add_argument("--unexplained-json", metavar="FILE",
                        help="write the unexplained survivors of the last run as entries for "
                             "tests/mutation_equivalent.json (with an empty reason) to FILE")
    args = parser.parse_args(argv)
    try:
        import mutmut  # noqa: F401
    except ImportError:
        raise SystemExit("scripts/mutation.py: error: mutmut is missing; "
                         "pip install -r requirements-mutation.txt (in a venv without bpy)")
    seconds_file = os.path.join(OUT, "seconds")
    if args.report_only:
        with open(seconds_file) as f:
            seconds = float(f.read())
    else:
        names = []
        if args.again:
            if not os.path.isdir(os.path.join(WORK, "mutants")):
                raise SystemExit("scripts/mutation.py: error: --again needs a run first")
            names = sorted(n for n, v in results().items() if v != "killed")
            for name in tuple(args.tests) + HELPERS:
                for where in ("tests", os.path.join("mutants", "tests")):
                    src = os.path.join(ROOT, "tests", name)
                    if os.path.isfile(src):
                        shutil.copy2(src, os.path.join(WORK, where, name))
            with open(seconds_file) as f:
                before = float(f.read())
        else:
            for m in args.modules:
                if not os.path.isfile(os.path.join(ROOT, "addon", "lighting", m + ".py")):
                    raise SystemExit(f"scripts/mutation.py: error: no module "
                                     f"addon/lighting/{m}.py")
            build_workspace(args.modules, args.tests)
            before = 0.0
        start = time.monotonic()
        run = subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children",
                              str(args.jobs)] + names, cwd=WORK,
                             stdout=None if args.progress else subprocess.DEVNULL)
        seconds = before + time.monotonic() - start
        if run.returncode != 0:
            raise SystemExit(f"scripts/mutation.py: error: mutmut run exited {run.returncode}")
        with open(seconds_file, "w") as f:
            f.write(f"{seconds}\n")
    unexplained = report(results(), seconds, _load_equivalent())
    if args.unexplained_json:
        entries = []
        for name in unexplained:
            file, function, text = _key(name)
            entries.append({"file": file, "function": function, "diff": text, "why": ""})
        with open(args.unexplained_json, "w", encoding="utf-8") as f:
            json.dump(entries, f, indent=1, ensure_ascii=False)
    return 1 if unexplained else 0


if __name__ == "__main__":
    sys.exit(main())
