"""The replay of version-2 files (textures, colour material, fog, per-object lights) in real
OpenGL (Mesa) against tests/gl_spec.py's transcription of the specification.

The reference casts a ray through each pixel centre into the file's triangles (in eye space,
so the barycentric weights are OpenGL's perspective-correct ones), lights each vertex with
gl_spec (its colour material applied), interpolates the clamped colours (Gouraud) or takes the
last vertex's (flat), samples the texture, applies the environment, the colour sum and fog,
all with gl_spec. Pixels are compared where five rays (the centre and +-0.6 px) hit the same
triangle and, textured, the same texel (NEAREST) or 2x2 texel cell (LINEAR): off triangle edges
and off texel boundaries. Where fog is on and the colour sum (or ADD) passes 1, Mesa fogs the
unclamped sum (the reference text's last paragraph): those pixels are masked and counted.

Asserted per pixel and channel (``allowed``): two float32 floors (Mesa's float32 against the
float64 reference; measured 5.8e-7), plus where the specification leaves Mesa latitude:
LINEAR filtering's 8-bit weights (tolerances.linear_filter_allowance; measured 1.1/255) and
radial fog's distance, which Mesa computes per vertex and interpolates (the difference between
the two, worked out per pixel by ``reference``; measured 0.84/255).
"""

import math

import gl_offscreen  # first: it picks PyOpenGL's platform

import numpy as np
import pytest

import gl_replay
import gl_spec
import needs
from classic_shading.addon import gl_io
from scenes import v2
from tolerances import FLOAT32_FLOOR, linear_filter_allowance

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)
REACH = {"Far": {"Sky"}, "Board": {"Key", "Sky"}, "Wall": {"Key", "Sky"}}  # as v2.py links them
OFFSETS = [(0.0, 0.0), (0.6, 0.0), (-0.6, 0.0), (0.0, 0.6), (0.0, -0.6)]


def _rays(doc, offset):
    """Unit-free eye-space ray directions through every pixel (+ offset), (H, W, 3)."""
    cam = doc["camera"]
    w, h = cam["resolution"]
    inv = np.linalg.inv(np.asarray(cam["projection_matrix"], np.float64))
    xs = (np.arange(w) + 0.5 + offset[0]) / w * 2 - 1
    ys = 1 - (np.arange(h) + 0.5 + offset[1]) / h * 2  # row 0 at the top
    X, Y = np.meshgrid(xs, ys)
    near = np.einsum("ij,hwj->hwi", inv, np.stack([X, Y, -np.ones_like(X), np.ones_like(X)], -1))
    return near[..., :3] / near[..., 3:4]


def _hits(tris, dirs):
    """Every triangle each ray from the eye hits: ray parameters t (H, W, T), inf where it
    misses, and barycentrics (b1, b2) (H, W, T, 2)."""
    d = dirs.reshape(-1, 3)
    ts = np.full((len(d), len(tris)), np.inf)
    bary = np.zeros((len(d), len(tris), 2))
    for k, (a, b, c) in enumerate(tris):
        e1, e2 = b - a, c - a
        p = np.cross(d, e2)
        det = p @ e1
        ok = np.abs(det) > 1e-14
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = -a
        u = (p @ s) * inv
        q = np.cross(s, e1)
        v = (d @ q) * inv
        t = (q @ e2) * inv
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        ts[hit, k] = t[hit]
        bary[hit, k] = np.stack([u[hit], v[hit]], 1)
    shape = dirs.shape[:2] + (len(tris),)
    return ts.reshape(shape), bary.reshape(shape + (2,))


def _eye_lights(doc, names):
    V = np.asarray(doc["camera"]["view_matrix"], np.float64)
    out = []
    for e in doc["lights"]:
        if e["name"] not in names:
            continue
        out.append(dict(position=list(V @ np.asarray(e["position"], np.float64)),
                        ambient=e["ambient"], diffuse=e["diffuse"], specular=e["specular"],
                        spot_direction=list(V[:3, :3] @ np.asarray(e["spot_direction"])),
                        spot_exponent=e["spot_exponent"], spot_cutoff=e["spot_cutoff"],
                        k0=e["constant_attenuation"], k1=e["linear_attenuation"],
                        k2=e["quadratic_attenuation"]))
    return out


def _texel_cell(t, s, tt):
    """Which texel (NEAREST) or 2x2 cell (LINEAR) a coordinate samples: its boundary."""
    codes = t["_codes"]
    h, w = codes.shape[:2]
    shift = 0.0 if t["filter"] == "NEAREST" else 0.5
    if t["wrap"] == "REPEAT":
        s, tt = s - np.floor(s), tt - np.floor(tt)
    else:
        s, tt = np.clip(s, 0.5 / w, 1 - 0.5 / w), np.clip(tt, 0.5 / h, 1 - 0.5 / h)
    return np.floor(s * w - shift), np.floor(tt * h - shift)


def reference(doc, draws, latitude=None):
    """(image (H, W, 4), usable mask, fog-masked count) from gl_spec alone. ``latitude``, a
    dict, gets "fog": per pixel and channel, how far the colour may move where radial fog's
    distance is interpolated from the vertices' (as Mesa does) instead of taken per pixel
    (the sum over the fragments that reach the pixel: blending weighs each by at most 1).

    Version 3: each pixel's fragments in depth order, the alpha test discarding some; the
    nearest opaque fragment that passes is what the blended ones in front of it (drawn back
    to front, depth writes off) are composited over (gl_spec.blend), or the clear colour
    (0, 0, 0, 0) where there is none. A pixel is usable where the five rays meet the same
    fragments, with the same alpha test outcomes and texel cells, up to that opaque one:
    off every triangle edge, texel boundary and cut-out edge that decides what is seen."""
    cam = doc["camera"]
    w, h = cam["resolution"]
    V = np.asarray(cam["view_matrix"], np.float64)
    lm = doc["light_model"]
    model = dict(ambient=lm["ambient"], local_viewer=lm["local_viewer"])
    fog = doc.get("fog")
    tris, verts = [], []  # eye-space corners; per triangle: per-vertex data
    for draw in draws:
        MV = V @ np.asarray(draw.model, np.float64)
        NM = np.linalg.inv(MV[:3, :3]).T
        lights = _eye_lights(doc, REACH[draw.name])
        for g in draw.groups:
            e = g.entry
            mat = {k: e[k] for k in ("emission", "ambient", "diffuse", "specular",
                                     "shininess")}
            t = e.get("texture")
            if t is not None:
                t = dict(t, _codes=doc["_textures"][t["image"]])
            P = (MV[:3, :3] @ np.asarray(g.positions, np.float64).T).T + MV[:3, 3]
            N = (NM @ np.asarray(g.normals, np.float64).T).T
            N /= np.linalg.norm(N, axis=1, keepdims=True)  # GL_NORMALIZE
            lit = []
            for i in range(len(P)):
                m = mat
                if e.get("color_material") is not None:
                    m = gl_spec.color_material(mat, list(g.colors[i]), e["color_material"]["mode"])
                pri, sec = gl_spec.gl_color(list(P[i]), list(N[i]), [0, 0, 0], [0, 0, 1],
                                            lights, m, model)
                cf, cs = gl_spec.clamp_colors(pri, sec, lm["color_control"])
                lit.append((cf, cs, gl_spec.lit_alpha(m)))
            for k in range(0, len(P), 3):
                tris.append(P[k:k + 3])
                colours = lit[k:k + 3]
                if e["shade_model"] == "FLAT":  # the last vertex provokes
                    colours = [lit[k + 2]] * 3
                uv = None if g.uvs is None else np.asarray(g.uvs[k:k + 3], np.float64)
                verts.append((colours, uv, t, e))
    hits = [_hits(tris, _rays(doc, o)) for o in OFFSETS]
    ts, bary = hits[0]
    image = np.zeros((h, w, 4))
    usable = np.zeros((h, w), bool)
    spread = np.zeros((h, w, 4))
    fog_masked = 0
    for y, x in zip(*np.nonzero(np.isfinite(ts).any(axis=2))):
        drawn, sign = _drawn(tris, verts, fog, ts[y, x], bary[y, x], cells=True)
        usable[y, x] = all(_drawn(tris, verts, fog, t[y, x], b[y, x], cells=True)[1] == sign
                           for t, b in hits[1:])
        dst = [0.0, 0.0, 0.0, 0.0]  # the clear colour
        masked = False
        for rgba, blended, past_one, moved in reversed(drawn):
            dst = gl_spec.blend(rgba, dst) if blended else rgba
            spread[y, x, :3] += moved
            masked |= fog is not None and past_one
        if masked and usable[y, x]:
            usable[y, x] = False
            fog_masked += 1
        image[y, x] = dst
    if latitude is not None:
        latitude["fog"] = spread
    return image, usable, fog_masked


def _drawn(tris, verts, fog, ts, bary, cells=False):
    """The fragments of one ray that reach the framebuffer, nearest first, up to and
    including the nearest opaque one that passes its alpha test: (rgba, blended, fogged
    sum past 1) each; and the ray's signature, the (triangle, passed, texel cell) of every
    fragment met up to there (texel cells with ``cells``)."""
    out, sign = [], []
    for k in np.argsort(ts, kind="stable"):
        if not np.isfinite(ts[k]):
            break
        colours, uv, t, e = verts[k]
        moved = np.zeros(3)
        b1, b2 = bary[k]
        wts = (1 - b1 - b2, b1, b2)
        if e["shade_model"] == "FLAT":  # the provoking vertex's, as it is (not a weighted sum
            cf, cs, a = colours[2]  # of three equal values: EQUAL needs the value exactly)
        else:
            cf = [sum(wts[v] * colours[v][0][c] for v in range(3)) for c in range(3)]
            cs = [sum(wts[v] * colours[v][1][c] for v in range(3)) for c in range(3)]
            a = sum(wts[v] * colours[v][2] for v in range(3))
        unclamped = [cf[c] + cs[c] for c in range(3)]
        cell = None
        if t is not None:
            s, tt = (sum(wts[v] * uv[v][j] for v in range(3)) for j in (0, 1))
            if cells:
                cell = tuple(float(c) for c in _texel_cell(t, s, tt))
            tau = gl_spec.sample(t["_codes"] / 255.0, s, tt, t["filter"], t["wrap"])
            if t["env_mode"] == "ADD":
                unclamped = [cf[c] + tau[c] + cs[c] for c in range(3)]
            cf, a = gl_spec.texture_env(cf, a, tau, t["env_mode"], t["format"], t["env_color"])
            if t["env_mode"] != "ADD":
                unclamped = [cf[c] + cs[c] for c in range(3)]
        c = gl_spec.color_sum(cf, cs)
        if fog is not None:
            P = sum(wts[v] * tris[k][v] for v in range(3))
            f = gl_spec.fog_factor(fog["mode"], fog["density"], fog["start"], fog["end"],
                                   gl_spec.fog_distance(list(P), fog["distance"]))
            if fog["distance"] == "EYE_RADIAL":  # the vertices' distances interpolated
                at = sum(wts[v] * math.sqrt(float(tris[k][v] @ tris[k][v])) for v in range(3))
                f_v = gl_spec.fog_factor(fog["mode"], fog["density"], fog["start"],
                                         fog["end"], at)
                moved = np.abs(np.subtract(gl_spec.fog(c, f_v, fog["color"]),
                                           gl_spec.fog(c, f, fog["color"])))
            c = gl_spec.fog(c, f, fog["color"])
        test = e.get("alpha_test")  # ref as glAlphaFunc receives it: a GLclampf, float32
        passed = test is None or gl_spec.alpha_test(test["func"], float(np.float32(test["ref"])),
                                                    a)
        sign.append((int(k), passed, cell))
        if not passed:
            continue  # discarded: what is behind shows
        blended = e.get("blend") is not None
        out.append(([c[0], c[1], c[2], a], blended, max(unclamped) > 1.0 - 1e-6, moved))
        if not blended:
            break
    return out, sign


def allowed(doc, latitude):
    """Per pixel and channel, Mesa against the reference: two float32 floors, the 8-bit
    filter weights of a LINEAR texture and radial fog's interpolated distance."""
    tol = FLOAT32_FLOOR + latitude["fog"]
    for e in doc["materials"]:
        t = e.get("texture")
        if t is not None and t["filter"] == "LINEAR":
            tol = tol + linear_filter_allowance(doc["_textures"][t["image"]], t["wrap"])
    return tol


def compare(tmp_path, label, min_pixels=1500, **scene_options):
    import bpy

    scene = v2.textured_scene(**dict({"resolution": (128, 128)}, **scene_options))
    path = tmp_path / "v2.json"
    gl_io.export_file(scene, str(path))
    doc = gl_io.read_file(str(path))  # the file as a GL program reads it, PNG included
    draws = gl_replay.scene_draws(scene, doc)
    w, h = doc["camera"]["resolution"]
    info = {}
    gl_image = gl_replay.replay(doc, draws, w, h, info)
    latitude = {}
    want, usable, fog_masked = reference(doc, draws, latitude)
    sel = usable & (gl_image[..., 3] > 0)
    assert sel.sum() >= min_pixels, (label, int(sel.sum()))
    d = np.abs(gl_image - want)[sel]
    tol = allowed(doc, latitude)[sel]
    print(f"\n{label} (bpy {bpy.app.version_string}, {info['GL_RENDERER']}): max "
          f"{d.max():.3g} = {d.max() * 255:.4f}/255 over {int(sel.sum())} px"
          + (f"; {fog_masked} px masked (fog of a sum past 1)" if fog_masked else "")
          + f"; allowed up to {tol.max() * 255:.4f}/255, worst difference/allowed "
          f"{(d / tol).max():.3g}")
    assert np.isfinite(gl_image).all()
    assert (d <= tol).all(), (label, float(d.max()) * 255, float((d / tol).max()))
    return gl_image, want, sel, doc, fog_masked


ENVS = [(env, fmt) for env in ("MODULATE", "REPLACE", "DECAL", "ADD", "BLEND")
        for fmt in ("RGBA", "RGB")]


@pytest.mark.parametrize("env, fmt", ENVS)
def test_texture_environments(bpy_clean, tmp_path, env, fmt):
    compare(tmp_path, f"texture {env} {fmt}, Gouraud, nearest, repeat", env_mode=env, fmt=fmt)


@pytest.mark.parametrize("filt, wrap, mode", [("LINEAR", "REPEAT", "GOURAUD"),
                                              ("LINEAR", "CLAMP_TO_EDGE", "FLAT"),
                                              ("NEAREST", "CLAMP_TO_EDGE", "FLAT")])
def test_filters_and_wraps(bpy_clean, tmp_path, filt, wrap, mode):
    # a UV scale of 1.6: the texture repeats, or its edge texels are stretched (clamp)
    compare(tmp_path, f"texture MODULATE, {mode}, {filt}, {wrap}", filter=filt, wrap=wrap,
            mode=mode, uv_scale=1.6)


# glColorMaterial's modes, and a fog of each mode seen through the scene's depth range
# (these tests and the Cycles ones of test_gl_replay_cycles_textures_fog run the same cases)
COLOR_MATERIALS = ["AMBIENT_AND_DIFFUSE", "AMBIENT", "DIFFUSE", "SPECULAR", "EMISSION"]
FOGS = [{"mode": "LINEAR", "start": 4.0, "end": 9.0}, {"mode": "EXP", "density": 0.12},
        {"mode": "EXP2", "density": 0.15}]
FOG_IDS = [f["mode"] for f in FOGS]
FOG_COLOR = (0.6, 0.65, 0.8, 1.0)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("cm", COLOR_MATERIALS)
def test_color_material(bpy_clean, tmp_path, cm, mode):
    compare(tmp_path, f"colour material {cm}, {mode} (provoking vertex)", color_material=cm,
            mode=mode)


@pytest.mark.parametrize("distance", ["EYE_PLANE_ABSOLUTE", "EYE_RADIAL"])
@pytest.mark.parametrize("fog", FOGS, ids=FOG_IDS)
def test_fog(bpy_clean, tmp_path, fog, distance):
    fog = dict(fog, color=FOG_COLOR, distance=distance)
    compare(tmp_path, f"fog {fog['mode']} {distance}, texture MODULATE, Gouraud", fog=fog)


def test_per_object_lights(bpy_clean, tmp_path):
    """"Far" is drawn with GL_LIGHT0 (Key) off: the replay matches the reference that
    leaves it out, and differs from one where Key reaches it."""
    gl_image, want, sel, doc, _ = compare(tmp_path, "per-object lights (Far without Key)")
    far = np.zeros_like(sel)
    draws = gl_replay.scene_draws(__import__("bpy").context.scene, doc)
    REACH["Far"] = {"Key", "Sky"}
    try:
        lit_by_all, _, _ = reference(doc, draws)
    finally:
        REACH["Far"] = {"Sky"}
    far = sel & (np.abs(lit_by_all - want).max(axis=2) > 0.02)  # where Key would show
    assert far.sum() > 50, int(far.sum())
    assert np.abs(gl_image - lit_by_all)[far].max() > 0.02


def test_fog_of_a_sum_past_one_is_masked(bpy_clean, tmp_path):
    """ADD pushes the sum past 1: Mesa fogs it unclamped (the reference text's quirk); the
    comparison masks those pixels, counts them, and still holds everywhere else."""
    fog = {"mode": "LINEAR", "start": 4.0, "end": 9.0, "color": (0.6, 0.65, 0.8, 1.0)}
    *_, masked = compare(tmp_path, "fog LINEAR, texture ADD (sums past 1 masked)",
                         min_pixels=150, env_mode="ADD", fog=fog)
    assert masked > 100, masked


def test_gl_replay_script_reads_the_png_beside_the_file(bpy_clean, tmp_path):
    """scripts/gl_replay.py on a saved scene and its version-2 file draws what the replay
    in this process draws (the texture read from the PNG beside the JSON)."""
    import pathlib
    import subprocess
    import sys

    from harness import measure

    scene = v2.textured_scene(env_mode="DECAL", color_material="DIFFUSE",
                              fog={"mode": "EXP", "density": 0.1, "color": (0.5, 0.5, 0.6, 1)})
    blend, state = tmp_path / "s.blend", tmp_path / "s.json"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    gl_io.export_file(scene, str(state))
    assert (tmp_path / "s.Checker.png").exists()
    root = pathlib.Path(__file__).parents[2]
    out = tmp_path / "gl.exr"
    r = subprocess.run([sys.executable, str(root / "scripts" / "gl_replay.py"), str(blend),
                        str(state), "--output", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    doc = gl_io.read_file(str(state))
    w, h = doc["camera"]["resolution"]
    here = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h)
    there = measure.read_exr(out)
    assert (here[..., 3] > 0).sum() > 1000
    assert np.abs(there - here).max() <= 1e-6


# --- version 3: the alpha test and blending, over an opaque wall -------------------------------
# The board's alpha is 0.9 x the checker's texel alpha (MODULATE RGBA: 0.318, 0.409, 0.505,
# 0.6, 0.692, 0.787, 0.882): each reference lies between two of them (a tie is decided by
# float rounding, Mesa's float32 and the reference's float64 apart), cuts some texels and
# keeps others; the wall behind shows where it cuts.
ALPHA_TESTS = [("GREATER", 0.55), ("GEQUAL", 0.45), ("LESS", 0.65), ("LEQUAL", 0.74),
               ("NEVER", 0.5), ("ALWAYS", 0.5)]




@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("test", ALPHA_TESTS, ids=[f for f, _ in ALPHA_TESTS])
def test_alpha_test(bpy_clean, tmp_path, test, mode):
    gl_image, want, sel, doc, _ = compare(
        tmp_path, f"alpha test {test[0]} {test[1]}, texture MODULATE RGBA, {mode}",
        alpha_test=test, mode=mode, wall=True)
    assert doc["version"] == 3
    kept = sel & (np.abs(want - reference_without_alpha(doc, tmp_path)).max(axis=2) < 1e-12)
    if test[0] not in ("NEVER", "ALWAYS"):  # the reference cuts some texels, keeps others
        assert 100 < kept.sum() < sel.sum() - 100, int(kept.sum())


def reference_without_alpha(doc, tmp_path):
    """The reference of the same file with every material's alpha test and blend off."""
    import copy

    import bpy

    plain = copy.deepcopy(doc)
    for m in plain["materials"]:
        m.pop("alpha_test", None)
        m.pop("blend", None)
    plain["_textures"] = doc["_textures"]
    return reference(plain, gl_replay.scene_draws(bpy.context.scene, plain))[0]


@pytest.mark.parametrize("func", ["EQUAL", "NOTEQUAL"])
def test_alpha_test_equal_on_a_provoking_vertex_alpha(bpy_clean, tmp_path, func):
    """GL_EQUAL and GL_NOTEQUAL need the fragment's alpha exactly: flat, untextured, colour
    material DIFFUSE, whose alpha is the provoking vertex's colour alpha as it is. The
    board's "Col" alpha is 0.5 + 0.5 y over its rows (0.5, 0.6, ..., 1.0); a face's last
    vertex is on its upper row: ref 0.8 keeps the third row of faces only, or all but it.
    (Against a texel's code / 255 Mesa's float buffer never matches: its 8-bit-to-float
    conversion of the texel is an ulp from code / 255.)"""
    gl_image, want, sel, doc, _ = compare(
        tmp_path, f"alpha test {func} 0.8, flat, colour material DIFFUSE", mode="FLAT",
        texture=False, color_material="DIFFUSE", alpha_test=(func, 0.8), wall=True)
    shown = sel & (np.abs(want - reference_without_alpha(doc, tmp_path)).max(axis=2) < 1e-12)
    assert 100 < shown.sum() < sel.sum() - 100, int(shown.sum())


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("case", ["diffuse alpha", "texture alpha", "vertex alpha",
                                  "cut-out and blend"])
def test_blending_over_what_is_behind(bpy_clean, tmp_path, case, mode):
    """glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA) over the wall and "Far" (drawn
    back to front): the diffuse alpha alone (untextured), the texture's alpha (MODULATE
    RGBA), the vertex colour's alpha (colour material DIFFUSE, its alpha 0.5 .. 1), and an
    alpha test with blending."""
    options = {"diffuse alpha": dict(texture=False, diffuse_alpha=0.45),
               "texture alpha": dict(),
               "vertex alpha": dict(texture=False, color_material="DIFFUSE"),
               "cut-out and blend": dict(alpha_test=("GREATER", 0.5))}[case]
    gl_image, want, sel, doc, _ = compare(tmp_path, f"blend, {case}, {mode}", blend=True,
                                          wall=True, mode=mode, **options)
    opaque = reference_without_alpha(doc, tmp_path)
    see_through = sel & (np.abs(want - opaque).max(axis=2) > 0.02)
    assert see_through.sum() > 1000, int(see_through.sum())
