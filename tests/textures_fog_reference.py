"""The float64 reference image of a version-2 lighting file (textures, colour material, fog,
per-object lights) from tests/gl_spec.py alone, by rays through the pixels into the file's
triangles, and the cases the replay tests run (tests/opengl/test_gl_replay_textures_fog.py,
test_gl_replay_cycles_textures_fog.py)."""

import math

import numpy as np

import gl_spec

REACH = {"Far": {"Sky"}, "Board": {"Key", "Sky"}, "Wall": {"Key", "Sky"}}  # as v2.py links them


OFFSETS = [(0.0, 0.0), (0.6, 0.0), (-0.6, 0.0), (0.0, 0.6), (0.0, -0.6)]


def pixel_rays(doc, offset):
    """Unit-free eye-space ray directions through every pixel (+ offset), (H, W, 3)."""
    cam = doc["camera"]
    w, h = cam["resolution"]
    inv = np.linalg.inv(np.asarray(cam["projection_matrix"], np.float64))
    xs = (np.arange(w) + 0.5 + offset[0]) / w * 2 - 1
    ys = 1 - (np.arange(h) + 0.5 + offset[1]) / h * 2  # row 0 at the top
    X, Y = np.meshgrid(xs, ys)
    near = np.einsum("ij,hwj->hwi", inv, np.stack([X, Y, -np.ones_like(X), np.ones_like(X)], -1))
    return near[..., :3] / near[..., 3:4]


def ray_hits(tris, dirs):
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


def eye_lights(doc, names):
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


def texel_cell(t, s, tt):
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
        lights = eye_lights(doc, REACH[draw.name])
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
                colors = lit[k:k + 3]
                if e["shade_model"] == "FLAT":  # the last vertex provokes
                    colors = [lit[k + 2]] * 3
                uv = None if g.uvs is None else np.asarray(g.uvs[k:k + 3], np.float64)
                verts.append((colors, uv, t, e))
    hits = [ray_hits(tris, pixel_rays(doc, o)) for o in OFFSETS]
    ts, bary = hits[0]
    image = np.zeros((h, w, 4))
    usable = np.zeros((h, w), bool)
    spread = np.zeros((h, w, 4))
    fog_masked = 0
    for y, x in zip(*np.nonzero(np.isfinite(ts).any(axis=2))):
        drawn, sign = drawn_layers(tris, verts, fog, ts[y, x], bary[y, x], cells=True)
        usable[y, x] = all(drawn_layers(tris, verts, fog, t[y, x], b[y, x], cells=True)[1] == sign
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


# glColorMaterial's modes, and a fog of each mode seen through the scene's depth range
# (these tests and the Cycles ones of test_gl_replay_cycles_textures_fog run the same cases)
COLOR_MATERIALS = ["AMBIENT_AND_DIFFUSE", "AMBIENT", "DIFFUSE", "SPECULAR", "EMISSION"]


FOGS = [{"mode": "LINEAR", "start": 4.0, "end": 9.0}, {"mode": "EXP", "density": 0.12},
        {"mode": "EXP2", "density": 0.15}]


FOG_IDS = [f["mode"] for f in FOGS]


FOG_COLOR = (0.6, 0.65, 0.8, 1.0)


def drawn_layers(tris, verts, fog, ts, bary, cells=False):
    """The fragments of one ray that reach the framebuffer, nearest first, up to and
    including the nearest opaque one that passes its alpha test: (rgba, blended, fogged
    sum past 1) each; and the ray's signature, the (triangle, passed, texel cell) of every
    fragment met up to there (texel cells with ``cells``)."""
    out, sign = [], []
    for k in np.argsort(ts, kind="stable"):
        if not np.isfinite(ts[k]):
            break
        colors, uv, t, e = verts[k]
        moved = np.zeros(3)
        b1, b2 = bary[k]
        wts = (1 - b1 - b2, b1, b2)
        if e["shade_model"] == "FLAT":  # the provoking vertex's, as it is (not a weighted sum
            cf, cs, a = colors[2]  # of three equal values: EQUAL needs the value exactly)
        else:
            cf = [sum(wts[v] * colors[v][0][c] for v in range(3)) for c in range(3)]
            cs = [sum(wts[v] * colors[v][1][c] for v in range(3)) for c in range(3)]
            a = sum(wts[v] * colors[v][2] for v in range(3))
        unclamped = [cf[c] + cs[c] for c in range(3)]
        cell = None
        if t is not None:
            s, tt = (sum(wts[v] * uv[v][j] for v in range(3)) for j in (0, 1))
            if cells:
                cell = tuple(float(c) for c in texel_cell(t, s, tt))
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
