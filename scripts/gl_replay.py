"""Replay an exported lighting state in real fixed-function OpenGL: "what will my GL program
show?" The scene's meshes are drawn with exactly the calls the C form writes (the same call
list, ``lighting.gl_export.lighting_calls`` / ``material_calls``), through Mesa's software
rasterizer (EGL surfaceless), and the framebuffer is saved.

    python scripts/gl_replay.py SCENE.blend STATE.json --output OUT.exr|OUT.png
        [--resolution W H] [--shader [--glsl 120|300es] [--mode pixel|gouraud|flat]]

Smooth (Gouraud) materials are drawn as Blender's own triangles; flat ones as each polygon's
fan around its last vertex, so that OpenGL's provoking vertex (the last of each triangle) is
the polygon's last vertex. An .exr holds the float framebuffer (clamped, as fixed-function
OpenGL clamps), a .png the same numbers in 8 bits, with no colour management.

A version-2 file adds, per draw call: its texture (the PNG beside the file, the material's UV
map as texture coordinates per corner, the filter, wrap, format and environment), its colour
material (the mesh's colour attribute as glColor per corner, GL_COLOR_MATERIAL), the fog, and
glEnable/glDisable(GL_LIGHTi) per object (the file's ``objects``) -- the C form's calls.

A version-3 file adds each material's alpha test and blending (the C form's calls again).
Draw order, what the format asks of a program: every group that is not blended first, in
object order, then the blended groups' triangles of the whole scene back to front (by the
eye-space depth of each triangle's centroid, farthest first), depth test on and depth
writes off while blending. That is exact wherever no two blended triangles overlap in a
different order at different pixels (interpenetrating or cyclically overlapping ones).

``--shader`` draws the same through the program form instead of fixed-function lighting: the
vertex and fragment shaders that ``export_gl.py --form glsl-program`` writes, made here from
the file's state (``lighting.document_state``) in GLSL 1.20 or, ``--glsl 300es``, GLSL ES
3.00, each material in its own mode or every one in ``--mode`` (per pixel too, which
fixed-function OpenGL has not); ``_gl_program_replay.py`` is that program. Its float
framebuffer clamps nothing: the shaders clamp as the state does.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gl_offscreen  # before anything imports OpenGL: it picks the platform

from harness import classic_loader


def parse(argv):
    p = classic_loader.ArgumentParser(prog="gl_replay.py", description=__doc__.split("\n\n")[0])
    p.add_argument("scene", help="the .blend file whose meshes are drawn")
    p.add_argument("state", help="the exported lighting state (JSON)")
    p.add_argument("--output", required=True, help="OUT.exr (float) or OUT.png (8-bit)")
    p.add_resolution(help="default: the file's camera resolution")
    p.add_argument("--shader", action="store_true",
                   help="draw through the program form (GLSL shaders), not fixed-function calls")
    p.add_argument("--glsl", choices=("120", "300es"),
                   help="with --shader: GLSL 1.20 (the default) or GLSL ES 3.00")
    p.add_argument("--mode", choices=("pixel", "gouraud", "flat"),
                   help="with --shader: every material in this mode (default: its own)")
    args = p.parse_args(argv)
    p.check_ending(args, (".exr", ".png"))
    p.check_resolution(args)
    for name in ("glsl", "mode"):
        if getattr(args, name) is not None and not args.shader:
            p.error(f"--{name} needs --shader (fixed-function OpenGL has no program)")
    return args


class Group:
    """One draw call: a material's triangles (3 rows each) with, per vertex, the position
    and normal (object space) and, where the material needs them, the texture coordinates
    (its UV map) and the colour (its colour attribute, linear RGBA)."""

    def __init__(self, entry, positions, normals, uvs=None, colors=None):
        self.entry, self.positions, self.normals = entry, positions, normals
        self.uvs, self.colors = uvs, colors


class ObjectDraw:
    """An object: its name (per-object lights), model matrix (the file's axes), groups."""

    def __init__(self, name, model, groups):
        self.name, self.model, self.groups = name, model, groups


class Draws(list):
    """The ObjectDraws of a scene (a list), with the order their blended triangles are drawn
    in (``back_to_front``), for the program form's replay to draw them the same way."""

    def back_to_front(self, view_matrix):
        return back_to_front(self, view_matrix)


def scene_draws(scene, doc, mode=None):
    """Per object (ObjectDraw): its model matrix (in the file's axes) and, per material, a
    Group of the triangles' positions and normals in object space (and texture coordinates
    and colours for a version-2 material that needs them): Blender's triangles, or fans
    ending at each polygon's last vertex where the material is flat (``mode``: "pixel",
    "gouraud" or "flat" for every material instead; ``addon/files/draw_lists.py``)."""
    from classic_shading.addon.files import draw_lists
    from classic_shading.addon.lighting.state import StateError

    try:
        meshes = draw_lists.mesh_draws(scene, doc)
    except StateError as exc:
        raise SystemExit(f"gl_replay.py: error: {exc}") from None
    draws = Draws()
    for mesh in meshes:
        groups = []
        for part in mesh.parts:
            rows = (part.fans if part.flat(mode) else part.triangles).reshape(-1)
            groups.append(Group(part.entry, part.positions[rows], part.normals[rows],
                                None if part.uvs is None else part.uvs[rows],
                                None if part.colors is None else part.colors[rows]))
        draws.append(ObjectDraw(mesh.name, mesh.model, groups))
    return draws


NV_FOG_DISTANCE = {"GL_FOG_DISTANCE_MODE_NV": 0x855A, "GL_EYE_RADIAL_NV": 0x855B,
                   "GL_EYE_PLANE_ABSOLUTE_NV": 0x855C}  # NV_fog_distance's enums


def _resolve(gl, calls, names):
    """The calls with the C form's symbolic arguments (texture objects, texel arrays, the
    NV_fog_distance enums PyOpenGL may lack) replaced by their values."""
    out = []
    for name, args in calls:
        values = []
        for a in args:
            if isinstance(a, str) and a in names:
                a = names[a]
            elif isinstance(a, str) and a in NV_FOG_DISTANCE and not hasattr(gl.GL, a):
                a = NV_FOG_DISTANCE[a]
            values.append(a)
        out.append((name, tuple(values)))
    return out


def _upload_textures(gl, doc, textures):
    """One GL texture object per textured material (the C form's), its codes uploaded;
    returns the symbolic names -> values for ``_resolve``."""
    from classic_shading.addon.lighting import gl_export

    index = gl_export.textured_materials(doc)
    if not index:
        return {}
    ids = [int(x) for x in __import__("numpy").atleast_1d(gl.GL.glGenTextures(len(index)))]
    names = {gl_export.TEXTURE_ID.format(i): ids[i] for i in range(len(index))}
    sizes = {}
    for m in doc["materials"]:
        if m["name"] in index:
            path = m["texture"]["image"]
            if path not in textures:
                raise SystemExit(f"gl_replay.py: error: {m['name']}: its texture {path!r} "
                                 "was not read")
            codes = textures[path]
            sizes[path] = (codes.shape[1], codes.shape[0])
            names[gl_export.TEXELS.format(index[m["name"]])] = codes.tobytes()
    gl.run(_resolve(gl, gl_export.texture_upload_calls(doc, sizes), names))
    return names


def draw_group(gl, group):
    """glDrawArrays of a Group with client arrays: vertices, normals, and texture
    coordinates and colours where it has them (the last vertex of each triangle provokes)."""

    GL = gl.GL
    arrays = [(GL.GL_VERTEX_ARRAY, group.positions, 3), (GL.GL_NORMAL_ARRAY, group.normals, 3),
              (GL.GL_TEXTURE_COORD_ARRAY, group.uvs, 2), (GL.GL_COLOR_ARRAY, group.colors, 4)]
    n = len(group.positions)
    if not n:
        return
    kept = []
    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
    try:
        for kind, data, width in arrays:
            if data is None:
                continue
            a = gl_offscreen.client_array(data, width, n)
            kept.append(a)  # alive until glDrawArrays has read it
            GL.glEnableClientState(kind)
            if kind == GL.GL_VERTEX_ARRAY:
                GL.glVertexPointer(3, GL.GL_FLOAT, 0, a)
            elif kind == GL.GL_NORMAL_ARRAY:
                GL.glNormalPointer(GL.GL_FLOAT, 0, a)
            elif kind == GL.GL_TEXTURE_COORD_ARRAY:
                GL.glTexCoordPointer(2, GL.GL_FLOAT, 0, a)
            else:
                GL.glColorPointer(4, GL.GL_FLOAT, 0, a)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, n)
    finally:
        for kind, _, _ in arrays:
            GL.glDisableClientState(kind)
    gl.run([])  # raises on any GL error


def replay(doc, draws, width, height, info=None, textures=None):
    """The framebuffer (H, W, 4) float32, top row first, of ``draws`` lit by ``doc``;
    ``info`` (a dict) receives the GL implementation's strings. ``textures``: image path ->
    codes (default: what gl_io.read_file read beside the file, ``doc["_textures"]``)."""
    import numpy as np

    from classic_shading.addon.lighting import gl_export

    version = gl_export.document_version(doc)
    v2, v3 = version >= gl_export.VERSION_2, version == gl_export.VERSION_3
    textures = doc.get("_textures", {}) if textures is None else textures
    index = gl_export.textured_materials(doc)

    if doc["camera"] is None:
        raise SystemExit("gl_replay.py: error: the lighting file has no camera to draw with "
                         "(export it from a scene with a camera)")
    cam = doc["camera"]
    with gl_offscreen.Offscreen(width, height) as gl:
        if info is not None:
            info.update(gl.info())
        gl.run(gl_export.clamp_calls(True))
        gl.call("glMatrixMode", "GL_PROJECTION")
        gl.call("glLoadMatrixf", gl_export.column_major(cam["projection_matrix"]))
        gl.run(gl_export.lighting_calls(doc))
        names = {}
        if v2:
            gl.run(_resolve(gl, gl_export.fog_calls(doc), names))
            names = _upload_textures(gl, doc, textures)
        if doc["frame"] == "eye":  # lights were placed under the identity; geometry needs V
            gl.call("glLoadMatrixf", gl_export.column_major(cam["view_matrix"]))

        def draw_groups(draw, groups):
            gl.call("glPushMatrix")
            gl.call("glMultMatrixf", gl_export.column_major(draw.model))
            det = np.linalg.det(np.asarray(draw.model)[:3, :3])
            gl.call("glFrontFace", "GL_CW" if det < 0 else "GL_CCW")
            if v2:
                gl.run(gl_export.object_light_calls(doc, draw.name))
            for group in groups:
                calls = gl_export.material_calls(group.entry)
                if v2:
                    before, after = gl_export.draw_state_calls(
                        group.entry, index.get(group.entry["name"]), alpha=v3)
                    calls = _resolve(gl, before + calls + after, names)
                gl.run(calls)
                if v2:
                    draw_group(gl, group)
                else:
                    gl.draw_triangles(group.positions, group.normals)
            gl.call("glPopMatrix")

        for draw in draws:
            opaque = [g for g in draw.groups if g.entry.get("blend") is None]
            if opaque:
                draw_groups(draw, opaque)
        for draw, group in back_to_front(draws, cam["view_matrix"]):
            draw_groups(draw, [group])
        return gl.read()


def back_to_front(draws, view_matrix):
    """The blended groups' triangles of every draw, farthest first (the eye-space depth of
    each triangle's centroid), as (draw, Group) runs of consecutive triangles of one group."""
    import numpy as np

    V = np.asarray(view_matrix, np.float64)
    found = []  # (depth, run key, draw, group, triangle)
    for d, draw in enumerate(draws):
        MV = V @ np.asarray(draw.model, np.float64)
        for g, group in enumerate(draw.groups):
            if group.entry.get("blend") is None or not len(group.positions):
                continue
            centroids = np.asarray(group.positions, np.float64).reshape(-1, 3, 3).mean(axis=1)
            depth = -(centroids @ MV[2, :3] + MV[2, 3])  # eye space looks down -z
            found += [(z, (d, g), draw, group, k) for k, z in enumerate(depth)]
    found.sort(key=lambda item: -item[0])
    runs = []
    for _, key, draw, group, k in found:
        if runs and runs[-1][0] == key:
            runs[-1][3].append(k)
        else:
            runs.append((key, draw, group, [k]))
    return [(draw, _triangles_of(group, ks)) for _, draw, group, ks in runs]


def _triangles_of(group, triangles):
    """A Group of ``group``'s triangles ``triangles`` only (their three rows each)."""
    import numpy as np

    rows = (3 * np.asarray(triangles)[:, None] + np.arange(3)).reshape(-1)

    def pick(a):
        return None if a is None else np.asarray(a)[rows]
    return Group(group.entry, pick(group.positions), pick(group.normals), pick(group.uvs),
                 pick(group.colors))


def write_image(path, image):
    """Write the framebuffer whole or not at all (a temporary file beside it, renamed)."""
    import numpy as np

    if path.lower().endswith(".png"):
        from harness import png

        png.write_png(path, image)
        return
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with classic_loader.atomic_output(path) as partial:
        with OpenEXR.File(header, {"RGBA": np.ascontiguousarray(image, dtype=np.float32)}) as f:
            f.write(partial)


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    output = classic_loader.check_output(args.output, "gl_replay.py")  # before any work
    import bpy

    ok, why = gl_offscreen.available()
    if not ok:
        raise SystemExit(f"gl_replay.py: error: no OpenGL here: {why}")
    classic_loader.load()
    from classic_shading.addon.files import gl_io
    from classic_shading.addon.lighting.state import StateError

    try:
        doc = gl_io.read_file(args.state)  # checked before the scene is opened
    except StateError as exc:
        raise SystemExit(f"gl_replay.py: error: {args.state}: {exc}") from None
    classic_loader.open_scene(args.scene, "gl_replay.py")
    width, height = args.resolution or (doc["camera"] or {}).get("resolution", (None, None))
    if not width:
        raise SystemExit(f"gl_replay.py: error: {args.state} has no camera: give --resolution "
                         "and export from a scene with a camera")
    info = {}
    if args.shader:
        image = shader_replay(doc, args, int(width), int(height), info)
    else:
        image = replay(doc, scene_draws(bpy.context.scene, doc), int(width), int(height), info)
    write_image(output, image)
    how = f", GLSL {args.glsl or '120'} program" if args.shader else ""
    print(f"gl_replay.py: wrote {args.output} ({info.get('GL_RENDERER')}, "
          f"{info.get('GL_VERSION')}, {info.get('platform')}, PyOpenGL {info.get('PyOpenGL')}"
          f"{how})")


def shader_replay(doc, args, width, height, info):
    """The framebuffer of the scene drawn by the program form of ``doc``'s state."""
    import bpy

    import _gl_program_replay as gl_program_replay
    from classic_shading.addon.lighting import document_state, glsl_program
    from classic_shading.addon.lighting.state import StateError

    try:
        program = glsl_program.program(document_state.state_of(doc), args.glsl or "120",
                                       lights=[e["name"] for e in doc["lights"]])
    except StateError as exc:
        raise SystemExit(f"gl_replay.py: error: {args.state}: {exc}") from None
    draws = scene_draws(bpy.context.scene, doc, args.mode)
    return gl_program_replay.replay(doc, program, draws, width, height, args.mode, info)


if __name__ == "__main__":
    classic_loader.run_main(main)
