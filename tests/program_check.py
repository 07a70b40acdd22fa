"""What the program-form tests share: a scene's program form (what the export writes, made by
``gl_program_io.export_program``) drawn in Mesa by a GL program
(``scripts/_gl_program_replay.py``), its float64 reference (``lighting.reference``), and the
pixels where the two can be compared: off triangle edges (every neighbour on the same
triangle, layers behind a cut-out or blended surface included) and, textured, off texel
boundaries (where a sub-pixel shift changes the texel taken: no measure of the arithmetic)."""

from __future__ import annotations

from dataclasses import dataclass

import gl_offscreen  # noqa: F401  (first: it picks PyOpenGL's platform)

import numpy as np

import _gl_program_replay as gl_program_replay
import gl_replay
from classic_shading.addon.files import gl_program_io
from classic_shading.addon.lighting import gl_import, gl_writers, reference, texturing
from harness import measure

VERSIONS = ("120", "300es")


def exported(scene, version):
    """(program, document) of ``scene`` as a GL program reads them: the export's program
    in GLSL ``version`` and its JSON document parsed back, its textures' codes attached."""
    program, doc, textures = gl_program_io.export_program(scene, version)
    parsed = gl_import.parse(gl_writers.to_json(doc))
    parsed["_textures"] = textures
    return program, parsed


def drawn(scene, version, mode=None, info=None):
    """The float framebuffer of ``scene`` drawn through its program form in Mesa (each
    material in its own mode, or every one in ``mode``: "pixel", "gouraud", "flat"), and
    the document it was drawn with."""
    program, doc = exported(scene, version)
    w, h = doc["camera"]["resolution"]
    draws = gl_replay.scene_draws(scene, doc, mode)
    return gl_program_replay.replay(doc, program, draws, w, h, mode, info), doc


def traced(scene, mode=None):
    """The float64 reference of ``scene`` (every material in ``mode``, or its own) and the
    pixels it can be compared at: off triangle edges and texel boundaries."""
    state, meshes = measure.traced(scene)
    result = reference.render(state, meshes, mode=None if mode is None else mode.upper())
    usable = result.triangle_interior()
    names, mat_of_tri = reference.material_indices(meshes)
    by_name = {m.name: m for m in state.materials}
    if any(m.texture is not None for m in state.materials):
        uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((len(m.corners), 3, 2))
                              for m in meshes])
        hit = result.mask
        tri = result.triangle[hit]
        uv = np.einsum("pk,pki->pi", result.bary[hit], uvs[tri])
        near = np.zeros(len(tri), bool)
        for index in np.unique(mat_of_tri[tri]):
            material = by_name.get(names[index]) if index >= 0 else None
            if material is None or material.texture is None:
                continue
            sel = mat_of_tri[tri] == index
            near[sel] = texturing.near_texel_boundary(material.texture, uv[sel])
        boundary = np.zeros_like(usable)
        boundary[hit] = near
        usable &= ~boundary
    return result, usable


@dataclass
class Figures:
    """The worst error of a drawing against its reference over ``pixels`` compared, relative
    above 1 (an HDR colour): |got - ref| / max(1, |ref|)."""

    worst: float
    pixels: int

    def __str__(self):
        return f"max {self.worst:.3g} over {self.pixels} px"


def error(image, ref, usable):
    sel = usable & (image[..., 3] > 0)
    got = np.asarray(image[..., :3], np.float64)[sel]
    want = ref.color[sel]
    with np.errstate(invalid="ignore", over="ignore"):
        d = np.abs(got - want) / np.maximum(1.0, np.abs(want))
    d[~np.isfinite(d)] = np.inf
    return Figures(float(d.max()) if d.size else 0.0, int(sel.sum()))


def in_codes(image):
    """The 8-bit codes an 8-bit framebuffer would hold (round to nearest)."""
    return np.round(np.clip(np.asarray(image, np.float64), 0.0, 1.0) * 255.0)


def against_fixed_function(scene, image, doc, usable):
    """Codes of the program's ``image`` against fixed-function Mesa's replay of the same
    document (each material in its own mode) at the ``usable`` pixels both cover: the
    largest difference in 8-bit codes, and the pixels compared."""
    w, h = doc["camera"]["resolution"]
    fixed = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h)
    sel = usable & (fixed[..., 3] > 0) & (image[..., 3] > 0)
    return float(np.abs(in_codes(image[..., :3]) - in_codes(fixed[..., :3]))[sel].max()), \
        int(sel.sum())


def raster(camera, points):
    """Raster coordinates (x right, y down, pixels) of world ``points`` (..., 3)."""
    M = np.asarray(camera.matrix_world, np.float64)
    p = (np.asarray(points, np.float64) - M[:3, 3]) @ M[:3, :3]  # camera-local
    left, right, bottom, top = camera.frame
    u, v = (p[..., 0], p[..., 1]) if camera.ortho else (p[..., 0] / -p[..., 2],
                                                        p[..., 1] / -p[..., 2])
    w, h = camera.resolution
    return np.stack([(u - left) / (right - left) * w, (top - v) / (top - bottom) * h], -1)


def clear_of_edges(result, state, meshes, margin=0.1):
    """Pixels whose centre lies inside the triangle it hits, at least ``margin`` px from
    each of its edges: no rasterizer's rounding (llvmpipe snaps to 1/256 px) can give it to
    another triangle. Finer than ``triangle_interior``'s neighbours, for meshes whose
    triangles are a few pixels wide."""
    corners = np.concatenate([m.corners for m in meshes])
    hit = result.mask
    ys, xs = np.nonzero(hit)
    q = raster(state.camera, corners[result.triangle[hit]])  # (P, 3, 2)
    p = np.stack([xs + 0.5, ys + 0.5], -1)
    near = np.full(len(p), np.inf)
    for i in range(3):
        a, b = q[:, i], q[:, (i + 1) % 3]
        e = b - a
        length = np.maximum(np.hypot(e[:, 0], e[:, 1]), 1e-300)
        cross = e[:, 0] * (p[:, 1] - a[:, 1]) - e[:, 1] * (p[:, 0] - a[:, 0])
        near = np.minimum(near, np.abs(cross) / length)
    out = np.zeros_like(hit)
    out[hit] = near >= margin
    return out


def cone_edges(state, meshes, mode=None, delta=1e-6, tol=1e-4):
    """Pixels on a spot cone's edge within float32's reach: where moving every cone's cos
    cutoff by ``delta`` (16 float32 roundings of a cosine near 1) either way changes the
    reference by more than ``tol``. There the cone test -l.s >= cos(cutoff) is decided by
    how a renderer rounds l (a step: the stability suite's undecidable pixels), not by its
    arithmetic's accuracy."""
    import dataclasses
    import math

    from classic_shading.addon.lighting.equation import cos_cutoff

    mode = None if mode is None else mode.upper()
    if not any(light.has_cone for light in state.lights):
        return np.zeros(tuple(int(x) for x in state.camera.resolution[::-1]), bool)
    base = reference.render(state, meshes, mode=mode).color
    out = np.zeros(base.shape[:2], bool)
    for sign in (-1.0, 1.0):
        lights = [dataclasses.replace(light, spot_cutoff=math.degrees(math.acos(min(max(
            cos_cutoff(light.spot_cutoff) + sign * delta, -1.0), 1.0))))
            if light.has_cone else light for light in state.lights]
        moved = reference.render(dataclasses.replace(state, lights=lights), meshes, mode=mode)
        out |= np.abs(moved.color - base).max(axis=-1) > tol
    return out
