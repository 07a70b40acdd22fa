"""Load this checkout as the package ``classic_shading``, whatever its folder is called.

The repository root is the extension root (``blender_manifest.toml`` + ``__init__.py``), and
its name may hold a dash; scripts and tests import it under the fixed name instead.
"""

import contextlib
import importlib.util
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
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
    (``blender -b SCENE.blend --python X.py``); then register the extension."""
    import bpy

    if path:
        if not os.path.isfile(path):
            raise SystemExit(f"{prog}: error: no such file: {path}")
        bpy.ops.wm.open_mainfile(filepath=os.path.abspath(path), load_ui=False)
    elif not bpy.data.filepath:
        raise SystemExit(f"{prog}: error: give SCENE.blend (or run under blender -b FILE)")
    return ensure_registered()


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
    """Run a script's ``main`` and exit with its status, skipping bpy's teardown."""
    try:
        main()
        code = 0
    except SystemExit as exc:
        if exc.code not in (None, 0):
            print(exc.code if isinstance(exc.code, str) else "", file=sys.stderr)
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except BaseException:
        import traceback

        traceback.print_exc()
        code = 1
    exit_now(code)


def script_args(argv=None):
    """The script's own arguments, under ``blender ... --python X.py -- args`` or ``python X.py``."""
    argv = sys.argv if argv is None else argv
    if "--" in argv:
        return argv[argv.index("--") + 1:]
    if os.path.basename(sys.executable).startswith("blender") or "--python" in argv:
        return []
    return argv[1:]
