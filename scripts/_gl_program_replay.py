"""The replay through the program form (``gl_replay.py --shader``; a helper, not a command):
the scene's draws made by a GL program that uses the exported vertex and fragment shaders
instead of fixed-function lighting, in Mesa (EGL surfaceless, a float framebuffer that
clamps nothing: the shaders clamp as the state says).

What it does is what docs/opengl.md#the-program-form asks of a program: the attributes bound
(``classic_position`` at location 0), the matrices and ``classic_material`` set per draw, the
light switches per object, each material's texture bound to ``classic_texture`` with its
filter and wrap, ``glFrontFace(GL_CW)`` for a mirroring model matrix, blending
(``glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)``, depth writes off) for blended
materials drawn after the others, back to front (``gl_replay``'s order); and, for GLSL
1.20's flat mode, unshared vertices carrying the provoking vertex's normal, colour and
position (``provoking``). Import gl_offscreen before this module.
"""

import gl_offscreen

import numpy as np

ATTRIBUTES = (("classic_position", 3), ("classic_normal", 3), ("classic_texcoord", 2),
              ("classic_color", 4), ("classic_provoking_position", 3))


class ProgramBuildError(RuntimeError):
    """A shader failed to compile or link: the message carries the GL's log."""


def build(gl, vertex, fragment):
    """The linked GL program of two sources, attributes bound to locations 0..4."""
    GL = gl.GL
    prog = GL.glCreateProgram()
    for kind, source, what in ((GL.GL_VERTEX_SHADER, vertex, "vertex"),
                               (GL.GL_FRAGMENT_SHADER, fragment, "fragment")):
        shader = GL.glCreateShader(kind)
        GL.glShaderSource(shader, source)
        GL.glCompileShader(shader)
        if not GL.glGetShaderiv(shader, GL.GL_COMPILE_STATUS):
            log = GL.glGetShaderInfoLog(shader)
            raise ProgramBuildError(f"the {what} shader does not compile: "
                                    f"{log.decode(errors='replace') if log else ''}")
        GL.glAttachShader(prog, shader)
    for location, (name, _) in enumerate(ATTRIBUTES):
        GL.glBindAttribLocation(prog, location, name)
    GL.glLinkProgram(prog)
    if not GL.glGetProgramiv(prog, GL.GL_LINK_STATUS):
        log = GL.glGetProgramInfoLog(prog)
        raise ProgramBuildError(f"the program does not link: "
                                f"{log.decode(errors='replace') if log else ''}")
    return prog


def provoking(group):
    """GLSL 1.20's flat mode: every vertex of a triangle carries the last (provoking)
    vertex's normal and colour, and its position as ``classic_provoking_position``."""
    def last(a):
        if a is None:
            return None
        a = np.asarray(a).reshape(-1, 3, np.shape(a)[-1])
        return np.repeat(a[:, 2:3], 3, axis=1).reshape(-1, a.shape[-1])
    return {"classic_normal": last(group.normals), "classic_color": last(group.colors),
            "classic_provoking_position": last(group.positions)}


def _uniform(GL, prog, name):
    return GL.glGetUniformLocation(prog, name)


def _textures(GL, doc, textures):
    """Material name -> a GL texture of its image's codes (RGBA8, or RGB: alpha 1), its
    filter and wrap set."""
    out = {}
    for m in doc["materials"]:
        t = m.get("texture")
        if t is None:
            continue
        codes = np.ascontiguousarray(textures[t["image"]], dtype=np.uint8)  # bottom row first
        tex = int(GL.glGenTextures(1))
        GL.glBindTexture(GL.GL_TEXTURE_2D, tex)
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
        internal = GL.GL_RGB8 if t["format"] == "RGB" else GL.GL_RGBA8
        GL.glTexImage2D(GL.GL_TEXTURE_2D, 0, internal, codes.shape[1], codes.shape[0], 0,
                        GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, codes.tobytes())
        filt = getattr(GL, "GL_" + t["filter"])
        wrap = getattr(GL, "GL_" + t["wrap"])
        for pname, value in ((GL.GL_TEXTURE_MIN_FILTER, filt), (GL.GL_TEXTURE_MAG_FILTER, filt),
                             (GL.GL_TEXTURE_WRAP_S, wrap), (GL.GL_TEXTURE_WRAP_T, wrap)):
            GL.glTexParameteri(GL.GL_TEXTURE_2D, pname, value)
        out[m["name"]] = tex
    GL.glBindTexture(GL.GL_TEXTURE_2D, 0)
    return out


def replay(doc, program, draws, width, height, mode=None, info=None, textures=None):
    """The float framebuffer (H, W, 4), top row first, of ``draws`` (gl_replay's, made for
    ``mode``) drawn by ``program`` (a ``glsl_program.Program``) with the camera of ``doc``;
    ``mode``: "pixel", "gouraud", "flat" or None (each material's own). The blended
    triangles are drawn in ``draws.back_to_front`` order (``gl_replay.Draws``)."""
    from classic_shading.addon.files import draw_lists
    from classic_shading.addon.lighting import gl_export

    cam = doc["camera"]
    if cam is None:
        raise SystemExit("gl_replay.py: error: the lighting file has no camera to draw with "
                         "(export it from a scene with a camera)")
    textures = doc.get("_textures", {}) if textures is None else textures
    vertex, fragment = program.sources(None if mode is None else mode.upper())
    flat_120 = program.version == "120"
    with gl_offscreen.Offscreen(width, height, hdr=True) as gl:
        GL = gl.GL
        if info is not None:
            info.update(gl.info())
            info["GL_SHADING_LANGUAGE_VERSION"] = GL.glGetString(
                GL.GL_SHADING_LANGUAGE_VERSION).decode()
        prog = build(gl, vertex, fragment)
        GL.glUseProgram(prog)
        for name in ("view", "projection"):
            loc = _uniform(GL, prog, f"classic_{name}_matrix")
            if loc >= 0:
                GL.glUniformMatrix4fv(loc, 1, GL.GL_FALSE, np.float32(
                    gl_export.column_major(cam[f"{name}_matrix"])))
        tex = _textures(GL, doc, textures)
        loc = _uniform(GL, prog, "classic_texture")
        if loc >= 0:
            GL.glUniform1i(loc, 0)
        GL.glActiveTexture(GL.GL_TEXTURE0)
        index = {name: k for k, name in enumerate(program.materials)}

        def draw_groups(draw, groups):
            GL.glUniformMatrix4fv(_uniform(GL, prog, "classic_model_matrix"), 1, GL.GL_FALSE,
                                  np.float32(gl_export.column_major(draw.model)))
            det = np.linalg.det(np.asarray(draw.model)[:3, :3])
            GL.glFrontFace(GL.GL_CW if det < 0 else GL.GL_CCW)
            loc = _uniform(GL, prog, "classic_light_enabled")
            if loc >= 0:
                reach = gl_export.lights_reaching(doc, draw.name)
                GL.glUniform1iv(loc, len(program.lights),
                                np.int32([name in reach for name in program.lights]))
            for group in groups:
                entry = group.entry
                GL.glUniform1i(_uniform(GL, prog, "classic_material"), index[entry["name"]])
                GL.glBindTexture(GL.GL_TEXTURE_2D, tex.get(entry["name"], 0))
                if entry.get("blend") is None:
                    GL.glDisable(GL.GL_BLEND)
                    GL.glDepthMask(GL.GL_TRUE)
                else:
                    GL.glEnable(GL.GL_BLEND)
                    GL.glBlendFunc(GL.GL_SRC_ALPHA, GL.GL_ONE_MINUS_SRC_ALPHA)
                    GL.glDepthMask(GL.GL_FALSE)
                flat = flat_120 and draw_lists.is_flat(entry, mode)
                _draw(gl, prog, group, provoking(group) if flat else {})
            gl.run([])  # raises on any GL error

        for draw in draws:
            opaque = [g for g in draw.groups if g.entry.get("blend") is None]
            if opaque:
                draw_groups(draw, opaque)
        for draw, group in draws.back_to_front(cam["view_matrix"]):
            draw_groups(draw, [group])
        GL.glUseProgram(0)
        return gl.read()


def _draw(gl, prog, group, overrides):
    """glDrawArrays of a Group with client-side generic attribute arrays."""
    GL = gl.GL
    n = len(group.positions)
    if not n:
        return
    data = {"classic_position": group.positions, "classic_normal": group.normals,
            "classic_texcoord": group.uvs, "classic_color": group.colors}
    data.update({k: v for k, v in overrides.items() if v is not None})
    kept, enabled = [], []
    GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
    try:
        for location, (name, width) in enumerate(ATTRIBUTES):
            values = data.get(name)
            if values is None or GL.glGetAttribLocation(prog, name) < 0:
                continue
            a = gl_offscreen.client_array(values, width, n, name)
            kept.append(a)  # alive until glDrawArrays has read it
            GL.glEnableVertexAttribArray(location)
            enabled.append(location)
            GL.glVertexAttribPointer(location, width, GL.GL_FLOAT, GL.GL_FALSE, 0, a)
        GL.glDrawArrays(GL.GL_TRIANGLES, 0, n)
    finally:
        for location in enabled:
            GL.glDisableVertexAttribArray(location)
