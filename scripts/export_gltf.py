"""Export a scene's classic lighting as glTF: the lit colours as COLOR_0, the lights.

    python scripts/export_gltf.py SCENE.blend --output OUT.glb|OUT.gltf
        [--lighting STATE.json] [--mode gouraud|flat] [--colors opengl|linear]
    blender -b SCENE.blend --python scripts/export_gltf.py -- --output OUT.glb [options]

Blender's own glTF exporter writes the file (File > Export > glTF with Classic Lighting does
the same): every mesh with a classic material as it renders, its Gouraud or flat colours as
COLOR_0 (the OpenGL values by default; --colors linear for colour-managed engines), the
materials as KHR_materials_unlit and the lights as KHR_lights_punctual. What glTF cannot say
(the fits of attenuation and cone, texture environments, fog, alpha tests) is printed as
warnings. The file is written whole or not at all (a .gltf with its .bin and images beside
it); exits non-zero with a one-line message naming the object and value on bad input.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader


def parse(argv):
    p = classic_loader.ArgumentParser(prog="export_gltf.py",
                                      description=__doc__.split("\n\n")[0])
    p.add_scene()
    p.add_argument("--output", required=True, help="OUT.glb (one file) or OUT.gltf")
    p.add_argument("--lighting", metavar="STATE.json",
                   help="apply an OpenGL lighting file first (replacing the scene's lights)")
    p.add_argument("--mode", choices=("gouraud", "flat"),
                   help="light every classic material per vertex or per polygon (default: "
                        "each material's mode, per-pixel ones per vertex)")
    p.add_argument("--colors", choices=("opengl", "linear"), default="opengl",
                   help="opengl (default): COLOR_0 holds the framebuffer's values, for an "
                        "engine that shows vertex colours as they are; linear: sRGB-decoded, "
                        "for colour-managed engines")
    args = p.parse_args(argv)
    p.check_ending(args, (".glb", ".gltf"))
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    output = classic_loader.check_output(args.output, "export_gltf.py")  # before any work
    import bpy

    classic_loader.open_scene(args.scene, "export_gltf.py")
    scene = bpy.context.scene
    from classic_shading.addon.files import gltf_export
    from classic_shading.addon.lighting.state import StateError
    from classic_shading.addon.refresh import update

    try:
        if args.lighting:
            classic_loader.apply_lighting(scene, args.lighting, "export_gltf.py")
        if args.mode:  # as render.py does: the scene's own bake follows the mode
            classic_loader.set_modes(args.mode)
        notes = []
        update.update_materials(scene, warnings=notes)
        for note in notes:
            print(f"export_gltf.py: warning: {note}", file=sys.stderr)
        report = gltf_export.export_gltf(scene, output, mode=args.mode,
                                         linear=args.colors == "linear")
    except (StateError, OSError, RuntimeError) as exc:
        raise SystemExit(f"export_gltf.py: error: nothing written: {exc}") from None
    for w in report.warnings:
        print(f"export_gltf.py: warning: {w}", file=sys.stderr)
    print(f"export_gltf.py: wrote {args.output} ({len(report.objects)} objects, "
          f"{len(report.materials)} materials, {len(report.lights)} lights)")


if __name__ == "__main__":
    classic_loader.run_main(main)
