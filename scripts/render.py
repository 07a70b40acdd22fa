"""Render a scene's classic materials headless.

    python scripts/render.py SCENE.blend --output OUT.exr [options]
    blender -b SCENE.blend --python scripts/render.py -- --output OUT.exr [options]

The classic trees are brought up to date for the file's lights first (what the extension
does by itself in the interface). An .exr output is scene-linear float; a .png is 8-bit,
with the OpenGL look (round(255 x value), as a GL framebuffer holds it) unless ``--look
blender``. Exits non-zero with a one-line message naming the file, object or value on any
error; the output is written whole or not at all.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader

MODES = ("pixel", "flat", "gouraud")


def parse(argv):
    p = classic_loader.ArgumentParser(prog="render.py", description=__doc__.split("\n\n")[0])
    p.add_scene()
    p.add_argument("--mode", choices=MODES, help="override every classic material's mode")
    p.add_argument("--engine", choices=("cycles", "eevee"), default="cycles")
    p.add_resolution()
    p.add_argument("--samples", type=int, default=1, help="samples per pixel (default 1)")
    p.add_argument("--output", required=True, help="OUT.exr (float) or OUT.png (8-bit)")
    p.add_argument("--look", choices=("opengl", "blender", "file"), default="opengl",
                   help="opengl (default): 8-bit images as an OpenGL framebuffer holds them "
                        "(the OpenGL Look); blender: Blender's view transform, the one the "
                        "look replaced (AgX in a new file); file: the file's setting as saved")
    p.add_argument("--lighting", metavar="STATE.json",
                   help="apply an OpenGL lighting file first (replacing the scene's lights)")
    p.add_argument("--convert", action="store_true",
                   help="convert the scene's lights, world and materials to classic first "
                        "(Convert Scene to Classic with its defaults; each value approximated "
                        "or left out is printed as a warning)")
    args = p.parse_args(argv)
    p.check_ending(args, (".exr", ".png"))
    if args.samples < 1:
        p.error(f"--samples must be at least 1, not {args.samples}")
    p.check_resolution(args)
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    output = classic_loader.check_output(args.output, "render.py")  # before any work
    import bpy

    scene = classic_loader.open_camera_scene(args.scene, "render.py")
    from classic_shading.addon.lighting.state import StateError
    from classic_shading.addon.refresh import update
    from harness import render_setup

    saved_look = scene.classic_shading.opengl_look
    try:
        if args.lighting:
            classic_loader.apply_lighting(scene, args.lighting, "render.py")
        if args.convert:
            from classic_shading.addon.interface import convert

            notes = []
            convert.convert_scene(scene, bpy.context.view_layer, notes)
            for note in notes:
                print(f"render.py: warning: {note}", file=sys.stderr)
        if args.mode:
            classic_loader.set_modes(args.mode)
        notes = []
        done = update.update_materials(scene, warnings=notes)
        for note in notes:  # an object refused alone: the others render classic
            print(f"render.py: warning: {note}", file=sys.stderr)
    except StateError as exc:
        raise SystemExit(f"render.py: error: {exc}") from None
    if not done:
        print("render.py: warning: no classic materials in this scene", file=sys.stderr)
    # switching the look off restores exactly the view settings it replaced
    scene.classic_shading.opengl_look = {"opengl": True, "blender": False,
                                         "file": saved_look}[args.look]
    render_setup.configure(scene, args.engine, args.resolution, args.samples,
                           exr=output.lower().endswith(".exr"))
    with classic_loader.atomic_output(output) as partial:
        render_setup.render_to(scene, partial)
        if not os.path.isfile(partial) or os.path.getsize(partial) == 0:
            raise SystemExit(f"render.py: error: Blender wrote no image for {args.output}")
    print(f"render.py: wrote {output}")


if __name__ == "__main__":
    classic_loader.run_main(main)
