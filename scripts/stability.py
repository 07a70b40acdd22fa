"""Stiff and extreme cases on every backend: the stability table.

    python scripts/stability.py [--eevee] [--case NAME ...] [--backend cycles|eevee|bake|export]
                                [--resolution W H] [--out out/report/stability.md]
    blender -b --python scripts/stability.py -- [options]

For every case of ``scripts/scenes/stability_cases.py`` and every backend (Cycles per-pixel, EEVEE
per-pixel with --eevee, the float32 numpy Gouraud bake, the OpenGL export) it reports the
worst error against the float64 reference, the tolerance at that point (derived from float32
and the case's conditioning: see scenes/stability_cases.py) and whether a NaN or an infinity
appeared anywhere. Prints the Markdown table and writes it to --out. Exits 1 when a case is
outside its tolerance (a known limit: above its ceiling), stored a NaN/Inf or made one where
it may not.

NaN and infinities are counted where they are made, before a guard hides them: the bake
counts them before storing (``vertex_lighting._store``, ``PointColors.nonfinite``); a render
is made a second time with the trees' clamp and HDR limit left out (``guards_off``) and its
float32 EXR counted. A case passes only if it made no NaN, and infinities only where the
exact (float64, unlimited) colour itself is beyond float32's largest number, where an
infinity is float32's correctly rounded value (``Result.made_ok``).
"""

from __future__ import annotations

import contextlib
import copy
import json
import math
import os
import sys
import time
import warnings
from dataclasses import dataclass, field, replace

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import classic_loader

# Every constant of the tolerances, as a formula with its reason (stability_cases.py has the
# rule they enter):
U = 2.0 ** -24  # float32's unit roundoff: a value rounded to float32 is off by <= u relative
# A stable float32 evaluation is the exact result for inputs each moved by a few u (its
# backward error): an input reaches a colour through at most about 4 rounded operations that
# act on it as a relative perturbation of u each (l = (L - P) * (1 / max(|L - P|, floor)):
# the difference, the length, the reciprocal, the scaling; n.l then rounds the product), so
# the first-order sum of one-u perturbations is scaled by that count.
ROUNDINGS_PER_INPUT = 4
SAFETY = float(ROUNDINGS_PER_INPUT)
# The roundings that are no input's: each step of the equation's program rounds its result
# (u relative, on values of at most max(1, |colour|) with sensitivities of at most 1 in these
# well-scaled cases). The cases' programs have 9 to 28 steps (block_backend.Recorder, one
# light); a step puts at most about 2.3 scalar roundings on any one path (a dot product: 3 of
# its 5), so at most 28 x 2.3 = 64 roundings reach a colour.
FLOOR_ROUNDINGS = 64
FLOOR = FLOOR_ROUNDINGS * U  # 3.8e-6
# EEVEE's film is half float: a 10-bit mantissa, a step of 2^-10 relative (a whole step, not
# the half of rounding to nearest: the film accumulates in half floats), saturating at 65504.
EEVEE_HALF = 2.0 ** -10
EEVEE_HALF_MAX = 65504.0
# EEVEE hands the shader normals packed to 10-bit signed normalized components: steps of
# 1/511 per component (a whole step: the GPU's packing may truncate).
EEVEE_NORMAL = 1.0 / 511.0  # 2.0e-3
# EEVEE rebuilds P from its depth buffer: depth, NDC, the inverse projection, view to world:
# four float32 roundings of |P| and |P - C| instead of Cycles' one.
EEVEE_POSITION_ROUNDINGS = 4
# Cycles 5.x stores smooth normals octahedrally in 2 x 16-bit signed integers (its
# ``packed_normal``): each coordinate rounded to within half a step of 1/32767; moving the
# octahedral coordinates (u, v) by (e, e) moves the point (u, v, 1 - |u| - |v|) by at most
# sqrt(6) e, and normalizing a point of length >= 1/sqrt(3) turns the unit vector by at
# most sqrt(3) times that: sqrt(18) e = 6.5e-5 rad (measured: 3.8e-5 at most).
CYCLES5_SMOOTH_NORMAL = math.sqrt(18.0) * 0.5 / 32767.0
FLOAT32_MAX = 3.4028234663852886e38
BACKENDS = ("cycles", "eevee", "bake", "export")
DEFAULT_OUT = os.path.join(classic_loader.ROOT, "out", "report", "stability.md")


@dataclass
class Result:
    case: str
    backend: str
    error: float = 0.0  # worst error
    tol: float = 0.0  # the tolerance where err / tol is largest
    ratio: float = 0.0  # max err / tol: <= 1 passes
    nan_inf: bool = False  # a NaN or infinity stored (in the image, the colours, the file)
    made_nan: int = 0  # NaNs made, counted before any guard
    made_inf: int = 0  # infinities made (renders: also samples the renderer dropped)
    overflow: int = 0  # values whose exact colour is beyond float32 (an infinity is right)
    unexplained: int = 0  # infinities made where the exact colour fits float32
    points: int = 0
    failure: str = ""  # an exception or a refusal, instead of figures
    skipped: str = ""  # why the backend does not apply
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)
    limit_ok: object = None  # a known limit (Case.limits): True when under its ceiling
    limit: str = ""  # what the ceiling check compared

    @property
    def ok(self) -> bool:
        if self.skipped:
            return True
        return (not self.failure and not self.nan_inf and self.made_ok
                and (self.ratio <= 1.0 or bool(self.limit_ok)))

    @property
    def made_ok(self) -> bool:
        """No NaN made, and infinities only where the exact colour is beyond float32."""
        return self.made_nan == 0 and self.unexplained == 0

    def cell(self) -> str:
        if self.skipped:
            return "n/a"
        if self.failure:
            return f"**fails**: {self.failure[:70]}"
        mark = "ok" if self.ratio <= 1.0 else f"**over** (x{self.ratio:.3g})"
        if self.ratio > 1.0 and self.limit_ok is not None:
            mark += (", known limit held: " if self.limit_ok else
                     ", **known limit exceeded**: ") + self.limit
        nan = "**NaN/Inf**" if self.nan_inf else "finite"
        if not self.made_ok:
            nan += f", **made {self.made_nan} NaN, {self.unexplained} inf**"
        elif self.made_inf:
            nan += f" ({self.made_inf} inf made where the exact value is beyond float32)"
        return f"{self.error:.2g} / {self.tol:.2g} {mark}, {nan}"


# --- the float64 reference at the pixels, and its perturbations ------------------------------

def pixel_hits(state, meshes):
    """What the reference renderer knows at every covered pixel (pixel mode)."""
    import numpy as np

    from classic_shading.addon.lighting import reference

    tri, bary, D, corners = reference.cast(state.camera, meshes)
    hit = tri >= 0
    normals = np.concatenate([m.normals for m in meshes])
    names, mat_of_tri = reference.material_indices(meshes)
    t, b, d = tri[hit], bary[hit], D[hit]
    P, n, backfacing = reference.surface_points(t, b, d, corners, normals)
    position = np.zeros(tri.shape + (3,))
    position[hit] = P
    rr = reference.RenderResult(np.zeros(tri.shape + (3,)), hit, tri, bary, position)
    mats = mat_of_tri[t]
    mat_names = [names[i] if i >= 0 else None for i in mats]
    return dict(hit=hit, P=P, n=n, v=-d, backfacing=backfacing, material=mat_names,
                result=rr)


def shade_pixels(state, hits, P, n, v, raw=False):
    """The float64 colour at the pixel hits; ``raw``: without the clamp and the HDR limit
    (what the trees compute before their guards)."""
    import numpy as np

    from classic_shading.addon.lighting.backend import NumpyBackend
    from classic_shading.addon.lighting.equation import Surface, shade
    from classic_shading.addon.lighting.reference import shade_finished

    B = NumpyBackend(state, np.float64)
    out = np.zeros((len(P), 3))
    by_name = {m.name: m for m in state.materials}
    names = np.asarray([m or "" for m in hits["material"]], dtype=object)
    for name in sorted(set(names) - {""}):
        if name not in by_name:
            continue
        sel = names == name
        surface = Surface(P=P[sel], n=n[sel], v=v[sel], backfacing=hits["backfacing"][sel])
        if raw:
            primary, secondary = shade(B, state, by_name[name], surface)
            c = primary if secondary is None else B.add(primary, secondary)
        else:
            c = shade_finished(B, state, by_name[name], surface)
        out[sel] = np.broadcast_to(np.asarray(c, dtype=np.float64), (int(sel.sum()), 3))
    return out


def _scaled(color, f):
    return tuple(float(c) * f for c in color[:3]) + tuple(color[3:])


def state_perturbations(state, origin):
    """(label, state') with one input moved by its float32 representation error."""
    import numpy as np

    out = []

    def add(label, mutate):
        for sign in (1.0, -1.0):
            s = copy.deepcopy(state)
            mutate(s, sign)
            out.append((label, s))

    for li, light in enumerate(state.lights):
        if light.type == "DIRECTIONAL":
            for k in range(3):
                def m(s, sign, li=li, k=k):
                    d = list(s.lights[li].direction)
                    d[k] += sign * U * max(1.0, float(np.linalg.norm(d)))
                    s.lights[li].direction = tuple(d)
                add(f"{light.name} direction[{k}]", m)
        else:
            L = np.asarray(light.position, dtype=np.float64)
            dL = U * max(float(np.linalg.norm(L - origin)), 1e-30)
            for k in range(3):
                def m(s, sign, li=li, k=k, dL=dL):
                    p = list(s.lights[li].position)
                    p[k] += sign * dL
                    s.lights[li].position = tuple(p)
                add(f"{light.name} position[{k}]", m)
            for key in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
                if getattr(light, key) > 0:
                    def m(s, sign, li=li, key=key):
                        setattr(s.lights[li], key, getattr(s.lights[li], key) * (1 + sign * U))
                    add(f"{light.name} {key}", m)
        if light.type == "SPOT" and light.spot_cutoff != 180.0:
            for k in range(3):
                def m(s, sign, li=li, k=k):
                    d = list(s.lights[li].spot_direction)
                    d[k] += sign * U * float(np.linalg.norm(d))
                    s.lights[li].spot_direction = tuple(d)
                add(f"{light.name} spot_direction[{k}]", m)
            # the input is the float32 spot size (OpenGL's cutoff angle): relative u on the
            # angle moves the cosine by u theta sin(theta); its own float32 rounding (u) is
            # the cone test's weakness, not the problem's, and is deliberately not allowed
            theta = math.radians(light.spot_cutoff)
            dcos = U * theta * math.sin(theta)

            def m(s, sign, li=li, dcos=dcos, theta=theta):
                c = min(max(math.cos(theta) + sign * dcos, -1.0), 1.0)
                s.lights[li].spot_cutoff = math.degrees(math.acos(c))
            add(f"{light.name} cos cutoff", m)
            if light.spot_exponent > 0:
                def m(s, sign, li=li):
                    s.lights[li].spot_exponent *= 1 + sign * U
                add(f"{light.name} spot exponent", m)

        def m(s, sign, li=li):
            x = s.lights[li]
            f = 1 + sign * U
            x.ambient, x.diffuse, x.specular = (_scaled(x.ambient, f), _scaled(x.diffuse, f),
                                                _scaled(x.specular, f))
        add(f"{light.name} colours", m)
    for mi, mat in enumerate(state.materials):
        def m(s, sign, mi=mi):
            x = s.materials[mi]
            f = 1 + sign * U
            x.emission, x.ambient = _scaled(x.emission, f), _scaled(x.ambient, f)
            x.diffuse, x.specular = _scaled(x.diffuse, f), _scaled(x.specular, f)
        add(f"{mat.name} colours", m)
        if mat.shininess > 0:
            def m(s, sign, mi=mi):
                s.materials[mi].shininess *= 1 + sign * U
            add(f"{mat.name} shininess", m)

    def m(s, sign):
        s.light_model.ambient = _scaled(s.light_model.ambient, 1 + sign * U)
    add("scene ambient", m)
    if state.camera is not None and not state.light_model.local_viewer:
        for k in range(3):
            def m(s, sign, k=k):
                M = [list(r) for r in s.camera.matrix_world]
                M[k][2] += sign * U
                s.camera = replace(s.camera, matrix_world=tuple(tuple(r) for r in M))
            add(f"camera axis[{k}]", m)
    return out


def tolerance(f, state, P, n, v, dP, dn, dv, origin):
    """Per point and channel: SAFETY * (sum over inputs of the largest change of the float64
    result when that input moves by its float32 error) + FLOOR max(1, |result|).

    ``f(state, P, n, v)`` is the float64 evaluation; dP (N, 1) absolute, dn and dv scalars."""
    import numpy as np

    ref = f(state, P, n, v)
    total = np.zeros_like(ref)
    pending = {}
    for label, s in state_perturbations(state, origin):
        change = np.abs(f(s, P, n, v) - ref)
        pending[label] = np.maximum(pending.get(label, 0.0), change)
    for name, arr, delta in (("P", P, dP), ("n", n, dn), ("v", v, dv)):
        if arr is None or np.all(np.asarray(delta) == 0):
            continue
        for k in range(3):
            worst = 0.0
            for sign in (1.0, -1.0):
                moved = arr.copy()
                moved[:, k] += sign * (delta[:, 0] if np.ndim(delta) else delta)
                if name != "P":  # a direction: turned by delta, still of unit length
                    length = np.linalg.norm(moved, axis=1, keepdims=True)
                    moved = np.where(length > 0, moved / np.where(length > 0, length, 1), 0)
                args = {"P": P, "n": n, "v": v}
                args[name] = moved
                worst = np.maximum(worst, np.abs(f(state, args["P"], args["n"], args["v"]) - ref))
            pending[f"{name}[{k}]"] = worst
    for change in pending.values():
        total += np.nan_to_num(change, nan=np.inf)
    with np.errstate(over="ignore", invalid="ignore"):
        return ref, SAFETY * total + FLOOR * np.maximum(1.0, np.abs(ref))


def _figures(res: Result, got, ref, tol, mask=None):
    import numpy as np

    got = np.asarray(got, dtype=np.float64)
    if mask is not None:
        got, ref, tol = got[mask], ref[mask], tol[mask]
    res.points = int(got.shape[0])
    if got.size == 0:
        return res
    with np.errstate(invalid="ignore", over="ignore"):
        err = np.abs(got - ref)
        err[~np.isfinite(err)] = np.inf
        ratio = np.where(tol > 0, err / tol, np.where(err > 0, np.inf, 0.0))
    at = np.unravel_index(int(np.argmax(err)), err.shape)
    res.extra["over"] = (ratio > 1.0).reshape(len(ratio), -1).any(axis=1)  # per point
    res.error = float(err[at])
    res.tol = float(tol[at])
    res.ratio = float(ratio.max())
    return res


# --- the backends ---------------------------------------------------------------------------

def _gathered(scene, case):
    from classic_shading.addon.scene import gather

    g = gather.gather(scene)
    if case.edit_state is not None:
        g.state = case.edit_state(g.state)
        g.state.validate()
    return g


def _meshes(scene):
    import bpy

    from classic_shading.addon.scene import gather_mesh

    return gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())


@contextlib.contextmanager
def guards_off():
    """Trees built without their clamp and HDR limit (``equation.finish``), so that a render
    shows the NaN and infinities a tree makes before its guards would store them as
    finite values."""
    from classic_shading.addon.lighting import equation
    from classic_shading.addon.trees import material_builder

    def unguarded(B, state, material, surface, full=False, fragment=None, lights=None,
                  switches=None):  # the stability cases have no texture and no fog
        primary, secondary = equation.shade(B, state, material, surface, full=full,
                                            lights=lights, switches=switches)
        return primary if secondary is None else B.add(primary, secondary)

    saved = material_builder.lit_color
    material_builder.lit_color = unguarded
    try:
        yield
    finally:
        material_builder.lit_color = saved


def overflows(values):
    """How many exact (float64) values are beyond float32's largest number."""
    import numpy as np

    with np.errstate(invalid="ignore"):
        return int(np.count_nonzero(np.abs(np.asarray(values, np.float64)) > FLOAT32_MAX))


def run_render(case, scene, engine):
    """Per-pixel material rendered by ``engine`` against the reference at its sample point."""
    import bpy

    import numpy as np

    from classic_shading.addon.refresh import update
    from harness import measure

    res = Result(case.name, engine)
    if not case.renders:
        res.skipped = case.why_no_render
        return res
    start = time.perf_counter()
    try:
        update.update_materials(scene)
        image = measure.render_exr(scene, engine=engine)
    except Exception as exc:  # a refusal (StateError) is a result too
        res.failure = f"{type(exc).__name__}: {exc}"
        return res
    res.nan_inf = bool(not np.isfinite(image).all())
    try:  # the same trees without their guards: what they make before a guard hides it
        with guards_off():
            update.update_materials(scene)
        raw_image = measure.render_exr(scene, engine=engine)
    except Exception as exc:
        res.failure = f"unguarded render: {type(exc).__name__}: {exc}"
        return res
    g = _gathered(scene, case)
    state = g.state
    offset = measure.cycles_sample_offset() if engine == "cycles" else (0.0, 0.0)
    if offset != (0.0, 0.0):
        cam = state.camera
        left, right, bottom, top = cam.frame
        w, h = cam.resolution
        sx, sy = offset[0] * (right - left) / w, -offset[1] * (top - bottom) / h
        state.camera = replace(cam, frame=(left + sx, right + sx, bottom + sy, top + sy))
    hits = pixel_hits(state, _meshes(scene))
    C = np.asarray(state.camera.location, dtype=np.float64)
    P, n, v = hits["P"], hits["n"], hits["v"]
    dP = U * (np.linalg.norm(P, axis=1, keepdims=True)
              + np.linalg.norm(P - C, axis=1, keepdims=True))
    dn = U
    if case.world_positions:
        # the problem itself (the same picture as at the origin): what the bake achieves; the
        # renderers' own world-space float32 positions are a known limit, held under a
        # ceiling (stability_cases.Case.limits), their first-order effect reported
        world = dP
        dP = U * np.linalg.norm(P - C, axis=1, keepdims=True)
    if engine == "eevee":
        dn = EEVEE_NORMAL
        dP = EEVEE_POSITION_ROUNDINGS * dP
        if case.world_positions:
            world = EEVEE_POSITION_ROUNDINGS * world
    elif case.smooth and bpy.app.version >= (5, 0, 0):
        dn = CYCLES5_SMOOTH_NORMAL

    def f(s, P_, n_, v_):
        return shade_pixels(s, hits, P_, n_, v_)

    ref, tol = tolerance(f, state, P, n, v, dP, dn, U, C)
    if engine == "eevee":
        tol = tol + EEVEE_HALF * np.abs(ref) + np.maximum(np.abs(ref) - EEVEE_HALF_MAX, 0.0)
    rr = hits["result"]
    keep = rr.interior() if case.mask == "interior" else rr.triangle_interior()
    covered = image[..., 3] > 0.999
    sel = (keep & covered)[hits["hit"]]
    got = image[..., :3][hits["hit"]]
    # per value: NaN; an infinity, or one Cycles dropped (it writes 0 for a colour component
    # that is not finite: a 0, on a compared pixel, where the exact value is farther from 0
    # than the tolerance there and than 1e-6, which no render within its tolerance gives);
    # allowed only where the exact value overflows float32
    raw = raw_image[..., :3][hits["hit"]].astype(np.float64)
    exact = shade_pixels(state, hits, P, n, v, raw=True)
    with np.errstate(invalid="ignore"):
        nan = np.isnan(raw)
        made = np.isinf(raw) | ((raw == 0) & sel[:, None]
                                & (np.abs(exact) > np.maximum(tol, 1e-6)))
        over = np.abs(exact) > FLOAT32_MAX
    res.made_nan, res.made_inf = int(nan.sum()), int(made.sum())
    res.overflow, res.unexplained = int(over.sum()), int((made & ~over).sum())
    _figures(res, got, ref, tol, sel)
    if case.world_positions:  # the first-order effect of the renderer's own positions
        _, tol_world = tolerance(f, state, P, n, v, world, dn, U, C)
        w = _figures(Result(case.name, engine), got, ref, tol_world, sel)
        res.extra["world_ratio"] = w.ratio
    res.seconds = time.perf_counter() - start
    res.extra["coverage"] = int(covered.sum())
    return res


def bake_inputs(state, meshes, case):
    """(material, P, n) the bake lights: every triangle corner of the scene, every point the
    camera sees (with its interpolated normal: the stiff spots are there), and the case's own
    extra points (exactly at a light and the like)."""
    import numpy as np

    groups = {}
    for m in meshes:
        for index, name in enumerate(m.material_names):
            sel = m.material == index
            if sel.any():
                groups.setdefault(name, []).append((m.corners[sel].reshape(-1, 3),
                                                    m.normals[sel].reshape(-1, 3)))
    if state.camera is not None and meshes:
        hits = pixel_hits(state, meshes)
        names = np.asarray([x or "" for x in hits["material"]], dtype=object)
        for name in sorted(set(names) - {""}):
            sel = names == name
            groups.setdefault(name, []).append((hits["P"][sel], hits["n"][sel]))
    if case.extra_points is not None:
        for name, P, n in case.extra_points(state):
            groups.setdefault(name, []).append((np.asarray(P, float), np.asarray(n, float)))
    out = []
    for mat in state.materials:
        if mat.name in groups:
            P = np.concatenate([p for p, _ in groups[mat.name]])
            n = np.concatenate([q for _, q in groups[mat.name]])
            out.append((mat, P, n))
    return out


def run_bake(case, scene):
    """The float32 numpy bake against the float64 one, on the same points."""
    import numpy as np

    from classic_shading.addon.lighting.backend import NumpyBackend
    from classic_shading.addon.lighting.equation import Surface, shade
    from classic_shading.addon.lighting.nonfinite import NonFiniteWarning
    from classic_shading.addon.lighting.vertex_lighting import (
        combine,
        evaluate,
        light_points,
        view_vectors,
    )

    res = Result(case.name, "bake")
    start = time.perf_counter()
    try:
        state = _gathered(scene, case).state
    except Exception as exc:
        res.failure = f"{type(exc).__name__}: {exc}"
        return res
    C = np.asarray(state.camera.location, dtype=np.float64)
    worst = Result(case.name, "bake")
    made_nan = made_inf = overflow = 0
    over_angle = 0.0  # the largest angle from a spot's axis of a point over its tolerance
    lm = state.light_model
    for mat, P, n in bake_inputs(state, _meshes(scene), case):
        with np.errstate(all="ignore"), warnings.catch_warnings():
            # counted here (PointColors.nonfinite) and asserted: not printed as well
            warnings.simplefilter("ignore", NonFiniteWarning)
            lit32 = light_points(state, mat, P, n, dtype=np.float32)
        made_nan += lit32.nonfinite.nan
        made_inf += lit32.nonfinite.inf
        v = view_vectors(state, P)
        # the exact colours the bake stores (each side, primary and secondary), unlimited
        B64 = NumpyBackend(state, np.float64)
        for normal in ([n, -n] if lm.two_side else [n]):
            for c in shade(B64, state, mat, Surface(P=P, n=normal, v=v)):
                if c is not None:
                    overflow += overflows(np.broadcast_to(np.asarray(c, np.float64), P.shape))
        got = combine(lit32, None, state.light_model.clamp)
        nan_inf = bool(not np.isfinite(got).all()) or any(
            a is not None and not np.isfinite(a).all()
            for a in (lit32.front, lit32.back, lit32.specular, lit32.back_specular))

        def f(s, P_, n_, v_, mat=mat):
            B = NumpyBackend(s, np.float64)
            m = s.material(mat.name)
            primary, secondary = evaluate(B, s, m, P_, n_, v_, s.light_model.clamp)
            out = primary if secondary is None else primary + secondary
            return np.clip(out, 0, 1) if s.light_model.clamp and secondary is not None else out

        dP = U * np.linalg.norm(P - C, axis=1, keepdims=True)
        ref, tol = tolerance(f, state, P, n, v, dP, U, U, C)
        r = _figures(Result(case.name, "bake"), got, ref, tol)
        angles = spot_angles(state, P[r.extra.get("over", np.zeros(len(P), bool))])
        over_angle = max(over_angle, float(angles.max()) if angles.size else 0.0)
        r.nan_inf = nan_inf
        points = worst.points + r.points
        if r.ratio >= worst.ratio or r.nan_inf:
            r.nan_inf = r.nan_inf or worst.nan_inf
            worst = r
        worst.nan_inf = worst.nan_inf or nan_inf
        worst.points = points
    worst.made_nan, worst.made_inf, worst.overflow = made_nan, made_inf, overflow
    worst.unexplained = max(made_inf - overflow, 0)  # totals: the bake counts per call
    worst.extra["over_spot_angle"] = over_angle
    worst.seconds = time.perf_counter() - start
    return worst


def spot_angles(state, P):
    """Per point, the smallest angle (radians) between a spot's axis and the direction from
    the spot to the point (none: an empty array or inf where the state has no cone)."""
    import numpy as np

    spots = [L for L in state.lights if L.has_cone]
    if not len(P):
        return np.zeros(0)
    if not spots:
        return np.full(len(P), np.inf)
    out = np.full(len(P), np.inf)
    for L in spots:
        d = np.asarray(P, float) - np.asarray(L.position, float)
        s = np.asarray(L.spot_direction, float) / np.linalg.norm(L.spot_direction)
        c = (d @ s) / np.maximum(np.linalg.norm(d, axis=1), 1e-300)
        out = np.minimum(out, np.arccos(np.clip(c, -1.0, 1.0)))
    return out


def limit_holds(case, r):
    """(whether ``r`` stays inside its case's known limit for its backend, what was checked);
    (None, "") when the case states no limit there."""
    limit = case.limits.get(r.backend)
    if limit is None:
        return None, ""
    if limit.error is not None:
        return r.error <= limit.error, f"error {r.error:.3g} <= ceiling {limit.error:g}"
    angle = r.extra.get("over_spot_angle", math.inf)
    return angle <= limit.cone, (f"every point over tolerance within {angle:.3g} rad of the "
                                 f"spot's axis <= ceiling {limit.cone:.3g} rad")


def _numbers(doc_value, state_value):
    a = [float(x) for x in doc_value]
    b = [float(x) for x in state_value]
    return list(zip(a, b))


def run_export(case, scene):
    """The JSON export: finite, re-imports, every number the float32 rounding of the state's."""
    import numpy as np

    from classic_shading.addon.files import gl_io
    from classic_shading.addon.lighting import gl_export, gl_import, gl_writers

    res = Result(case.name, "export")
    start = time.perf_counter()
    try:
        if case.edit_state is None:
            text, doc = gl_io.export_text(scene, "json")
            state = _gathered(scene, case).state
        else:
            g = _gathered(scene, case)
            state = g.state
            doc = gl_export.document(state, "world", "blender", gl_io.generator(), g.excluded,
                                     g.warnings)
            text = gl_writers.to_json(doc)

        def refuse(token):
            raise ValueError(f"JSON holds {token}")

        json.loads(text, parse_constant=refuse)
        gl_import.parse(text)
        c_text = gl_writers.to_c(doc, keep_strongest=True)
        glsl = gl_writers.WRITERS["glsl"](doc)
    except Exception as exc:
        res.failure = f"{type(exc).__name__}: {exc}"
        return res
    low = (c_text + glsl).lower()
    res.nan_inf = any(tok in low for tok in ("nan", "inf ", "inff", "infinity", "1.#inf"))
    pairs = []
    by_name = {light.name: light for light in state.lights}
    for e in doc["lights"]:
        light = by_name[e["name"]]
        for key in ("ambient", "diffuse", "specular"):
            pairs += _numbers(e[key], getattr(light, key))
        if light.type != "DIRECTIONAL":
            pairs += _numbers(e["position"][:3], light.position)
            pairs += _numbers([e["constant_attenuation"], e["linear_attenuation"],
                               e["quadratic_attenuation"]],
                              [light.constant_attenuation, light.linear_attenuation,
                               light.quadratic_attenuation])
        if light.has_cone:
            pairs += _numbers([e["spot_cutoff"]], [light.spot_cutoff])
            if light.spot_exponent <= gl_export.GL_MAX_EXPONENT:
                pairs += _numbers([e["spot_exponent"]], [light.spot_exponent])
    by_mat = {m.name: m for m in state.materials}
    for e in doc["materials"]:
        m = by_mat[e["name"]]
        for key in ("ambient", "diffuse", "specular", "emission"):
            pairs += _numbers(e[key], getattr(m, key))
        pairs += _numbers([e["shininess"]], [m.shininess])
    got = np.array([a for a, _ in pairs])
    want = np.array([b for _, b in pairs])
    res.nan_inf = res.nan_inf or not np.isfinite(got).all()
    res.made_nan = int(np.isnan(got).sum())  # the export has no guard: what it made is what
    res.made_inf = int(np.isinf(got).sum())  # it wrote (and the C, GLSL text is searched)
    tol = U * np.abs(want) + 1e-45
    _figures(res, got[:, None], want[:, None], tol[:, None])
    res.seconds = time.perf_counter() - start
    return res


def evaluate(case, backends=("cycles", "bake", "export"), resolution=(32, 32)):
    """Results of ``case`` on ``backends`` (a fresh scene for each render)."""
    results = []
    import bpy

    for backend in backends:
        scene = case.build(tuple(case.resolution or resolution))
        bpy.context.view_layer.update()  # the new objects take part in the render
        if backend in ("cycles", "eevee"):
            results.append(run_render(case, scene, backend))
        elif backend == "bake":
            results.append(run_bake(case, scene))
        elif backend == "export":
            results.append(run_export(case, scene))
        else:
            raise ValueError(f"unknown backend {backend!r}")
    for r in results:
        r.limit_ok, r.limit = limit_holds(case, r)
    return results


# --- the table ------------------------------------------------------------------------------

HEADERS = {"cycles": "Cycles per-pixel", "eevee": "EEVEE per-pixel", "bake": "numpy bake (float32)",
           "export": "export (JSON)"}


def markdown(rows, backends, title="Stability table"):
    import bpy

    lines = [f"## {title} (bpy {bpy.app.version_string})", "",
             "Each cell: worst error against the float64 reference / the tolerance at that "
             "pixel (point, number); `ok` when every pixel is within its own tolerance "
             "(else the largest error/tolerance); whether any NaN or infinity appeared "
             "(anywhere in the image, the colours, the file), and any NaN or infinity made "
             "before a guard (counted by the bake; a render without the trees' guards). "
             "Tolerances: "
             "scripts/scenes/stability_cases.py.", "",
             "| case | stresses | " + " | ".join(HEADERS[b] for b in backends) + " |",
             "|---|---|" + "---|" * len(backends)]
    for case, results in rows:
        cells = {r.backend: r.cell() for r in results}
        lines.append(f"| {case.name} | {case.stresses} | "
                     + " | ".join(cells.get(b, "n/a") for b in backends) + " |")
    bad = [(c.name, r.backend) for c, rs in rows for r in rs if not r.ok]
    nan = [(c.name, r.backend) for c, rs in rows for r in rs if r.nan_inf]
    made = sum(r.made_nan + r.made_inf for _, rs in rows for r in rs)
    lines += ["", f"{len(rows)} cases, {sum(len(rs) for _, rs in rows)} evaluations; outside "
              f"tolerance or failed: {len(bad)}; with NaN/Inf stored: {len(nan)}; NaN and "
              f"infinities made before the guards: {made} (allowed: infinities where the "
              "exact value is beyond float32)."]
    if bad:
        lines.append("Outside: " + "; ".join(f"{c} ({b})" for c, b in bad) + ".")
    return "\n".join(lines) + "\n"


def parse(argv):
    p = classic_loader.ArgumentParser(prog="stability.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--eevee", action="store_true",
                   help="also render the few EEVEE cases (slow shader compiles)")
    p.add_argument("--eevee-all", action="store_true",
                   help="EEVEE for every case (2 to 4 minutes more)")
    p.add_argument("--case", action="append", default=[], metavar="NAME",
                   help="only this case (repeatable); --list shows the names")
    p.add_argument("--backend", action="append", choices=BACKENDS, default=[],
                   help="only this backend (repeatable)")
    p.add_argument("--resolution", nargs=2, type=int, default=(32, 32), metavar=("W", "H"))
    p.add_argument("--out", default=DEFAULT_OUT, help="Markdown file to write "
                   "(default out/report/stability.md)")
    p.add_argument("--title", default="Stability table", help="the table's heading")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    args = p.parse_args(argv)
    if min(args.resolution) < 4:
        p.error("--resolution must be at least 4 x 4")
    return args


def main(argv=None):
    args = parse(classic_loader.script_args(argv))
    out = classic_loader.check_output(args.out, "stability.py")  # before any work
    classic_loader.ensure_registered()
    from scenes import stability_cases

    cases = stability_cases.all_cases()
    if args.list:
        for case in cases:
            print(f"{case.name}: {case.stresses}")
        return
    if args.case:
        names = {c.name for c in cases}
        unknown = [n for n in args.case if n not in names]
        if unknown:
            raise SystemExit(f"stability.py: error: unknown case {unknown[0]!r} (see --list)")
        cases = [c for c in cases if c.name in args.case]
    backends = args.backend or ["cycles", "bake", "export"]
    if (args.eevee or args.eevee_all) and args.backend and "eevee" not in backends:
        raise SystemExit("stability.py: error: --eevee with --backend: add --backend eevee")
    if (args.eevee or args.eevee_all) and "eevee" not in backends:
        backends.insert(1, "eevee")
    backends = [b for b in BACKENDS if b in backends]
    rows = []
    start = time.perf_counter()
    for case in cases:
        wanted = [b for b in backends if b != "eevee" or args.eevee_all or case.eevee]
        results = evaluate(case, wanted, args.resolution)
        rows.append((case, results))
        print(f"{case.name}: " + "; ".join(f"{r.backend} {r.cell()}" for r in results),
              flush=True)
    table = markdown(rows, backends, args.title)
    table += f"\nRun time {time.perf_counter() - start:.0f} s at {args.resolution[0]}x" \
             f"{args.resolution[1]} px.\n"
    print(table)
    with classic_loader.atomic_output(out) as partial:
        with open(partial, "w", encoding="utf-8") as f:
            f.write(table)
    print(f"stability.py: wrote {out}")
    if any(not r.ok or r.nan_inf for _, rs in rows for r in rs):
        raise SystemExit(1)


if __name__ == "__main__":
    classic_loader.run_main(main)
