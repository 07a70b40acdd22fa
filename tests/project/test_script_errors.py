"""Bad input to the scripts: each exits non-zero with one line on stderr naming the file,
object or value, and no traceback (unless --debug), run as a user runs them."""

import os
import re
import subprocess
import sys

import gl_offscreen  # first: it picks PyOpenGL's platform

import pytest

import needs
from scenes import builders as scenes

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GL_OK, GL_WHY = gl_offscreen.available()


def run(script, *args):
    path = script if os.path.isabs(script) else os.path.join(ROOT, "scripts", script)
    return subprocess.run([sys.executable, path, *map(str, args)], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)


@pytest.fixture(scope="module")
def files(registered, tmp_path_factory):
    """A good scene, one without a camera, a truncated one, a non-.blend, random bytes, a
    directory, a lighting file, a file to put outputs 'in' and a directory named x.png."""
    bpy = registered
    d = tmp_path_factory.mktemp("bad_input")
    scenes.three_lights_scene()
    bpy.ops.wm.save_as_mainfile(filepath=str(d / "good.blend"))
    from classic_shading.addon.files import gl_io

    gl_io.export_file(bpy.context.scene, str(d / "state.json"))
    bpy.data.objects.remove(bpy.data.objects["Camera"])
    gl_io.export_file(bpy.context.scene, str(d / "nocam.json"))
    bpy.ops.wm.save_as_mainfile(filepath=str(d / "nocam.blend"))
    scenes.clear()
    data = (d / "good.blend").read_bytes()
    (d / "truncated.blend").write_bytes(data[:len(data) // 3])
    (d / "notes.blend").write_text("glLightfv(GL_LIGHT0, GL_DIFFUSE, white);\n")
    (d / "noise.blend").write_bytes(bytes(range(7, 256)) * 8)
    (d / "folder.blend").mkdir()
    (d / "a_file").write_text("not a folder\n")
    (d / "taken.png").mkdir()
    return d


def one_line(r):
    lines = [line for line in r.stderr.splitlines() if line.strip()]
    assert r.returncode != 0, r.stderr[-2000:]
    assert "Traceback" not in r.stderr, r.stderr[-2000:]
    assert len(lines) == 1, r.stderr[-2000:]
    print(f"\n  {lines[0]}")
    return lines[0]


# (script, arguments, the one line): {d} is the folder of ``files``; a line is a regex
# only where Blender's own words or Python's argparse quoting differ between versions
CASES = [
    ("render.py", ["{d}/missing.blend", "--output", "{d}/o.png"],
     "render.py: error: no such file: {d}/missing.blend"),
    ("render.py", ["{d}/notes.blend", "--output", "{d}/o.png"],
     "render.py: error: {d}/notes.blend is not a .blend file (no BLENDER header)"),
    ("render.py", ["{d}/noise.blend", "--output", "{d}/o.png"],
     "render.py: error: {d}/noise.blend is not a .blend file (no BLENDER header)"),
    ("render.py", ["{d}/folder.blend", "--output", "{d}/o.png"],
     "render.py: error: {d}/folder.blend is a directory, not a .blend file"),
    ("render.py", ["{d}/truncated.blend", "--output", "{d}/o.png"],
     re.compile(r"render\.py: error: Loading \"{d}/truncated\.blend\" failed: .+")),
    ("render.py", ["{d}/nocam.blend", "--output", "{d}/o.png"],
     "render.py: error: scene 'Scene' of nocam.blend has no camera (add one, or pick it in "
     "Scene > Camera)"),
    ("render.py", ["{d}/good.blend", "--output", "{d}/a_file/o.png"],
     "render.py: error: cannot write {d}/a_file/o.png: {d}/a_file is a file, not a folder"),
    ("render.py", ["{d}/good.blend", "--output", "{d}/taken.png"],
     "render.py: error: cannot write {d}/taken.png: it is a directory"),
    ("render.py", ["{d}/good.blend", "--output", "/proc/classic_shading_test/o.png"],
     re.compile(r"render\.py: error: cannot write /proc/classic_shading_test/o\.png: .+")),
    ("render.py", ["{d}/good.blend", "--output", "{d}/o.png", "--mode", "phong"],
     re.compile(r"render\.py: error: argument --mode: invalid choice: 'phong' \(choose from "
                r".*pixel.*flat.*gouraud.*\) \(see --help\)")),
    ("render.py", ["{d}/good.blend", "--output", "{d}/o.png", "--lighting", "{d}/notes.blend"],
     re.compile(r"render\.py: error: {d}/notes\.blend: file: file = 'JSONDecodeError' is not "
                r"JSON: .+")),
    ("export_gl.py", ["{d}/noise.blend", "--output", "{d}/s.json"],
     "export_gl.py: error: {d}/noise.blend is not a .blend file (no BLENDER header)"),
    ("export_gl.py", ["{d}/folder.blend", "--output", "{d}/s.json"],
     "export_gl.py: error: {d}/folder.blend is a directory, not a .blend file"),
    ("export_gl.py", ["{d}/good.blend", "--output", "{d}/a_file/s.json"],
     "export_gl.py: error: cannot write {d}/a_file/s.json: {d}/a_file is a file, not a folder"),
    ("export_gl.py", ["{d}/good.blend", "--output", "{d}/taken.png"],
     "export_gl.py: error: cannot write {d}/taken.png: it is a directory"),
    ("export_gl.py", ["{d}/good.blend", "--output", "{d}/s.json", "--form", "hlsl"],
     re.compile(r"export_gl\.py: error: argument --form: invalid choice: 'hlsl' .+")),
    ("gouraud_error.py", ["{d}/noise.blend", "--output", "{d}/h.png"],
     "gouraud_error.py: error: {d}/noise.blend is not a .blend file (no BLENDER header)"),
    ("gouraud_error.py", ["{d}/nocam.blend", "--output", "{d}/h.png"],
     "gouraud_error.py: error: scene 'Scene' of nocam.blend has no camera (add one, or pick "
     "it in Scene > Camera)"),
    ("gouraud_error.py", ["{d}/good.blend", "--output", "{d}/a_file/h.png"],
     "gouraud_error.py: error: cannot write {d}/a_file/h.png: {d}/a_file is a file, not a "
     "folder"),
    ("gouraud_error.py", ["{d}/good.blend", "--output", "{d}/h.exr"],
     "gouraud_error.py: error: --output must end in .png, not '.exr' (see --help)"),
    ("demo.py", ["--out", "{d}/a_file/demo"],
     "demo.py: error: cannot write {d}/a_file/demo: {d}/a_file is a file, not a folder"),
    ("course_pictures.py", ["--out", "{d}/a_file"],
     "course_pictures.py: error: cannot write {d}/a_file: {d}/a_file is a file, not a folder"),
    ("report.py", ["--out", "{d}/a_file/report"],
     "report.py: error: cannot write {d}/a_file/report: {d}/a_file is a file, not a folder"),
    ("stability.py", ["--out", "{d}/taken.png"],
     "stability.py: error: cannot write {d}/taken.png: it is a directory"),
    ("bench.py", ["--out", "{d}/a_file/bench.md"],
     "bench.py: error: cannot write {d}/a_file/bench.md: {d}/a_file is a file, not a folder"),
    ("bench_trees.py", ["--out", "{d}/a_file/trees.md"],
     "bench_trees.py: error: cannot write {d}/a_file/trees.md: {d}/a_file is a file, not a "
     "folder"),
    ("bench_gouraud_error.py", ["--obj", "{d}/missing.obj"],
     "bench_gouraud_error.py: error: --obj {d}/missing.obj: no such file (see --help)"),
    ("bench_gouraud_error.py", ["--code", "{d}"],
     "bench_gouraud_error.py: error: --code {d}: not a checkout of the extension (no "
     "blender_manifest.toml) (see --help)"),
    ("bench_gouraud_error.py", ["--repeat", "0"],
     "bench_gouraud_error.py: error: --repeat must be at least 1, not 0 (see --help)"),
    ("export_gltf.py", ["{d}/noise.blend", "--output", "{d}/s.glb"],
     "export_gltf.py: error: {d}/noise.blend is not a .blend file (no BLENDER header)"),
    ("export_gltf.py", ["{d}/good.blend", "--output", "{d}/a_file/s.glb"],
     "export_gltf.py: error: cannot write {d}/a_file/s.glb: {d}/a_file is a file, not a folder"),
    ("export_gltf.py", ["{d}/good.blend", "--output", "{d}/s.glb", "--mode", "pixel"],
     re.compile(r"export_gltf\.py: error: argument --mode: invalid choice: 'pixel' .+")),
    ("gltf_light_fits.py", ["--near", "2", "--far", "1"],
     "gltf_light_fits.py: error: --near and --far must be 0 < near < far, not 2, 1 "
     "(see --help)"),
]
GL_CASES = [
    ("gl_replay.py", ["{d}/noise.blend", "{d}/state.json", "--output", "{d}/g.png"],
     "gl_replay.py: error: {d}/noise.blend is not a .blend file (no BLENDER header)"),
    ("gl_replay.py", ["{d}/good.blend", "{d}/folder.blend", "--output", "{d}/g.png"],
     "gl_replay.py: error: {d}/folder.blend: file: path = '{d}/folder.blend' is a directory, "
     "not a lighting file"),
    ("gl_replay.py", ["{d}/good.blend", "{d}/nocam.json", "--output", "{d}/g.png"],
     "gl_replay.py: error: {d}/nocam.json has no camera: give --resolution and export from "
     "a scene with a camera"),
    ("gl_replay.py", ["{d}/good.blend", "{d}/state.json", "--output", "{d}/taken.png"],
     "gl_replay.py: error: cannot write {d}/taken.png: it is a directory"),
]


def _check(files, script, args, expected):
    d = str(files)
    line = one_line(run(script, *[a.format(d=d) for a in args]))
    if isinstance(expected, str):
        assert line == expected.format(d=d)
    else:
        pattern = expected.pattern.replace("{d}", re.escape(d))
        assert re.fullmatch(pattern, line), line
    for a in args:
        out = a.format(d=d)
        if out.endswith(("o.png", "s.json", "g.png", "s.glb")):
            assert not os.path.exists(out)  # nothing half-written


@pytest.mark.parametrize("script, args, expected", CASES,
                         ids=[f"{c[0]}:{i}" for i, c in enumerate(CASES)])
def test_bad_input_is_one_line(files, script, args, expected):
    _check(files, script, args, expected)


@needs.mark(GL_OK, needs.MESA, GL_WHY)  # in CI a missing Mesa fails
@pytest.mark.parametrize("script, args, expected", GL_CASES,
                         ids=[f"{c[0]}:{i}" for i, c in enumerate(GL_CASES)])
def test_gl_replay_bad_input_is_one_line(files, script, args, expected):
    _check(files, script, args, expected)


def test_an_unexpected_error_is_one_line_and_debug_shows_the_traceback(tmp_path):
    script = tmp_path / "boom.py"
    script.write_text(
        "import sys\n"
        f"sys.path.insert(0, {os.path.join(ROOT, 'scripts')!r})\n"
        "from harness import classic_loader\n"
        "def main():\n"
        "    classic_loader.ArgumentParser(prog='boom.py').parse_args(sys.argv[1:])\n"
        "    raise ValueError('the value 42 is wrong')\n"
        "classic_loader.run_main(main)\n")
    line = one_line(run(str(script)))
    assert line == "boom.py: error: ValueError: the value 42 is wrong (--debug shows where)"
    r = run(str(script), "--debug")
    assert r.returncode == 1 and "Traceback" in r.stderr and "in main" in r.stderr
    assert r.stderr.strip().splitlines()[-1] == "boom.py: error: ValueError: the value 42 is wrong"
