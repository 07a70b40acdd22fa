"""The three forms of an exported lighting state: JSON (the reference), C and GLSL.

The C form prints the calls of ``gl_export.lighting_calls`` and ``material_calls`` one for
one: a GL program that calls ``classic_shading_lighting()`` and then, per object,
``classic_shading_material(...)`` makes exactly the calls ``scripts/gl_replay.py`` makes.
The GLSL form declares the same numbers as constants, with a fixed-function emulation;
the program form (``glsl_program``: shaders that run) is written by ``gl_program_io``.
"""

from __future__ import annotations

import json
import re

from . import gl_export


def to_json(doc) -> str:
    """Indented JSON with every list of numbers (a colour, a matrix row) on one line."""
    return _json(doc, 0) + "\n"


def _json(value, depth) -> str:
    pad, inner = "  " * depth, "  " * (depth + 1)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{inner}{json.dumps(k)}: {_json(v, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list):
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value):
            return json.dumps(value, allow_nan=False)
        if not value:
            return "[]"
        items = [f"{inner}{_json(v, depth + 1)}" for v in value]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(value, allow_nan=False)


def _c_float(x) -> str:
    return repr(float(x)) + "f"  # finite (checked): repr has a "." or an exponent


def _c_args(args) -> str:
    out = []
    for a in args:
        if isinstance(a, str):
            out.append(a)
        elif isinstance(a, tuple):
            out.append("(const GLfloat[]){" + ", ".join(_c_float(x) for x in a) + "}")
        elif isinstance(a, float):
            out.append(_c_float(a))
        else:
            out.append(str(int(a)))
    return ", ".join(out)


def c_identifier(name: str, taken: set) -> str:
    base = re.sub(r"[^0-9A-Za-z_]", "_", name) or "material"
    if base[0].isdigit():
        base = "_" + base
    ident, i = base, 1
    while ident in taken:
        i += 1
        ident = f"{base}_{i}"
    taken.add(ident)
    return ident


def _c_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_texels(name, codes) -> list:
    """A C array of a texture's RGBA codes, bottom row first (glTexImage2D's order)."""
    flat = [str(int(x)) for x in codes.reshape(-1)]
    lines = [f"static const unsigned char {name}[{len(flat)}] = {{"]
    for i in range(0, len(flat), 32):
        lines.append("    " + ", ".join(flat[i:i + 32]) + ",")
    lines.append("};")
    return lines


def to_c(doc, keep_strongest=False, textures=None) -> str:
    """A compilable C file of fixed-function calls (GL 1.x, with glClampColor from 3.0).
    ``textures``: image path -> (h, w, 4) uint8 codes, bottom row first, for a document
    with textures (the C form carries them, so it needs no image loader)."""
    if len(doc["lights"]) > gl_export.MAX_GL_LIGHTS:
        if not keep_strongest:
            raise gl_export.ExportError(
                "export", "lights", len(doc["lights"]),
                "is more than OpenGL's 8 lights: the C form needs at most 8 (keep the 8 "
                "strongest, or export JSON)")
        doc = gl_export.strongest(doc)
    version = gl_export.document_version(doc)
    v2, v3 = version >= gl_export.VERSION_2, version == gl_export.VERSION_3
    tex_index = gl_export.textured_materials(doc)
    textured = [m for m in doc["materials"] if m["name"] in tex_index]
    for m in textured:
        if textures is None or m["texture"]["image"] not in textures:
            raise gl_export.ExportError(m["name"], "texture.image", m["texture"]["image"],
                                        "has no texels to write into the C form")
    lines = _c_header(doc, v3) + _c_data(doc, textured, tex_index, textures)
    lines += _c_lighting(doc, v2, textured, textures) + _C_FRONT_FACE
    lines += _c_materials(doc, v2, v3, tex_index) + _c_objects(doc)
    return "\n".join(lines) + "\n"


def _c_header(doc, v3) -> list:
    """The file's opening comment (how to call it) and its includes."""
    lines = [
        "/* OpenGL fixed-function lighting state, written by Classic Shading.",
        f" * {doc['generator']}; frame: {doc['frame']}; axes: {doc['axes']}.",
        " *",
        " * Call classic_shading_lighting() once per frame with the projection set; it leaves",
        " * GL_MODELVIEW holding the view matrix (world frame) or the identity (eye frame).",
        " * Then, for each object: push the matrix, glMultMatrixf(model), call",
        " * classic_shading_front_face(model) (a mirroring model matrix turns front faces",
        " * clockwise), classic_shading_material(\"name\"), draw (normals as given; GL_NORMALIZE",
        " * is on), pop.",
        " * Each object: classic_shading_object(\"name\") first switches on the lights that reach",
        " * it (light linking). Colour-material materials take glColor per vertex (linear",
        " * values), textured ones the texture coordinates of their UV map.",
    ]
    if v3:
        lines += [
            " * Alpha (version 3): classic_shading_material() sets each material's alpha test",
            " * and blending. Draw every material that is not blended first, then the blended",
            " * ones' triangles back to front (farthest first), with the depth test on:",
            " * their material call turns depth writes off (glDepthMask) and back on after.",
        ]
    lines += [f" * warning: {w}".replace("*/", "* /") for w in doc["warnings"]]
    return lines + [
        " */",
        "#define GL_GLEXT_PROTOTYPES 1",
        "#include <GL/gl.h>",
        "#include <GL/glext.h>",
        "#include <string.h>",
        "",
    ]


def _c_data(doc, textured, tex_index, textures) -> list:
    """The camera's matrices and resolution, and the textures' texels, as C arrays."""
    lines = []
    if doc["camera"] is not None:
        cam = doc["camera"]
        for key in ("view_matrix", "projection_matrix"):
            values = ", ".join(_c_float(x) for x in gl_export.column_major(cam[key]))
            lines.append(f"/* {key.replace('_', ' ')}, column-major for glLoadMatrixf */")
            lines.append(f"const GLfloat classic_shading_{key}[16] = {{{values}}};")
        lines.append(f"const int classic_shading_resolution[2] = "
                     f"{{{cam['resolution'][0]}, {cam['resolution'][1]}}};")
        lines.append("")
    for m in textured:
        i = tex_index[m["name"]]
        lines.append(f"/* texture {i}: {m['texture']['image']} */".replace("*/ */", "* / */"))
        lines += _c_texels(gl_export.TEXELS.format(i), textures[m["texture"]["image"]])
    if textured:
        lines.append(f"static GLuint classic_shading_textures[{len(textured)}];")
        lines.append("")
    return lines


def _c_lighting(doc, v2, textured, textures) -> list:
    """classic_shading_lighting(): clamping, the lights and light model, fog, and the
    textures' upload once per context."""
    lines = ["void classic_shading_lighting(void)\n{"]
    calls = list(gl_export.clamp_calls(True)) + list(gl_export.lighting_calls(doc))
    if v2:
        calls += list(gl_export.fog_calls(doc))
    lines += [f"    {name}({_c_args(args)});" for name, args in calls]
    if textured:
        sizes = {m["texture"]["image"]: textures[m["texture"]["image"]].shape[1::-1]
                 for m in textured}
        lines.append("    if (!classic_shading_textures[0]) {  /* once per context */")
        lines.append(f"        glGenTextures({len(textured)}, classic_shading_textures);")
        for name, args in gl_export.texture_upload_calls(doc, sizes):
            lines.append(f"        {name}({_c_args(args)});")
        lines.append("    }")
    lines.append("}\n")
    return lines


# a mirroring model matrix (negative determinant) turns the front faces clockwise
_C_FRONT_FACE = [
    "void classic_shading_front_face(const GLfloat model[16])",
    "{",
    "    float det = model[0] * (model[5] * model[10] - model[9] * model[6])",
    "              - model[4] * (model[1] * model[10] - model[9] * model[2])",
    "              + model[8] * (model[1] * model[6] - model[5] * model[2]);",
    "    glFrontFace(det < 0.0f ? GL_CW : GL_CCW);",
    "}",
    "",
]


def _c_materials(doc, v2, v3, tex_index) -> list:
    """A function per material, and classic_shading_material(name) choosing one."""
    lines, taken, idents = [], set(), []
    for entry in doc["materials"]:
        ident = c_identifier(entry["name"], taken)
        idents.append((entry["name"], ident))
        lines.append(f"/* material {entry['name']} */".replace("*/ */", "* / */"))
        lines.append(f"void classic_shading_material_{ident}(void)\n{{")
        calls = gl_export.material_calls(entry)
        if v2:
            before, after = gl_export.draw_state_calls(entry, tex_index.get(entry["name"]),
                                                       alpha=v3)
            calls = before + calls + after
        for name, args in calls:
            lines.append(f"    {name}({_c_args(args)});")
        lines.append("}\n")
    lines.append("/* Select a material by its Blender name; returns 0 if there is none. */")
    lines.append("int classic_shading_material(const char *name)\n{")
    for name, ident in idents:
        lines.append(f"    if (strcmp(name, {_c_string(name)}) == 0) "
                     f"{{ classic_shading_material_{ident}(); return 1; }}")
    lines.append("    return 0;\n}")
    lines.append("")
    return lines


def _c_objects(doc) -> list:
    """classic_shading_object(name): the lights that reach an object on, the others off."""
    lines = ["/* Switch on the lights that reach an object (by its Blender name), off the others;",
             " * returns 0 for an object the file does not list (all lights reach it). */",
             "int classic_shading_object(const char *name)\n{"]
    if not doc.get("objects"):
        lines.append("    (void)name;  /* every light reaches every object */")
    for entry in doc.get("objects") or []:
        calls = gl_export.object_light_calls(doc, entry["name"])
        body = " ".join(f"{n}({_c_args(a)});" for n, a in calls)
        lines.append(f"    if (strcmp(name, {_c_string(entry['name'])}) == 0) "
                     f"{{ {body} return 1; }}")
    body = " ".join(f"{n}({_c_args(a)});" for n, a in gl_export.object_light_calls(doc, None))
    if body:
        lines.append(f"    {body}")
    lines.append("    return 0;\n}")
    return lines


def _glsl_vec(v) -> str:
    return f"vec{len(v)}(" + ", ".join(_glsl_float(x) for x in v) + ")"


def _glsl_float(x) -> str:
    r = repr(float(x))
    return r if ("." in r or "e" in r) else r + ".0"


GLSL_EMULATION = """
// Two-sided lighting (GL_LIGHT_MODEL_TWO_SIDE): the normal a face is lit with, the back
// face's turned towards the viewer; in a fragment shader pass gl_FrontFacing.
vec3 classic_shading_facing(vec3 n, bool front_facing)
{
    return classic_two_side && !front_facing ? -n : n;
}

// OpenGL 2.1 section 2.14.1, per fragment or per vertex, in eye space.
// P: the point, n: its unit normal (eye space). The primary colour (RGBA, alpha from the
// diffuse colour) and the secondary one, clamped, as the texture environment receives them.
void classic_shading_colors(vec3 P, vec3 n, ClassicMaterial m, out vec4 pri, out vec3 sec)
{
    vec3 v = classic_local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);
    vec3 primary = m.emission.rgb + m.ambient.rgb * classic_light_model_ambient.rgb;
    vec3 secondary = vec3(0.0);
    for (int i = 0; i < CLASSIC_NUM_LIGHTS; ++i) {
        vec4 pos = classic_light_position_eye(i);
        vec3 l;
        float att = 1.0;
        if (pos.w != 0.0) {
            vec3 d = pos.xyz / pos.w - P;
            float dist = length(d);
            l = d / max(dist, 1e-30);
            vec3 k = classic_light_attenuation[i];
            att = 1.0 / max(k.x + k.y * dist + k.z * dist * dist, 1e-30);
        } else {
            l = normalize(pos.xyz);
        }
        float spot = 1.0;
        if (classic_light_spot_cutoff[i] != 180.0) {
            float c = dot(-l, normalize(classic_light_spot_direction_eye(i)));
            float cutoff = classic_light_spot_cutoff[i];  // cos 90 is 0 exactly
            float e = classic_light_spot_exponent[i];  // x^0 = 1: never pow(0.0, 0.0)
            spot = c >= (cutoff == 90.0 ? 0.0 : cos(radians(cutoff)))
                ? (e == 0.0 ? 1.0 : pow(max(c, 0.0), e)) : 0.0;
        }
        float nl = max(dot(n, l), 0.0);
        float f = nl > 0.0 ? 1.0 : 0.0;
        vec3 h = normalize(l + v);
        float s = m.shininess == 0.0 ? 1.0 : pow(max(dot(n, h), 0.0), m.shininess);
        primary += att * spot * (m.ambient.rgb * classic_light_ambient[i].rgb
                                 + nl * m.diffuse.rgb * classic_light_diffuse[i].rgb);
        secondary += att * spot * f * s * m.specular.rgb * classic_light_specular[i].rgb;
    }
    if (classic_separate_specular) {
        pri = vec4(clamp(primary, 0.0, 1.0), clamp(m.diffuse.a, 0.0, 1.0));
        sec = clamp(secondary, 0.0, 1.0);
    } else {
        pri = vec4(clamp(primary + secondary, 0.0, 1.0), clamp(m.diffuse.a, 0.0, 1.0));
        sec = vec3(0.0);
    }
}

// The lit RGBA (clamped): the primary and secondary colours summed (no texture, no fog).
vec4 classic_shading_lighting(vec3 P, vec3 n, ClassicMaterial m)
{
    vec4 pri;
    vec3 sec;
    classic_shading_colors(P, n, m, pri, sec);
    return vec4(clamp(pri.rgb + sec, 0.0, 1.0), pri.a);
}
"""

GLSL_EMULATION_V2 = """
// Texture environments (OpenGL 2.1 table 3.22) on the primary colour cf, texel t, format
// RGB (no alpha of its own) or RGBA, GL_TEXTURE_ENV_COLOR cc. Modes: CLASSIC_MODULATE ...
vec4 classic_shading_texture_env(vec4 cf, vec4 t, int mode, bool rgb, vec4 cc)
{
    if (rgb) t.a = 1.0;
    vec4 c;
    if (mode == CLASSIC_REPLACE) c = vec4(t.rgb, rgb ? cf.a : t.a);
    else if (mode == CLASSIC_DECAL) c = vec4(mix(cf.rgb, t.rgb, t.a), cf.a);
    else if (mode == CLASSIC_ADD) c = vec4(cf.rgb + t.rgb, cf.a * t.a);
    else if (mode == CLASSIC_BLEND) c = vec4(mix(cf.rgb, clamp(cc.rgb, 0.0, 1.0), t.rgb),
                                             cf.a * t.a);
    else c = cf * t;  // CLASSIC_MODULATE
    return clamp(c, 0.0, 1.0);
}

// Colour sum then fog (OpenGL 2.1 sections 3.9, 3.10), P_eye the fragment's eye position.
vec4 classic_shading_fragment(vec4 textured, vec3 sec, vec3 P_eye)
{
    vec3 c = clamp(textured.rgb + sec, 0.0, 1.0);
    if (classic_fog) {
        float d = classic_fog_radial ? length(P_eye) : abs(P_eye.z);
        float f = classic_fog_mode == CLASSIC_LINEAR
            ? (classic_fog_end - d) / (classic_fog_end - classic_fog_start)
            : classic_fog_mode == CLASSIC_EXP ? exp(-classic_fog_density * d)
            : exp(-(classic_fog_density * d) * (classic_fog_density * d));
        c = mix(clamp(classic_fog_color.rgb, 0.0, 1.0), c, clamp(f, 0.0, 1.0));
    }
    return vec4(c, textured.a);
}
"""
GLSL_EMULATION_V3 = """
// The alpha test (OpenGL 2.1 section 4.1.4) on the fragment's final alpha a, which
// classic_shading_fragment keeps: discard the fragment where it returns false. ref is
// clamped to [0, 1] already. Blending (glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA),
// classic_material_NAME_blend) is the program's GL state: draw blended materials after the
// opaque ones, back to front, depth writes off.
bool classic_shading_alpha_test(float a, int func, float ref)
{
    if (func == CLASSIC_NEVER) return false;
    if (func == CLASSIC_LESS) return a < ref;
    if (func == CLASSIC_EQUAL) return a == ref;
    if (func == CLASSIC_LEQUAL) return a <= ref;
    if (func == CLASSIC_GREATER) return a > ref;
    if (func == CLASSIC_NOTEQUAL) return a != ref;
    if (func == CLASSIC_GEQUAL) return a >= ref;
    return true;  // CLASSIC_ALWAYS
}
"""
ALPHA_FUNC_NUMBERS = {"NEVER": 0, "LESS": 1, "EQUAL": 2, "LEQUAL": 3, "GREATER": 4,
                      "NOTEQUAL": 5, "GEQUAL": 6, "ALWAYS": 7}


def _glsl_v3(doc, out):
    """Version 3's constants: each material's alpha function and reference (ALWAYS, 0.0
    without a test) and whether it is blended."""
    out.append("\n".join(f"#define CLASSIC_{name} {number}"
                         for name, number in ALPHA_FUNC_NUMBERS.items()))
    taken = set()
    for e in doc["materials"]:
        ident = c_identifier(e["name"], taken)
        test = e.get("alpha_test") or {"func": "ALWAYS", "ref": 0.0}
        ref = min(max(float(test["ref"]), 0.0), 1.0)  # as glAlphaFunc clamps it
        out.append(f"// material {e['name']}: alpha test and blending")
        out.append(f"const int classic_material_{ident}_alpha_func = CLASSIC_{test['func']};")
        out.append(f"const float classic_material_{ident}_alpha_ref = "
                   f"{_glsl_float(ref)};")
        out.append(f"const bool classic_material_{ident}_blend = "
                   f"{str(e.get('blend') is not None).lower()};")


GLSL_ENUMS = {"MODULATE": 0, "REPLACE": 1, "DECAL": 2, "ADD": 3, "BLEND": 4,
              "LINEAR": 0, "EXP": 1, "EXP2": 2,
              "AMBIENT_AND_DIFFUSE": 0, "AMBIENT": 1, "DIFFUSE": 2, "SPECULAR": 3,
              "EMISSION": 4}


def _glsl_v2(doc, out):
    """Version 2's constants: fog, each material's texture and colour material, and which
    lights reach each listed object (a mask over the light arrays)."""
    out.append("#define CLASSIC_MODULATE 0\n#define CLASSIC_REPLACE 1\n#define CLASSIC_DECAL 2"
               "\n#define CLASSIC_ADD 3\n#define CLASSIC_BLEND 4")
    out.append("#define CLASSIC_LINEAR 0\n#define CLASSIC_EXP 1\n#define CLASSIC_EXP2 2")
    fog = doc.get("fog")
    out.append(f"const bool classic_fog = {str(fog is not None).lower()};")
    fog = fog or {"mode": "EXP", "density": 1.0, "start": 0.0, "end": 1.0,
                  "color": [0.0] * 4, "distance": "EYE_PLANE_ABSOLUTE"}
    out.append(f"const int classic_fog_mode = CLASSIC_{fog['mode']};")
    for key in ("density", "start", "end"):
        out.append(f"const float classic_fog_{key} = {_glsl_float(fog[key])};")
    out.append(f"const vec4 classic_fog_color = {_glsl_vec(fog['color'])};")
    out.append(f"const bool classic_fog_radial = {str(fog['distance'] == 'EYE_RADIAL').lower()};")
    taken = set()
    for e in doc["materials"]:
        ident = c_identifier(e["name"], taken)
        t, cm = e.get("texture"), e.get("color_material")
        if t is not None:
            out.append(f"// material {e['name']}: texture {t['image']} (UV map "
                       f"{t['uv_map'] or 'the active one'}), {t['filter']}, {t['wrap']}: "
                       f"sample it with uniform sampler2D classic_texture_{ident}")
            out.append(f"const int classic_material_{ident}_env_mode = CLASSIC_{t['env_mode']};")
            out.append(f"const bool classic_material_{ident}_rgb = "
                       f"{str(t['format'] == 'RGB').lower()};")
            out.append(f"const vec4 classic_material_{ident}_env_color = "
                       f"{_glsl_vec(t['env_color'])};")
        if cm is not None:
            out.append(f"// material {e['name']}: glColorMaterial({cm['mode']}) from the colour "
                       f"attribute {cm['attribute']} (0 ambient and diffuse, 1 ambient, "
                       "2 diffuse, 3 specular, 4 emission)")
            out.append(f"const int classic_material_{ident}_color_material = "
                       f"{GLSL_ENUMS[cm['mode']]};")
    lights = [e["name"] for e in doc["lights"]]
    taken = set()
    for entry in doc.get("objects") or []:
        ident = c_identifier(entry["name"], taken)
        mask = ", ".join(str(name in entry["lights"]).lower() for name in lights) or "false"
        n = max(len(lights), 1)
        out.append(f"// object {entry['name']}: the lights that reach it")
        out.append(f"const bool classic_object_{ident}_lights[{n}] = bool[{n}]({mask});")


def to_glsl(doc) -> str:
    """GLSL 1.20 constants of the same numbers, and a fixed-function emulation function."""
    lights = doc["lights"]
    n = max(len(lights), 1)
    lm = doc["light_model"]
    world = doc["frame"] == "world"
    out = [
        "// OpenGL fixed-function lighting state as GLSL 1.20 constants, written by "
        "Classic Shading.",
        f"// {doc['generator']}; frame: {doc['frame']}; axes: {doc['axes']}.",
    ]
    out += [f"// warning: {w}" for w in doc["warnings"]]
    out.append(f"#define CLASSIC_NUM_LIGHTS {len(lights)}")

    def array(name, typ, values):
        if not values:
            values = ["vec4(0.0)" if typ == "vec4" else "vec3(0.0)" if typ == "vec3" else "0.0"]
        out.append(f"const {typ} {name}[{n}] = {typ}[{n}]({', '.join(values)});")

    array("classic_light_ambient", "vec4", [_glsl_vec(e["ambient"]) for e in lights])
    array("classic_light_diffuse", "vec4", [_glsl_vec(e["diffuse"]) for e in lights])
    array("classic_light_specular", "vec4", [_glsl_vec(e["specular"]) for e in lights])
    array("classic_light_position", "vec4", [_glsl_vec(e["position"]) for e in lights])
    array("classic_light_spot_direction_", "vec3",
          [_glsl_vec(e["spot_direction"]) for e in lights])
    array("classic_light_spot_exponent", "float",
          [_glsl_float(e["spot_exponent"]) for e in lights])
    array("classic_light_spot_cutoff", "float", [_glsl_float(e["spot_cutoff"]) for e in lights])
    array("classic_light_attenuation", "vec3", [_glsl_vec(
        [e["constant_attenuation"], e["linear_attenuation"], e["quadratic_attenuation"]])
        for e in lights])
    out.append(f"const vec4 classic_light_model_ambient = {_glsl_vec(lm['ambient'])};")
    out.append(f"const bool classic_local_viewer = {str(lm['local_viewer']).lower()};")
    out.append(f"const bool classic_two_side = {str(lm['two_side']).lower()};")
    out.append("const bool classic_separate_specular = "
               f"{str(lm['color_control'] == 'SEPARATE_SPECULAR_COLOR').lower()};")
    if doc["camera"] is not None:
        cols = ", ".join(_glsl_float(x) for x in
                         gl_export.column_major(doc["camera"]["view_matrix"]))
        out.append(f"const mat4 classic_view_matrix = mat4({cols});")
    else:
        out.append("const mat4 classic_view_matrix = mat4(1.0);")
    transform = "classic_view_matrix * " if world else ""
    out.append("vec4 classic_light_position_eye(int i) { return "
               f"{transform}classic_light_position[i]; }}")
    out.append("vec3 classic_light_spot_direction_eye(int i) { return "
               f"{'mat3(classic_view_matrix) * ' if world else ''}"
               "classic_light_spot_direction_[i]; }")
    out.append("struct ClassicMaterial { vec4 ambient; vec4 diffuse; vec4 specular; "
               "vec4 emission; float shininess; };")
    taken = set()
    for e in doc["materials"]:
        ident = c_identifier(e["name"], taken)
        out.append(f"// material {e['name']}")
        out.append(f"const ClassicMaterial classic_material_{ident} = ClassicMaterial("
                   f"{_glsl_vec(e['ambient'])}, {_glsl_vec(e['diffuse'])}, "
                   f"{_glsl_vec(e['specular'])}, {_glsl_vec(e['emission'])}, "
                   f"{_glsl_float(min(e['shininess'], gl_export.GL_MAX_EXPONENT))});")
    version = gl_export.document_version(doc)
    if version == gl_export.VERSION_3:
        _glsl_v2(doc, out)
        _glsl_v3(doc, out)
        return "\n".join(out) + "\n" + GLSL_EMULATION + GLSL_EMULATION_V2 + GLSL_EMULATION_V3
    if version == gl_export.VERSION_2:
        _glsl_v2(doc, out)
        return "\n".join(out) + "\n" + GLSL_EMULATION + GLSL_EMULATION_V2
    return "\n".join(out) + "\n" + GLSL_EMULATION


WRITERS = {"json": to_json, "c": to_c, "glsl": to_glsl}
