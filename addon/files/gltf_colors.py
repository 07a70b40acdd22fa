"""The colours a glTF export carries as COLOR_0: per face corner, as the scene renders them.

Gouraud materials take the scene's own bake (``classic_shading_gouraud`` and its specular and
back companions on the evaluated mesh: what the Classic Shading modifier or the numpy bake
wrote, what Blender renders); a material drawn otherwise is lit here per corner (Gouraud) or
per polygon (flat) by the numpy backend, the bake's own path (``light_points``). Then what
the renderer does per fragment is done per vertex where it is the same there: the back
colours for the back faces (two-sided lighting), the secondary colour added (separate
specular) and clamped. The alpha is the lit alpha: the colour material's per vertex
(``classic_shading_gouraud_alpha``'s rule) or the material's diffuse alpha.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..lighting import mesh_geometry as mg
from ..lighting.state import FLAT, GOURAUD, SEPARATE_SPECULAR_COLOR
from ..lighting.vertex_lighting import light_points
from ..refresh import bake


@dataclass
class CornerColors:
    """RGBA per corner (C, 4) float32 of the front faces, and of the back faces under
    two-sided lighting (None otherwise); ``clamped``: corners where the colour sum exceeded
    1 (separate specular), whose insides differ from OpenGL's by at most ``clamp_excess``."""

    front: np.ndarray
    back: np.ndarray | None
    clamped: int = 0
    clamp_excess: float = 0.0


def srgb_to_linear(v):
    """The sRGB transfer function's inverse (IEC 61966-2-1), for colour-managed engines."""
    v = np.asarray(v, dtype=np.float64)
    return np.where(v <= 0.04045, v / 12.92, ((np.maximum(v, 0.04045) + 0.055) / 1.055) ** 2.4)


def _attribute_per_corner(mesh, name, corner_vert):
    """A colour attribute of the evaluated mesh per corner (C, 4) (linear, a byte colour
    decoded as the renderers read it), or None."""
    attr = mesh.attributes.get(name)
    if attr is None or attr.domain not in ("POINT", "CORNER"):
        return None
    values = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", values)
    values = values.reshape(-1, 4)
    return values[corner_vert] if attr.domain == "POINT" else values


class _Sides:
    """front/back x primary/secondary per corner (C, 3) float32, filled slot by slot."""

    def __init__(self, C, two, separate):
        self.front = np.zeros((C, 3), np.float32)
        self.spec = np.zeros((C, 3), np.float32) if separate else None
        self.back = np.zeros((C, 3), np.float32) if two else None
        self.back_spec = np.zeros((C, 3), np.float32) if two and separate else None

    def put(self, sel, front, spec=None, back=None, back_spec=None):
        for out, value in ((self.front, front), (self.spec, spec), (self.back, back),
                           (self.back_spec, back_spec)):
            if out is not None and value is not None:
                out[sel] = value


def _baked(mesh, corner_vert, sides, sel):
    """The scene's Gouraud bake at the corners ``sel``; False where it is missing."""
    names = (bake.GOURAUD, bake.GOURAUD_SPECULAR, bake.GOURAUD_BACK, bake.GOURAUD_BACK_SPECULAR)
    wanted = (True, sides.spec is not None, sides.back is not None, sides.back_spec is not None)
    found = []
    for name, want in zip(names, wanted):
        values = _attribute_per_corner(mesh, name, corner_vert) if want else None
        if want and values is None:
            return False
        found.append(None if values is None else values[sel, :3])
    sides.put(sel, *found)
    return True


def _lit(state, material, P, n, label, lights, color):
    lit = light_points(state, material, P, n, dtype=np.float32, label=label, color=color,
                       lights=lights)
    return lit.front, lit.specular, lit.back, lit.back_specular


def corner_colors(obj, mesh, arrays, state, materials, modes, linear=False) -> CornerColors:
    """COLOR_0 per corner of ``obj`` (its evaluated ``mesh`` and ``arrays``) for the slots
    whose classic ``materials`` (state materials by slot; None: not classic) are drawn in
    ``modes`` (by slot: GOURAUD or FLAT). ``linear``: sRGB-decoded, for colour-managed
    engines; else the OpenGL values themselves."""
    poly = arrays.poly
    C = len(poly.corner_vert)
    lm = state.light_model
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR
    sides = _Sides(C, lm.two_side, separate)
    alpha = np.ones(C, np.float32)
    slots = max(len(materials), 1)
    corner_slot = np.clip(arrays.poly_material, 0, slots - 1)[poly.corner_poly]
    face_slot = np.clip(arrays.poly_material, 0, slots - 1)
    M = arrays.matrix_world
    world = mg.transform_points(M, poly.positions)
    lights = state.lights_reaching(obj.name)
    for slot, (material, mode) in enumerate(zip(materials, modes)):
        if material is None:
            continue
        sel = corner_slot == slot
        if not sel.any():
            continue
        label = f"{obj.name} / {material.name}"
        cn = mg.corner_normals_by(arrays, material.vertex_normals)
        cm = material.color_material
        vertex = None if cm is None else \
            _attribute_per_corner(mesh, cm.attribute, poly.corner_vert).astype(np.float64)
        colors = None if vertex is None else vertex[:, :3]
        alpha[sel] = material.diffuse[3]
        vertex_alpha = material.translucent and cm is not None and \
            cm.mode in ("AMBIENT_AND_DIFFUSE", "DIFFUSE")
        if vertex_alpha:  # the colour material's, clamped per vertex as lighting clamps it
            alpha[sel] = np.clip(vertex[sel, 3], 0, 1)
        if mode == GOURAUD:
            if material.mode == GOURAUD and _baked(mesh, poly.corner_vert, sides, sel):
                continue
            P = world[poly.corner_vert[sel]]
            n = mg.transform_normals(M, cn[sel])
            sides.put(sel, *_lit(state, material, P, n, label, lights,
                                 None if colors is None else colors[sel]))
        elif mode == FLAT:
            faces = face_slot == slot
            p, n = mg.flat_points(arrays, material.flat_rule, cn)
            face_color = None if colors is None else \
                mg.face_values(arrays, material.flat_rule, colors)[faces]
            lit = _lit(state, material, mg.transform_points(M, p[faces]),
                       mg.transform_normals(M, n[faces]), label, lights, face_color)
            index = np.full(len(poly.loop_start), -1)
            index[faces] = np.arange(int(faces.sum()))
            per_corner = index[poly.corner_poly[sel]]  # each corner takes its polygon's
            sides.put(sel, *(None if v is None else v[per_corner] for v in lit))
            if vertex_alpha:  # the polygon's, by its flat rule
                face_alpha = mg.face_values(arrays, material.flat_rule, vertex[:, 3:])
                alpha[sel] = np.clip(face_alpha[poly.corner_poly[sel], 0], 0, 1)
    front, clamped, excess = _sum(sides.front, sides.spec, lm.clamp)
    back = None
    if sides.back is not None:
        back, c2, e2 = _sum(sides.back, sides.back_spec, lm.clamp)
        clamped, excess = clamped + c2, max(excess, e2)
    out = [_rgba(c, alpha, linear) for c in (front, back)]
    return CornerColors(out[0], out[1], clamped, excess)


def _sum(primary, secondary, clamp):
    """OpenGL's colour sum per vertex: primary + secondary, clamped (section 3.9). Returns
    it, how many corners the clamp changed and by how much at most: inside those triangles
    OpenGL clamps the interpolated sum, which the vertices' clamped sum only approximates."""
    if secondary is None:
        return primary, 0, 0.0
    total = primary.astype(np.float64) + secondary
    if not clamp:
        return total.astype(np.float32), 0, 0.0
    over = np.clip(total - 1.0, 0.0, None).max(axis=1) if len(total) else np.zeros(0)
    return np.clip(total, 0.0, 1.0).astype(np.float32), int((over > 0).sum()), \
        float(over.max()) if len(over) else 0.0


def _rgba(rgb, alpha, linear):
    if rgb is None:
        return None
    out = np.empty((len(rgb), 4), np.float32)
    out[:, :3] = srgb_to_linear(np.clip(rgb, 0.0, None)) if linear else rgb
    out[:, 3] = alpha
    return np.nan_to_num(out, nan=0.0)  # light_points stores no NaN; none reaches a file
