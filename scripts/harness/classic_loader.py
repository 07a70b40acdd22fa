"""Load this checkout as the package ``classic_shading``, whatever its folder is called.

The repository root is the extension root (``blender_manifest.toml`` + ``__init__.py``), and
its name may hold a dash; scripts and tests import it under the fixed name instead.

Also what every script shares on bad input: a .blend that is missing, a directory, not a
.blend or damaged, a scene without a camera, an output that cannot be written, an unknown
option value -- each stops the script with one line naming it (``run_main``), never a
traceback unless ``--debug``.
"""

import argparse
import contextlib
import importlib.util
import os
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
NAME = "classic_shading"


def load():
    """The extension package (imported once), registered with Blender if it is not yet."""
    module = sys.modules.get(NAME)
    if module is None:
        spec = importlib.util.spec_from_file_location(
            NAME, os.path.join(ROOT, "__init__.py"), submodule_search_locations=[ROOT])
        module = importlib.util.module_from_spec(spec)
        sys.modules[NAME] = module
        spec.loader.exec_module(module)
    return module


def ensure_registered():
    """Register the extension unless Blender already has it (installed and enabled)."""
    import bpy

    module = load()
    if not hasattr(bpy.types.Scene, "classic_shading"):
        module.register()
    return module


def open_scene(path, prog):
    """Open ``path`` (``python X.py SCENE.blend``), or keep the file Blender was started with
    (``blender -b SCENE.blend --python X.py``); then register the extension. A missing,
    unreadable, corrupt or non-.blend file (or a directory) stops with one line naming it."""
    import bpy

    if path:
        path = check_blend(path, prog)
        try:
            bpy.ops.wm.open_mainfile(filepath=path, load_ui=False)
        except RuntimeError as exc:  # Blender's own reason, which names the file
            raise SystemExit(f"{prog}: error: {blender_message(exc)}") from None
    elif not bpy.data.filepath:
        raise SystemExit(f"{prog}: error: give SCENE.blend (or run under blender -b FILE)")
    return ensure_registered()


def open_camera_scene(path, prog):
    """``open_scene``, then its scene, which must have a camera (``require_camera``): what a
    script that renders or measures a view starts with."""
    import bpy

    open_scene(path, prog)
    scene = bpy.context.scene
    require_camera(scene, prog)
    return scene


BLEND_MAGIC = (b"BLENDER", b"\x1f\x8b", b"\x28\xb5\x2f\xfd")  # plain, gzip, zstd


def check_blend(path, prog):
    """The absolute path of a file that at least starts like a .blend file (SystemExit with
    one line naming it otherwise): Blender's reader then only meets truncated or damaged
    ones, whose reason ``open_scene`` passes on."""
    if not os.path.exists(path):
        raise SystemExit(f"{prog}: error: no such file: {path}")
    if os.path.isdir(path):
        raise SystemExit(f"{prog}: error: {path} is a directory, not a .blend file")
    try:
        with open(path, "rb") as f:
            head = f.read(7)
    except OSError as exc:
        raise SystemExit(f"{prog}: error: cannot read {path}: {exc.strerror}") from None
    if not head.startswith(BLEND_MAGIC):
        raise SystemExit(f"{prog}: error: {path} is not a .blend file (no BLENDER header)")
    return os.path.abspath(path)


def require_camera(scene, prog):
    """Stop with one line when ``scene`` has no camera to render or export with."""
    import bpy

    if scene.camera is None:
        where = os.path.basename(bpy.data.filepath) or "the file"
        raise SystemExit(f"{prog}: error: scene {scene.name!r} of {where} has no camera "
                         "(add one, or pick it in Scene > Camera)")


def blender_message(exc):
    """The first line of a bpy error, without Blender's "Error: " prefix."""
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    return text[len("Error: "):] if text.startswith("Error: ") else text


def _probe_folder(folder, shown, prog):
    """Create ``folder`` if needed and prove it writable with a temporary file."""
    probe = folder
    while not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if not os.path.isdir(probe):
        raise SystemExit(f"{prog}: error: cannot write {shown}: {probe} is a file, not a folder")
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=".classic_shading_probe_", dir=folder)
        os.close(fd)
        os.remove(tmp)
    except OSError as exc:
        raise SystemExit(f"{prog}: error: cannot write {shown}: "
                         f"{exc.strerror or exc} ({exc.filename or folder})") from None


def check_output(path, prog):
    """The absolute path of an output file whose folder exists (or is made) and takes a new
    file; one line naming it otherwise. Checked before any work, so nothing runs for naught."""
    out = os.path.abspath(path)
    if os.path.isdir(out):
        raise SystemExit(f"{prog}: error: cannot write {path}: it is a directory")
    _probe_folder(os.path.dirname(out), path, prog)
    return out


def check_output_folder(path, prog):
    """The absolute path of an output folder that exists (or is made) and takes new files."""
    out = os.path.abspath(path)
    _probe_folder(out, path, prog)
    return out


@contextlib.contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path`` (same extension); renamed onto ``path`` when the
    block succeeds, removed when it fails: a file is written whole or not at all."""
    folder, name = os.path.split(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".classic_shading_", suffix=os.path.splitext(name)[1],
                               dir=folder)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def apply_lighting(scene, path, prog):
    """``--lighting STATE.json``: the OpenGL lighting file applied to ``scene`` (replacing its
    lights), each warning printed; one line naming the file on a bad one."""
    from classic_shading.addon.files import gl_io
    from classic_shading.addon.lighting.state import StateError

    try:
        warnings = gl_io.import_file(scene, os.path.abspath(path), replace_lights=True)
    except StateError as exc:
        raise SystemExit(f"{prog}: error: {path}: {exc}") from None
    for w in warnings:
        print(f"{prog}: warning: {w}", file=sys.stderr)


def set_modes(mode):
    """``--mode``: every local classic material drawn in ``mode`` (pixel, flat, gouraud)."""
    import bpy

    for mat in bpy.data.materials:
        if mat.classic_shading.use and mat.library is None:
            mat.classic_shading.mode = mode.upper()  # pixel -> PIXEL


class ArgumentParser(argparse.ArgumentParser):
    """argparse with errors as one line (no usage block) and a ``--debug`` switch."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.add_argument("--debug", action="store_true",
                          help="on an unexpected error, show the Python traceback")

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")

    def add_scene(self):
        """The optional SCENE.blend (``open_scene``: omitted under ``blender -b FILE``)."""
        self.add_argument("scene", nargs="?", help="the .blend file (omit under blender -b FILE)")

    def add_resolution(self, **kwargs):
        """``--resolution W H``; ``check_resolution`` refuses a size under one pixel."""
        self.add_argument("--resolution", nargs=2, type=int, metavar=("W", "H"), **kwargs)

    def check_resolution(self, args):
        if args.resolution and min(args.resolution) < 1:
            self.error(f"--resolution must be positive, not {args.resolution}")

    def check_ending(self, args, endings):
        """Refuse an ``--output`` whose extension is none of ``endings`` (lower case)."""
        ext = os.path.splitext(args.output)[1]
        if ext.lower() not in endings:
            self.error(f"--output must end in {' or '.join(endings)}, not {ext or 'nothing'!r}")


@contextlib.contextmanager
def quiet_stdout():
    """Blender's render progress lines (C stdio, file descriptor 1) go to /dev/null meanwhile."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


def exit_now(code=0):
    """Leave the process without Python's teardown, keeping the exit code.

    bpy 4.2 crashes (SIGSEGV) during interpreter shutdown once a Python update callback has
    been registered on an RNA property, even after unregistering it; bpy 5.x does not. The
    work is done and flushed by then, so the teardown is skipped instead."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def run_main(main):
    """Run a script's ``main`` and exit with its status, skipping bpy's teardown. Every error
    is one line on stderr; the traceback of an unexpected one only with ``--debug``."""
    prog = os.path.basename(main.__globals__.get("__file__") or sys.argv[0])
    try:
        main()
        code = 0
    except SystemExit as exc:
        if isinstance(exc.code, str):
            print(exc.code, file=sys.stderr)
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        code = 130
    except BaseException as exc:
        debug = "--debug" in script_args()
        if debug:
            import traceback

            traceback.print_exc()
        print(f"{prog}: error: {type(exc).__name__}: {blender_message(exc)}"
              + ("" if debug else " (--debug shows where)"), file=sys.stderr)
        code = 1
    exit_now(code)


def script_args(argv=None):
    """The script's own arguments, under ``blender ... --python X.py -- args`` or
    ``python X.py``."""
    argv = sys.argv if argv is None else argv
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if os.path.basename(sys.executable).startswith("blender") or "--python" in argv:
        return []
    return argv[1:]
