"""Export a scene's classic lighting as OpenGL fixed-function state.

    python scripts/export_gl.py SCENE.blend --output FILE
        [--form json|c|glsl|glsl-program|html] [--glsl 120|300es]
        [--frame eye|world] [--axes blender|gl] [--keep-strongest]
    blender -b SCENE.blend --python scripts/export_gl.py -- --output FILE [options]

The file is written whole or not at all (with each texture as OUTPUT-STEM.IMAGE.png beside
it, for the format's version 2); warnings (what was approximated or left out) go to stderr.
Exits non-zero with a one-line message naming the object and value on bad input.

``--form glsl-program`` writes the program form: STEM.vert and STEM.frag (GLSL 1.20, or
GLSL ES 3.00 with ``--glsl 300es``) and the state as STEM.json beside them (STEM: the output
less its .vert, .frag or .json); ``--form html`` one page, STEM.html, that draws the scene in
WebGL2 (docs/opengl.md).
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader


def parse(argv):
    p = classic_loader.ArgumentParser(prog="export_gl.py", description=__doc__.split("\n\n")[0])
    p.add_scene()
    p.add_argument("--output", required=True, help="the file to write")
    p.add_argument("--form", choices=("json", "c", "glsl", "glsl-program", "html"),
                   help="default: from the output's extension (.json, .c, .glsl, .vert, "
                        ".html), else json")
    p.add_argument("--glsl", choices=("120", "300es"),
                   help="glsl-program: GLSL 1.20 (the default) or GLSL ES 3.00 (WebGL2)")
    p.add_argument("--frame", choices=("eye", "world"), default="world")
    p.add_argument("--axes", choices=("blender", "gl"), default="blender")
    p.add_argument("--keep-strongest", action="store_true",
                   help="C form: keep the 8 strongest lights instead of refusing more")
    args = p.parse_args(argv)
    if args.form is None:
        ext = os.path.splitext(args.output)[1].lower()
        args.form = {".c": "c", ".glsl": "glsl", ".vert": "glsl-program",
                     ".frag": "glsl-program", ".html": "html"}.get(ext, "json")
    if args.glsl is not None and args.form != "glsl-program":
        p.error(f"--glsl is for --form glsl-program, not {args.form}"
                + (" (the page is always GLSL ES 3.00)" if args.form == "html" else ""))
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    output = classic_loader.check_output(args.output, "export_gl.py")  # before any work
    import bpy

    classic_loader.open_scene(args.scene, "export_gl.py")
    from classic_shading.addon.files import gl_program_io
    from classic_shading.addon.lighting.state import StateError

    try:
        doc = gl_program_io.export_file(bpy.context.scene, output,
                                form=args.form, frame=args.frame, axes=args.axes,
                                keep_strongest=args.keep_strongest, glsl=args.glsl)
    except (StateError, OSError) as exc:
        raise SystemExit(f"export_gl.py: error: nothing written: {exc}") from None
    for w in doc["warnings"]:
        print(f"export_gl.py: warning: {w}", file=sys.stderr)
    written = args.output
    if args.form in gl_program_io.FORMS:
        root = gl_program_io.root_of(args.output)
        written = root + ".html" if args.form == "html" else \
            f"{root}.vert, {root}.frag and {root}.json"
    print(f"export_gl.py: wrote {written} ({len(doc['lights'])} lights, "
          f"{len(doc['materials'])} materials)")


if __name__ == "__main__":
    classic_loader.run_main(main)
