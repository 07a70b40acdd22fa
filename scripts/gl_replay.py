"""Replay an exported lighting state in real fixed-function OpenGL: "what will my GL program
show?" The scene's meshes are drawn with exactly the calls the C form writes (the same call
list, ``lighting.gl_export.lighting_calls`` / ``material_calls``), through Mesa's software
rasterizer (EGL surfaceless), and the framebuffer is saved.

    python scripts/gl_replay.py SCENE.blend STATE.json --output OUT.exr|OUT.png
        [--resolution W H]

Smooth (Gouraud) materials are drawn as Blender's own triangles; flat ones as each polygon's
fan around its last vertex, so that OpenGL's provoking vertex (the last of each triangle) is
the polygon's last vertex. An .exr holds the float framebuffer (clamped, as fixed-function
OpenGL clamps), a .png the same numbers in 8 bits, with no colour management.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gl_offscreen  # noqa: E402  (before anything imports OpenGL: it picks the platform)
import _classic_loader as classic_loader  # noqa: E402


def parse(argv):
    p = argparse.ArgumentParser(prog="gl_replay.py", description=__doc__.split("\n\n")[0])
    p.add_argument("scene", help="the .blend file whose meshes are drawn")
    p.add_argument("state", help="the exported lighting state (JSON)")
    p.add_argument("--output", required=True, help="OUT.exr (float) or OUT.png (8-bit)")
    p.add_argument("--resolution", nargs=2, type=int, metavar=("W", "H"),
                   help="default: the file's camera resolution")
    args = p.parse_args(argv)
    if os.path.splitext(args.output)[1].lower() not in (".exr", ".png"):
        p.error("--output must end in .exr or .png")
    return args


def fan_triangles(arrays):
    """Each polygon as triangles that all end at its last corner (corner indices)."""
    import numpy as np

    start, total = arrays.poly.loop_start, arrays.poly.loop_total
    tris, polys = [], []
    for k in range(3, int(total.max(initial=3)) + 1):
        sel = np.nonzero(total == k)[0]
        if len(sel) == 0:
            continue
        s = start[sel]
        last = s + k - 1
        for i in range(k - 2):
            tris.append(np.stack([s + i, s + i + 1, last], axis=1))
            polys.append(sel)
    if not tris:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    return np.concatenate(tris), np.concatenate(polys)


def scene_draws(scene, doc):
    """Per object: its model matrix (in the file's axes) and, per material, the triangles'
    positions and normals in object space."""
    import bpy
    import numpy as np

    from classic_shading.addon import gather, mesh_read
    from classic_shading.addon.lighting import gl_export
    from classic_shading.addon.lighting import mesh_geometry as mg

    C = gl_export.TO_GL if doc["axes"] == "gl" else np.eye(4)
    materials = {m["name"]: m for m in doc["materials"]}
    depsgraph = bpy.context.evaluated_depsgraph_get()
    draws = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type != "MESH" or not gather.renders(obj, bpy.context.view_layer):
            continue
        arrays = mesh_read.read_evaluated(obj, depsgraph)
        groups = []
        for slot_index, slot in enumerate(obj.material_slots):
            mat = slot.material
            if mat is None or mat.name not in materials:
                continue
            entry = materials[mat.name]
            normals = mg.corner_normals_by(arrays, mat.classic_shading.vertex_normals)
            if entry["shade_model"] == "FLAT":
                tri, tri_poly = fan_triangles(arrays)
            else:
                tri, tri_poly = arrays.tri_corners, arrays.tri_poly
            sel = arrays.poly_material[tri_poly] == slot_index if len(obj.material_slots) > 1 \
                else np.ones(len(tri), bool)
            corners = tri[sel].reshape(-1)
            positions = arrays.poly.positions[arrays.poly.corner_vert[corners]]
            groups.append((entry, positions, normals[corners]))
        if groups:
            draws.append((C @ arrays.matrix_world, groups))
    return draws


def replay(doc, draws, width, height, info=None):
    """The framebuffer (H, W, 4) float32, top row first, of ``draws`` lit by ``doc``;
    ``info`` (a dict) receives the GL implementation's strings."""
    import numpy as np

    from classic_shading.addon.lighting import gl_export

    if doc["camera"] is None:
        raise SystemExit("gl_replay.py: error: the lighting file has no camera to draw with")
    cam = doc["camera"]
    with gl_offscreen.Offscreen(width, height) as gl:
        if info is not None:
            info.update(gl.info())
        gl.run(gl_export.clamp_calls(True))
        gl.call("glMatrixMode", "GL_PROJECTION")
        gl.call("glLoadMatrixf", gl_export.column_major(cam["projection_matrix"]))
        gl.run(gl_export.lighting_calls(doc))
        if doc["frame"] == "eye":  # lights were placed under the identity; geometry needs V
            gl.call("glLoadMatrixf", gl_export.column_major(cam["view_matrix"]))
        for model, groups in draws:
            gl.call("glPushMatrix")
            gl.call("glMultMatrixf", gl_export.column_major(model))
            det = np.linalg.det(np.asarray(model)[:3, :3])
            gl.call("glFrontFace", "GL_CW" if det < 0 else "GL_CCW")
            for entry, positions, normals in groups:
                gl.run(gl_export.material_calls(entry))
                gl.draw_triangles(positions, normals)
            gl.call("glPopMatrix")
        return gl.read()


def write_image(path, image):
    import numpy as np

    if path.lower().endswith(".png"):
        import _png as png

        png.write_png(path, image)
        return
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGBA": np.ascontiguousarray(image, dtype=np.float32)}) as f:
        f.write(path)


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    import bpy

    for path in (args.scene, args.state):
        if not os.path.isfile(path):
            raise SystemExit(f"gl_replay.py: error: no such file: {path}")
    ok, why = gl_offscreen.available()
    if not ok:
        raise SystemExit(f"gl_replay.py: error: no OpenGL here: {why}")
    bpy.ops.wm.open_mainfile(filepath=os.path.abspath(args.scene), load_ui=False)
    classic_loader.ensure_registered()
    from classic_shading.addon import gl_io
    from classic_shading.addon.lighting.state import StateError

    try:
        doc = gl_io.read_file(args.state)
    except StateError as exc:
        raise SystemExit(f"gl_replay.py: error: {exc}") from None
    width, height = args.resolution or (doc["camera"] or {}).get("resolution", (None, None))
    if not width:
        raise SystemExit("gl_replay.py: error: give --resolution (the file has no camera)")
    info = {}
    image = replay(doc, scene_draws(bpy.context.scene, doc), int(width), int(height), info)
    write_image(os.path.abspath(args.output), image)
    print(f"gl_replay.py: wrote {args.output} ({info.get('GL_RENDERER')}, "
          f"{info.get('GL_VERSION')}, {info.get('platform')}, PyOpenGL {info.get('PyOpenGL')})")


if __name__ == "__main__":
    classic_loader.run_main(main)
