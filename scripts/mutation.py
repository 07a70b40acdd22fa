"""Mutation testing of the pure core (``addon/lighting/``) with the pure tests, by mutmut.

    python scripts/mutation.py [--jobs N] [--modules equation backend ...] [--tests FILE ...]
    python scripts/mutation.py --gate [--changed-since REF]   # what ./dev test runs

Run it with a Python that has the pinned tool (requirements-mutation.txt), not bpy:
``./dev mutate [ARGS]`` makes ``.venv-mut/`` from that file and runs this script.

The whole run (no ``--sample``, ``--modules`` or ``--tests``) tests every mutant of MODULES
and writes its figures to ``docs/measurements/mutation.md`` (the command, commit, date and
machine, and per module: made, killed, judged equivalent). ``--gate`` is the deterministic
sample CI runs (``--sample GATE_SAMPLE``: the mutants whose place hashes to 0 modulo it,
the same ones on every machine) with, given ``--changed-since REF``, every mutant of a
function that differs from REF's; a sample leaves out the mutants judged equivalent (they
survive every test by their verdict: the whole run tests them), and every run checks every
verdict against the mutants made.

Why a workspace: mutmut names a mutant after its file's path (``a/b.py`` -> ``a.b``) and
switches it on only where the running function's ``__module__`` has that name. The tests
import the checkout as ``classic_shading``, so the pure core goes to ``out/mutation/work/``
in a folder of that name, beside the chosen tests with the suite's own ``tests/conftest.py``
(``NonFiniteWarning`` an error, as in the suite) and ``scripts/`` (its harness). A root
conftest there imports the package under mutmut's name first, runs a mutant's own tests
soonest and leaves out the tests that need bpy (a ``registered`` fixture). Nothing in the
checkout is mutated.

Prints and writes ``out/mutation/report.md`` (each mutant not killed, with its diff and
verdict). Exits 1 when a mutant not killed has no verdict in ``tests/mutation_equivalent.json``,
when a verdict has no reason, when one matches no mutant of the code (its place is gone), and
when a test now kills the mutant it excuses (scripts/harness/mutant_verdicts.py).
"""

from __future__ import annotations

import argparse
import collections
import datetime
import hashlib
import json
import os
import platform
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))

from harness import mutant_verdicts as mv  # noqa: E402

OUT = os.path.join(ROOT, "out", "mutation")
WORK = os.path.join(OUT, "work")
PAGE = os.path.join(ROOT, "docs", "measurements", "mutation.md")
PACKAGE = "classic_shading"

# Where colour is computed (the exporters, metrics and tree keys are left to their tests).
# reference.py (the ray caster, 924 mutants) is left out: --modules ... reference
MODULES = ("equation", "backend", "block_backend", "vertex_lighting", "mesh_geometry",
           "state", "texturing")
# Every test file whose tests run without bpy and reach a mutated module (mixed files run
# their pure tests: the root conftest leaves out those with a bpy fixture).
TESTS = ("test_core_mutants.py", "test_equation.py", "test_block_backend.py",
         "test_vertex_normals.py", "test_nonfinite.py", "test_fragment.py",
         "test_state_textures_fog.py",
         "test_stability_core.py", "test_reference_fragment.py", "test_equation_pruning.py",
         "test_folded_products.py")
# The other files with tests that run without bpy, each with why it is not in the run (a
# run fails on a file with such tests in neither list: ``unlisted``); files whose every test
# needs bpy are in neither.
NOT_RUN = {
    "test_gl_spec.py": "tests tests/gl_spec.py alone, no module of addon/lighting",
    "test_metrics.py": "tests metrics.py, which is not mutated",
    "test_png_codes.py": "tests png_codes.py, which is not mutated",
    "test_mutation_verdicts.py": "checks the verdicts file against the source",
    "test_tolerances_stated.py": "reads the test sources",
    "test_skips_need.py": "reads the test sources",
    "test_needs.py": "runs pytest in a subprocess on a stand-in test",
    "test_docs.py": "reads the README and docs/",
    "test_code_fingerprint.py": "tests tree_keys' fingerprint of the tree builders' source, "
                                "which is not mutated (tree keys are left to their tests)",
    "test_light_variant.py": "tests tree_keys' LightVariant and identity, which are not "
                             "mutated (tree keys are left to their tests)",
    "test_tiers.py": "checks that every test file lies in a tier folder of tests/",
    "test_lint_config.py": "reads the lint's configuration (pyproject.toml, dev, the pins)",
    "test_gl_offscreen.py": "Mesa's offscreen context alone, no module of addon/lighting",
    "test_pyopengl_versions.py": "PyOpenGL's versions on Mesa, no module of addon/lighting",
    "test_lifecycle.py": "runs Blender in a subprocess",
    "test_packaging.py": "builds and installs the zip in subprocesses",
    "test_chromium_harness.py": "headless Chromium's WebGL2 read-back, no module of "
                                "addon/lighting",
    "test_glsl_program.py": "the program form's text (glsl_backend, glsl_program, not "
                            "mutated); what it emits of the equation is drawn against the "
                            "reference by test_glsl_program_mesa.py, which needs bpy",
    "test_gltf_lights.py": "tests gltf_lights.py's fits, which is not mutated (it reads only "
                           "equation's ATTENUATION_FLOOR and state's Light)",
    "test_limit_loop.py": "tests the benchmark's compiled limit (scripts/harness/limit_loop.c, "
                          "built with cc per run); the core is only its float64 reference",
    # pure and reaching mutated code, but too slow to run for every mutant of the functions
    # they call (seconds a mutant, traced by mutmut's first pass); what they reach is
    # covered by the files above (the equation over its domain, state's every check)
    "test_gouraud_error.py": "30 s: the dense float64 grids (equation through shade only)",
    "test_fuzz.py": "29 s: hypothesis (state's validation, which test_state_textures_fog "
                    "kills whole)",
}
TIERS = ("pure", "blender", "renders", "opengl", "project")  # tests/TIER/test_*.py
GATE_SAMPLE = 12  # --gate tests 1 mutant in 12 (about 420 of 5,000: minutes on 2 cores)

EQUIVALENT_FILE = os.path.join(ROOT, "tests", "mutation_equivalent.json")

# The workspace's root conftest, beside the suite's own tests/conftest.py (which it runs
# before): the package imported as mutmut names its files, so classic_loader.load() keeps it.
ROOT_CONFTEST = '''"""Mutation testing's workspace: the package under mutmut's names, the pure
tests only, and a mutant's own tests first (mutmut runs each mutant with -x)."""

import classic_shading  # noqa: F401  (tests/conftest.py's classic_loader.load() keeps it)

try:  # hypothesis's examples the same in every run (--tests test_fuzz.py): a verdict must
    from hypothesis import settings  # not depend on luck

    settings.register_profile("mutation", derandomize=True, database=None)
    settings.load_profile("mutation")
except ImportError:
    pass

LAST = ("test_fuzz.py", "test_gouraud_error.py")  # slow: reached only by mutants others miss


def pytest_collection_modifyitems(config, items):
    bpy = [i for i in items if "registered" in getattr(i, "fixturenames", ())]
    if bpy:
        config.hook.pytest_deselected(items=bpy)
        items[:] = [i for i in items if i not in bpy]

    def key(item):
        name = item.fspath.basename
        return (name in LAST, name != "test_core_mutants.py",
                "cases" in getattr(item, "fixturenames", ()))
    items.sort(key=key)
'''


def _markers():
    """tests/pytest.ini's markers, for the workspace's pytest section."""
    lines, on = [], False
    with open(os.path.join(ROOT, "tests", "pytest.ini"), encoding="utf-8") as f:
        for line in f:
            if line.startswith("markers"):
                on = True
            elif on and line.startswith((" ", "\t")):
                lines.append(line.rstrip())
            else:
                on = False
    return "\n".join(lines)


def build_workspace(modules, tests):
    """out/mutation/work: classic_shading/ (the package's pure part), tests/, scripts/,
    conftest.py, setup.cfg."""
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
    _copy_tests(tests, os.path.join(WORK, "tests"))
    shutil.copytree(os.path.join(ROOT, "scripts"), os.path.join(WORK, "scripts"),
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    with open(os.path.join(WORK, "conftest.py"), "w", encoding="utf-8") as f:
        f.write(ROOT_CONFTEST)
    only = "\n    ".join(f"{PACKAGE}/addon/lighting/{m}.py" for m in modules)
    with open(os.path.join(WORK, "setup.cfg"), "w", encoding="utf-8") as f:
        f.write(f"""[mutmut]
source_paths = {PACKAGE}/
only_mutate =
    {only}
also_copy =
    scripts/
    conftest.py
pytest_add_cli_args = -p no:cacheprovider -q -x
pytest_add_cli_args_test_selection = tests/
use_git_change_detection = false
track_dependencies = false

[tool:pytest]
testpaths = tests
python_files = test_*.py
markers =
{_markers()}
""")


def unlisted(tests):
    """Errors for the test files whose tests without bpy are not in ``tests`` nor in NOT_RUN,
    and for those in ``tests`` with no such test: pytest collects every file of tests/ in a
    copy of the workspace (without bpy; the root conftest drops the tests with a bpy
    fixture, a file that imports bpy fails to collect)."""
    scratch = os.path.join(OUT, "collect")
    if os.path.isdir(scratch):
        shutil.rmtree(scratch)
    shutil.copytree(WORK, scratch, ignore=shutil.ignore_patterns("mutants", "__pycache__"))
    for name in _test_files():
        _copy(test_path(name), os.path.join(scratch, "tests", test_path(name, under_tests=True)))
    run = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q",
                          "--continue-on-collection-errors", "-p", "no:cacheprovider",
                          "tests/"], cwd=scratch, capture_output=True, text=True)
    pure = {line.split("::")[0].rpartition("/")[2] for line in run.stdout.splitlines()
            if line.startswith("tests/") and "::" in line}
    errors = [f"tests/TIER/{name} has tests that run without bpy: add it to TESTS or to NOT_RUN "
              "(with why) in scripts/mutation.py" for name in sorted(pure - set(tests) -
                                                                      set(NOT_RUN))]
    errors += [f"tests/{test_path(name, True)} is in the run but has no test that runs without bpy"
               for name in sorted(set(tests) - pure)]
    return errors


def test_path(name, under_tests=False):
    """tests/TIER/NAME, the test file named (TESTS, NOT_RUN and --tests name files alone);
    relative to tests/ with ``under_tests``. None where no tier folder holds it."""
    for tier in TIERS:
        if os.path.isfile(os.path.join(ROOT, "tests", tier, name)):
            return os.path.join(tier, name) if under_tests else \
                os.path.join(ROOT, "tests", tier, name)
    return None


def _test_files():
    return sorted(name for tier in TIERS for name in os.listdir(os.path.join(ROOT, "tests", tier))
                  if name.startswith("test_") and name.endswith(".py"))


def _helpers():
    """The suite's helpers and conftest.py: every module at the top of tests/."""
    top = os.path.join(ROOT, "tests")
    return sorted(n for n in os.listdir(top) if n.endswith(".py") and not n.startswith("test_"))


def _copy(src, dst):
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    shutil.copy2(src, dst)


def _copy_tests(tests, *folders):
    for name in tests:
        if test_path(name) is None:
            raise SystemExit(f"scripts/mutation.py: error: no test file tests/TIER/{name}")
        for folder in folders:
            _copy(test_path(name), os.path.join(folder, test_path(name, under_tests=True)))
    for name in _helpers():
        for folder in folders:
            _copy(os.path.join(ROOT, "tests", name), os.path.join(folder, name))


def _mutmut(*args, progress=False):
    run = subprocess.run([sys.executable, "-m", "mutmut", *args], cwd=WORK,
                         stdout=None if progress else subprocess.DEVNULL)
    if run.returncode != 0:
        raise SystemExit(f"scripts/mutation.py: error: mutmut {args[0]} exited {run.returncode}"
                         " (--progress shows its output)")


GENERATE = """import os, sys
from mutmut.__main__ import (copy_also_copy_files, copy_src_dir, create_mutants,
                             setup_source_paths)
from mutmut.mutation.trampoline import set_mutant_under_test
set_mutant_under_test("mutant_generation")
os.makedirs("mutants", exist_ok=True)
copy_src_dir(); copy_also_copy_files(); setup_source_paths()
create_mutants(int(sys.argv[1]))
"""


def generate(jobs):
    """Make every mutant (mutmut's first step alone, through its API: 3.8.1 is pinned), so
    that a sample can be drawn from their places before any is tested."""
    run = subprocess.run([sys.executable, "-c", GENERATE, str(jobs)], cwd=WORK,
                         stdout=subprocess.DEVNULL)
    if run.returncode != 0:
        raise SystemExit(f"scripts/mutation.py: error: making the mutants exited {run.returncode}")


def results():
    """{mutant name: verdict} from mutmut's .meta files (its own exit-code table); a mutant
    not tested (yet) is "not checked"."""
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


def place_of(mutant):
    """(Place, the line in the checkout's source or None) of ``mutant``: mutmut writes each
    mutant as a function ``x_NAME__mutmut_K`` (methods ``xǁCLASSǁNAME__mutmut_K``) beside
    the original ``..._orig`` in the mutated file."""
    module, _, function = mutant.rpartition(".")
    mutated = mv.functions(os.path.join(WORK, "mutants", *module.split(".")) + ".py")
    stem = function.rpartition("__mutmut_")[0]
    source = os.path.join("addon", "lighting", module.rpartition(".")[2] + ".py")
    inner = mv.source_name(stem)
    orig, new = mutated.get(stem + "__mutmut_orig"), mutated.get(function)
    if orig is None or new is None:
        return mv.Place(source, stem, "", "(source not found)", ""), None
    name = inner.rpartition(".")[2]  # the def lines as the source writes them
    a = [orig[1][0].replace(stem + "__mutmut_orig", name)] + orig[1][1:]
    b = [new[1][0].replace(function, name)] + new[1][1:]
    place, first = mv.place_in(a, b, source, stem)
    here = mv.functions(os.path.join(ROOT, source)).get(inner)
    return place, (here[0] + first if here else None)


def module_of(mutant):
    return mutant.split(".")[3] if mutant.count(".") >= 3 else mutant


def judge(verdicts, places, entries, modules, tested):
    """(the verdict of each mutant not killed or None, the errors of the verdicts file):
    an entry of a mutated module must match exactly one mutant made, and that mutant must not
    be killed where it was tested."""
    by_place = collections.defaultdict(list)
    for name, (place, _) in places.items():
        by_place[place].append(name)
    errors = mv.problems(entries)
    files = {f"addon/lighting/{m}.py" for m in modules}
    why = {}
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or set(e) != set(mv.KEYS) or e["file"] not in files:
            continue
        names = by_place.get(mv.Place.of(e), [])
        label = f"entry {i} ({e['file']} {e['function']})"
        if not names:
            errors.append(f"{label} matches no mutant of the code:\n  {e['above']}\n"
                          f"{e['diff']}\n  {e['below']}")
        elif len(names) > 1:
            errors.append(f"{label} matches {len(names)} mutants: {', '.join(sorted(names))}")
        for name in names:
            if name in tested and verdicts[name] == "killed":
                errors.append(f"{label} excuses {name}, which a test kills now: remove it")
            why[name] = e["why"]
    survivors = {n: why.get(n) for n in tested if verdicts[n] != "killed"}
    return survivors, errors


def sample(places, every):
    """The mutants whose place (not mutmut's number) hashes to 0 modulo ``every``."""
    chosen = []
    for name, (place, _) in places.items():
        digest = hashlib.sha256(repr(dataclass_tuple(place)).encode("utf-8")).digest()
        if int.from_bytes(digest[:8], "big") % every == 0:
            chosen.append(name)
    return chosen


def dataclass_tuple(place):
    return (place.file, place.function, place.above, place.diff, place.below)


def changed_functions(ref, modules):
    """{(file, mutmut function name)} of the functions whose text differs from ``ref``'s."""
    changed = set()
    for m in modules:
        path = f"addon/lighting/{m}.py"
        old = subprocess.run(["git", "show", f"{ref}:{path}"], cwd=ROOT, capture_output=True,
                             text=True)
        if old.returncode != 0 and "exists on disk, but not in" not in old.stderr \
                and "does not exist" not in old.stderr:
            raise SystemExit(f"scripts/mutation.py: error: git show {ref}:{path}: "
                             f"{old.stderr.strip()}")
        before = {}
        if old.returncode == 0:
            tmp = os.path.join(OUT, "changed_since.py")
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(old.stdout)
            before = dict(mv.functions(tmp, {}))
        for name, (_, lines) in mv.functions(os.path.join(ROOT, path), {}).items():
            if before.get(name, (0, None))[1] != lines:
                cls, _, fn = name.rpartition(".")
                changed.add((path, f"x\u01c1{cls}\u01c1{fn}" if cls else f"x_{fn}"))
    return changed


def table(verdicts, survivors, tested):
    """The Markdown table per module: made, tested, killed, judged equivalent, not explained,
    and mutmut's other verdicts where any."""
    per = collections.defaultdict(collections.Counter)
    for name, verdict in verdicts.items():
        c = per[module_of(name)]
        c["made"] += 1
        if name in tested:
            c["tested"] += 1
            c[verdict] += 1
            if name in survivors:
                c["judged equivalent" if survivors[name] else "not explained"] += 1
    total = sum(per.values(), collections.Counter())
    other = sorted(set(total) - {"made", "tested", "killed", "judged equivalent",
                                 "not explained", "survived"})
    columns = ["made", "tested", "killed", "judged equivalent", "not explained"] + other
    rows = [[m] + [str(per[m][k]) for k in columns] for m in sorted(per)]
    rows.append(["total"] + [str(total[k]) for k in columns])
    head = ["module"] + columns
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
    out = ["| " + " | ".join(h.ljust(w) for h, w in zip(head, widths)) + " |",
           "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
    out += ["| " + " | ".join(v.ljust(w) for v, w in zip(r, widths)) + " |" for r in rows]
    return out


def report(verdicts, places, survivors, errors, seconds, tested, title):
    lines = table(verdicts, survivors, tested)
    md = [f"# Mutation testing of addon/lighting/: {title}", "",
          f"mutmut, {len(verdicts)} mutants made, {len(tested)} tested, {seconds:.0f} s.", ""]
    md += lines + ["", "## Not killed", ""]
    for name in sorted(survivors):
        place, line = places[name]
        md += [f"### {place.file}:{line} {name.rpartition('.')[2]} ({verdicts[name]})", "",
               survivors[name] or "NOT EXPLAINED", "", "```diff", f" {place.above}",
               place.diff, f" {place.below}", "```", ""]
    if errors:
        md += ["## Errors in tests/mutation_equivalent.json", ""] + [f"- {e}" for e in errors]
    path = os.path.join(OUT, "report.md")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(md) + "\n")
    print("\n".join(lines))
    unexplained = sorted(n for n, w in survivors.items() if not w)
    print(f"{len(survivors)} not killed ({len(survivors) - len(unexplained)} judged "
          f"equivalent); {seconds:.0f} s; report: {os.path.relpath(path, ROOT)}")
    for name in unexplained:
        place, line = places[name]
        print(f"  not explained: {place.file}:{line} {name} ({verdicts[name]})")
    for e in errors:
        print(f"  verdicts file: {e}")
    return lines


def _git(*args):
    run = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return run.stdout.strip() if run.returncode == 0 else ""


def machine():
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            model = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def write_page(lines, commands, jobs, seconds, title, commit, retested):
    """docs/measurements/mutation.md, from a whole run (resumed, or its survivors tested
    again with a later commit's tests, ``--again``): never typed."""
    from importlib.metadata import version

    dirty = _git("status", "--porcelain", "--", "addon", "tests", "scripts")
    when = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    md = [f"# Mutation testing: the last whole run ({title})", "",
          "Written by `scripts/mutation.py` at the end of a whole run (every mutant of every "
          "module it mutates); not edited by hand. `./dev test` runs a deterministic sample of "
          "the same mutants (`--gate`) on every run.", "",
          "- command: " + "; then ".join(f"`{c}`" for c in commands),
          f"- commit: the run began at `{commit}`; this page written at "
          f"`{_git('rev-parse', '--short', 'HEAD')}`" + (
              " with uncommitted changes to addon/, tests/ or scripts/" if dirty else "")
          + ("; the survivors tested again (`--again`) at " + ", ".join(
              f"`{c}`" for c in retested) if retested else ""),
          f"- date: {when}",
          f"- machine: {machine()}; {seconds:.0f} s in all",
          f"- tools: Python {platform.python_version()}, mutmut {version('mutmut')}, "
          f"pytest {version('pytest')}, numpy {version('numpy')}",
          f"- mutated: {', '.join(f'`addon/lighting/{m}.py`' for m in MODULES)}",
          f"- tests: {', '.join(f'`tests/{test_path(t, True)}`' for t in TESTS)} (their tests "
          "without bpy), "
          "with the suite's `tests/conftest.py`", "",
          "Made: the mutants mutmut writes; killed: a test fails on it; judged equivalent: no "
          "test can fail on it, and `tests/mutation_equivalent.json` says why, pinned to its "
          "lines; not explained: a survivor without a verdict (the run fails).", ""] + lines
    os.makedirs(os.path.dirname(PAGE), exist_ok=True)
    with open(PAGE, "w", encoding="utf-8") as f:
        f.write("\n".join(md) + "\n")
    print(f"wrote {os.path.relpath(PAGE, ROOT)}")


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(
        prog="mutation.py",
        description="Mutation testing of addon/lighting/ (mutmut) with the pure tests; writes "
                    "out/mutation/report.md and exits 1 on a survivor without a verdict or a "
                    "verdict that is wrong.")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                        help="mutants tested at once (default: the machine's cores)")
    parser.add_argument("--modules", nargs="+", default=list(MODULES), metavar="NAME",
                        help=f"modules of addon/lighting to mutate (default: {' '.join(MODULES)})")
    parser.add_argument("--tests", nargs="+", default=list(TESTS), metavar="FILE",
                        help="test files of tests/ to run (default: %(default)s)")
    parser.add_argument("--sample", type=int, metavar="N",
                        help="test only the mutants whose place hashes to 0 modulo N")
    parser.add_argument("--changed-since", metavar="REF",
                        help="test (also) every mutant of a function that differs from REF's")
    parser.add_argument("--gate", action="store_true",
                        help=f"what CI runs: --sample {GATE_SAMPLE} (with --changed-since, "
                             "those mutants too)")
    parser.add_argument("--report-only", action="store_true",
                        help="summarize the last run again without running")
    parser.add_argument("--again", nargs="*", metavar="FUNCTION",
                        help="keep the last run's mutants and verdicts; copy the tests anew "
                             "and test again the mutants that were not killed; with "
                             "functions named (mutmut's names: x_shade, xǁRecorderǁ_dot), "
                             "every mutant of theirs not killed, tested or not")
    parser.add_argument("--resume", action="store_true",
                        help="keep the last run's workspace and test the mutants it has not "
                             "tested yet (a run stopped partway; with --sample, those of the "
                             "sample), with this checkout's tests")
    parser.add_argument("--progress", action="store_true", help="show mutmut's own output")
    parser.add_argument("--unexplained-json", metavar="FILE",
                        help="write the unexplained survivors of the last run as entries for "
                             "tests/mutation_equivalent.json (with an empty reason) to FILE")
    args = parser.parse_args(argv)
    if args.gate and args.sample is None:
        args.sample = GATE_SAMPLE
    if args.sample is not None and args.sample < 1:
        parser.error(f"--sample must be 1 or more, not {args.sample}")
    if args.jobs < 1:
        parser.error(f"--jobs must be 1 or more, not {args.jobs}")
    for m in args.modules:
        if not os.path.isfile(os.path.join(ROOT, "addon", "lighting", m + ".py")):
            parser.error(f"no module addon/lighting/{m}.py")
    try:
        import mutmut  # noqa: F401
    except ImportError:
        raise SystemExit("scripts/mutation.py: error: mutmut is missing; "
                         "pip install -r requirements-mutation.txt (in a venv without bpy)") \
            from None
    state_file = os.path.join(OUT, "run.json")
    again = args.again is not None
    keep = args.report_only or again or args.resume  # the last run's workspace
    last = {}
    if keep:
        if not os.path.isfile(state_file):
            raise SystemExit("scripts/mutation.py: error: no run to report on, repeat or resume")
        with open(state_file) as f:
            last = json.load(f)
        modules, planned, seconds = last["modules"], set(last["tested"]), last["seconds"]
        whole, commit = last.get("whole", False), last.get("commit")
        retested, commands = list(last.get("retested", [])), list(last.get("commands", []))
    else:
        modules, seconds, retested, commands = args.modules, 0.0, [], []
        whole = not (args.sample or args.changed_since) and \
            args.modules == list(MODULES) and args.tests == list(TESTS)
        commit = _git("rev-parse", "HEAD")
        build_workspace(args.modules, args.tests)
    if not args.report_only:
        start = time.monotonic()
        if keep:  # the tests of this checkout, in both copies mutmut reads
            _copy_tests(args.tests, os.path.join(WORK, "tests"),
                        os.path.join(WORK, "mutants", "tests"))
        else:
            generate(args.jobs)
        made = results()
        if again:  # the survivors; of the functions named, their mutants not tested yet too
            def named(n):
                return n.rpartition(".")[2].rpartition("__mutmut_")[0] in args.again
            names = sorted(n for n, v in made.items() if v != "killed" and (
                named(n) if args.again else n in planned and v != "not checked"))
            planned |= set(names)
            retested.append(_git("rev-parse", "--short", "HEAD"))
        elif args.sample or args.changed_since:
            places = {n: place_of(n) for n in made}
            chosen = set(sample(places, args.sample)) if args.sample else set()
            if args.changed_since:
                changed = changed_functions(args.changed_since, modules)
                chosen |= {n for n, (p, _) in places.items() if (p.file, p.function) in changed}
            # a judged mutant survives every test (the whole run checks it): a sample tests
            # the others, where a new survivor or a weakened test shows
            judged = {mv.Place.of(e) for e in mv.load(EQUIVALENT_FILE)
                      if isinstance(e, dict) and set(e) == set(mv.KEYS)}
            skipped = {n for n in chosen if places[n][0] in judged}
            names = sorted(n for n in chosen - skipped
                           if not args.resume or made[n] == "not checked")
            print(f"testing {len(names)} of {len(made)} mutants ({len(skipped)} of the sample "
                  "judged equivalent, left to the whole run)")
            if args.resume:
                planned |= set(names)
        else:  # a whole run, or the rest of one
            names = sorted(n for n in made if not args.resume or made[n] == "not checked")
        if not keep:
            planned = set(names)
        stopped = ""
        try:
            if names:  # a fresh whole run names none: mutmut tests every mutant it made
                _mutmut("run", "--max-children", str(args.jobs),
                        *([] if whole and not keep else names), progress=args.progress)
        except KeyboardInterrupt:  # Ctrl-C: mutmut keeps what it tested; --resume goes on
            stopped = ", stopped"
        seconds += time.monotonic() - start
        commands.append(" ".join(["./dev mutate"] + argv)
                        + f" ({time.monotonic() - start:.0f} s{stopped})")
        with open(state_file, "w") as f:
            json.dump({"modules": modules, "tested": sorted(planned), "seconds": seconds,
                       "whole": whole, "commit": commit, "retested": retested,
                       "commands": commands}, f)
    verdicts = results()
    tested = {n for n in planned if verdicts.get(n, "not checked") != "not checked"}
    places = {n: place_of(n) for n in verdicts}
    survivors, errors = judge(verdicts, places, mv.load(EQUIVALENT_FILE), modules, tested)
    if not args.report_only and args.tests == list(TESTS):
        errors += unlisted(args.tests)
    title = (("whole run" if len(tested) == len(verdicts) else
              f"whole run, stopped: {len(tested)} of {len(verdicts)} mutants tested")
             if whole else f"{len(tested)} of {len(verdicts)} mutants")
    lines = report(verdicts, places, survivors, errors, seconds, tested, title)
    unexplained = [n for n, w in survivors.items() if not w]
    if whole:  # --report-only too: the verdicts of this checkout applied to the run
        write_page(lines, commands or [" ".join(["./dev mutate"] + argv)], args.jobs, seconds,
                   title, commit, retested)
    if args.unexplained_json:
        entries = []
        for name in sorted(unexplained):
            p, _ = places[name]
            entries.append({"file": p.file, "function": p.function, "above": p.above,
                            "diff": p.diff, "below": p.below, "why": ""})
        with open(args.unexplained_json, "w", encoding="utf-8") as f:
            json.dump(entries, f, indent=1, ensure_ascii=False)
    return 1 if unexplained or errors else 0


if __name__ == "__main__":
    sys.exit(main())
