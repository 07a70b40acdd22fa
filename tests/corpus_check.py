"""What the corpus tests share: a corpus scene's Cycles render against the float64 reference
traced through Cycles' own sample point, over ``surface_mask``'s pixels.

Instances: the reference traces each instance the depsgraph draws as a real copy at its
place (its own ``matrix_world``), which is what OpenGL draws with its own modelview."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from classic_shading.addon.lighting import reference
from classic_shading.addon.lighting.metrics import ErrorFigures, figures
from classic_shading.addon.scene import gather_mesh
from classic_shading.addon.scene.mesh_read import arrays_of
from harness import measure
from harness.surface_mask import SurfaceMask, surface_mask


def instance_meshes(depsgraph):
    """Every mesh the depsgraph draws (objects, collection and Geometry Nodes instances) as
    a world-space triangle soup at the instance's own transform."""
    meshes = []
    for inst in depsgraph.object_instances:
        obj = inst.object  # evaluated: for a Geometry Nodes instance, the instanced mesh
        if obj.type != "MESH":
            continue
        arrays = arrays_of(obj.data, obj.original.name, inst.matrix_world)
        data = reference.mesh_data_of(
            arrays, [gather_mesh._settings(s.material) for s in obj.material_slots])
        if data is not None:
            meshes.append(data)
    return meshes


@dataclass
class Compared:
    label: str
    image: np.ndarray
    traced: reference.RenderResult
    mask: SurfaceMask
    figures: ErrorFigures
    camera: object  # the state's camera (moved to Cycles' sample point)
    keep: np.ndarray  # (H, W): the pixels compared (the mask's, drawn, no alpha tie)
    drawn: np.ndarray  # (H, W): covered and not cut out (gl_spec's alpha test)
    ties: np.ndarray  # (H, W): an alpha within Cycles' texture precision of the reference
    texture: np.ndarray  # (H, W, 3): what Cycles' texture lookup may add to the difference

    def __str__(self):
        cut = int((self.mask.keep & self.traced.mask & ~self.drawn).sum())
        return f"{self.label}: {self.figures}; {self.mask}" + (
            f"; cut by the alpha test {cut} px, alpha ties {int(self.ties.sum())}" if cut
            else "")


def against_reference(scene, label, instances=False):
    """Render ``scene`` in Cycles and trace the reference through Cycles' sample point;
    compared where Cycles draws and the reference's fragment is not cut out (an alpha test,
    by gl_spec), leaving out alphas within Cycles' texture precision of the test's
    reference (``tolerances.corpus_texture_allowance``)."""
    import bpy

    from tolerances import FLOAT32_FLOOR, corpus_texture_allowance

    image = measure.render_exr(scene)
    offset = measure.cycles_sample_offset()
    state, meshes = measure.traced(scene, offset)
    if instances:  # each as a real copy, its materials whether or not the original renders
        meshes = instance_meshes(bpy.context.evaluated_depsgraph_get())
        names = sorted({n for m in meshes for n in m.material_names})
        state, _ = measure.traced(scene, offset, [bpy.data.materials[n] for n in names])
    traced = reference.render(state, meshes)
    mask = surface_mask(traced, meshes, state.camera)
    looked = lookups(state, traced, meshes)
    texture = corpus_texture_allowance(looked, state.camera)
    ties = np.abs(looked.to_ref) <= texture[..., 3] + FLOAT32_FLOOR  # NaN (no test): False
    drawn = traced.mask & ~looked.cut
    keep = mask.keep & drawn & ~ties & (image[..., 3] > 0.999)
    result = Compared(f"{label} (bpy {bpy.app.version_string})", image, traced, mask,
                      figures(image, traced.color, keep), state.camera, keep, drawn, ties,
                      texture[..., :3])
    print(f"\nCORPUS {result}")
    assert np.isfinite(image).all()
    return result


def near_edges(traced, meshes, camera, within):
    """Covered pixels whose centre lies within ``within`` px of an edge of the triangle it
    hits (on the image): where a rasteriser that moves the edges by up to that much may
    give the pixel to the next triangle."""
    from classic_shading.addon.lighting.reference import _project

    hit = traced.mask
    ys, xs = np.nonzero(hit)
    corners = np.concatenate([m.corners for m in meshes])[traced.triangle[hit]]
    q = _project(camera, corners)  # (P, 3, 2) raster corners
    p = np.stack([xs + 0.5, ys + 0.5], -1)
    near = np.zeros(len(p), bool)
    for i in range(3):
        a, b = q[:, i], q[:, (i + 1) % 3]
        e = b - a
        length = np.maximum(np.linalg.norm(e, axis=-1), 1e-300)
        d = np.abs(e[:, 0] * (p[:, 1] - a[:, 1]) - e[:, 1] * (p[:, 0] - a[:, 0])) / length
        near |= d <= within
    out = np.zeros(hit.shape, bool)
    out[ys, xs] = near
    return out


@dataclass
class MesaCompared:
    label: str
    gl_image: np.ndarray
    expected: np.ndarray  # the reference at pixel centres, Mesa's rule where Mesa departs
    keep: np.ndarray
    departed: np.ndarray
    mask: SurfaceMask
    edges: int  # pixels left out for a triangle edge within Mesa's vertex snapping
    renderer: str
    cut: np.ndarray  # (H, W): fragments the alpha test discards (gl_spec, at pixel centres)
    ties: int  # pixels left out: an alpha within Mesa's texture precision of the reference
    texture: np.ndarray  # (H, W, 3): what Mesa's texture lookup may add to the difference

    @property
    def difference(self):
        return np.abs(self.gl_image[..., :3] - self.expected)[self.keep]

    def __str__(self):
        d = self.difference
        return (f"{self.label} ({self.renderer}): max {d.max():.3g} = {d.max() * 255:.4f}/255 "
                f"over {int(self.keep.sum())} px of {self.mask.covered} ({self.edges} near a "
                f"triangle edge left out; Mesa's shininess-0 rule on "
                f"{int((self.departed & self.keep).sum())}; cut by the alpha test "
                f"{int((self.cut & self.keep).sum())}, {self.ties} alpha ties left out)")


def against_mesa(scene, label):
    """Mesa's fixed-function OpenGL replaying the exported state (gl_replay, at pixel
    centres) against the float64 reference at the same centres, over ``surface_mask``'s
    pixels less those whose centre lies within Mesa's vertex snapping of an edge of its
    triangle (``tolerances.MESA_SNAP_PX``); where Mesa departs from the specification
    (tests/mesa_rules.py: shininess 0) the expected colour is Mesa's. A textured material's
    pixels may differ by Mesa's texture precision too (``texture``); an alpha-tested
    fragment whose alpha is within that of the test's reference is left out (a tie)."""
    import bpy

    import gl_replay
    import mesa_rules
    from classic_shading.addon.files import gl_io
    from classic_shading.addon.lighting import gl_import
    from tolerances import FLOAT32_FLOOR, MESA_SNAP_PX, corpus_mesa_texture_allowance

    text, _, textures = gl_io.export_bundle(scene)
    doc = gl_import.parse(text)
    w, h = doc["camera"]["resolution"]
    info = {}
    gl_image = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h, info,
                                textures=textures)
    state, meshes = measure.traced(scene)
    traced = reference.render(state, meshes)
    mask = surface_mask(traced, meshes, state.camera)
    looked = lookups(state, traced, meshes)
    expected, departed = mesa_rules.expected(traced, state, meshes, looked.cut)
    near = near_edges(traced, meshes, state.camera, MESA_SNAP_PX)
    texture = corpus_mesa_texture_allowance(looked)
    tie = np.abs(looked.to_ref) <= texture[..., 3] + FLOAT32_FLOOR  # NaN (no test): False
    result = MesaCompared(f"{label} (bpy {bpy.app.version_string})", gl_image, expected,
                          mask.keep & ~near & ~tie, departed, mask,
                          int((mask.keep & near).sum()), info["GL_RENDERER"], looked.cut,
                          int((mask.keep & ~near & tie).sum()), texture[..., :3])
    print(f"\nCORPUS MESA {result}")
    assert np.isfinite(gl_image).all()
    return result


# --- textures and the alpha test, from gl_spec alone ------------------------------------------

@dataclass
class Lookups:
    """Per covered pixel, what its texture lookup and alpha test are (gl_spec's sampling and
    texture environment at the hit's UV; no extension code); False, 0 or NaN on the pixels of
    materials without them."""

    textured: np.ndarray  # (H, W) bool
    gradient: np.ndarray  # (H, W, 4): per channel, the largest texel difference across u plus
    # the largest across v, among the texels around the lookup (a move of under half a texel
    # changes the filtered value by at most that much per texel moved)
    texels_per_px: np.ndarray  # (H, W): how many texels the next pixel is away
    size: np.ndarray  # (H, W): the texture's larger side, texels
    cut: np.ndarray  # (H, W) bool: the fragment's alpha fails its material's alpha test
    to_ref: np.ndarray  # (H, W): the fragment's alpha less the test's reference, NaN: no test


def _material_of(traced, meshes):
    """(H, W) the material name of each pixel's hit ("" for none)."""
    names = np.array([""] + [n for m in meshes for n in m.material_names], dtype=object)
    offsets = np.cumsum([0] + [len(m.material_names) for m in meshes[:-1]])
    material = np.concatenate([np.where(m.material >= 0, m.material + o, -1)
                               for m, o in zip(meshes, offsets)])
    return np.where(traced.mask, names[material[np.maximum(traced.triangle, 0)] + 1], "")


def _texel_gradient(texels, uv, wrap):
    """(P, 4): around each lookup at ``uv`` (P, 2), the largest difference of neighbouring
    texels across u plus across v, over the 4 x 4 texels about the bilinear cell."""
    h, w = texels.shape[:2]
    u, v = uv[:, 0], uv[:, 1]
    if wrap == "REPEAT":
        u, v = u - np.floor(u), v - np.floor(v)
    i0 = np.floor(u * w - 0.5).astype(int)[:, None] + np.arange(-1, 3)
    j0 = np.floor(v * h - 0.5).astype(int)[:, None] + np.arange(-1, 3)
    fix = (lambda i, n: i % n) if wrap == "REPEAT" else (lambda i, n: np.clip(i, 0, n - 1))
    block = texels[fix(j0, h)[:, :, None], fix(i0, w)[:, None, :]]  # (P, 4, 4, 4)
    across_u = np.abs(np.diff(block, axis=2)).max(axis=(1, 2))
    across_v = np.abs(np.diff(block, axis=1)).max(axis=(1, 2))
    return across_u + across_v


def _texels_per_px(uv_texels, sel):
    """(H, W): the largest L1 distance in texels from each pixel of ``sel`` to a 4-neighbour
    of ``sel`` (the largest of all where a pixel has none)."""
    from harness.surface_mask import _shift

    far = np.zeros(sel.shape)
    for dy, dx in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        other, there = _shift(uv_texels, dy, dx, 0.0), _shift(sel, dy, dx, False)
        step = np.abs(other - uv_texels).sum(-1)
        far = np.where(sel & there, np.maximum(far, step), far)
    alone = sel & (far == 0.0)
    far[alone] = far[sel].max() if sel.any() else 0.0
    return far


def lookups(state, traced, meshes):
    """The ``Lookups`` of ``traced`` (its state's texels loaded, as measure.traced does).
    Alpha: the diffuse alpha through the texture environment (gl_spec.texture_env); colour
    material's per-vertex alpha is not modelled here and is refused by name."""
    import gl_spec

    h, w = traced.mask.shape
    out = Lookups(np.zeros((h, w), bool), np.zeros((h, w, 4)), np.zeros((h, w)),
                  np.zeros((h, w)), np.zeros((h, w), bool), np.full((h, w), np.nan))
    which = _material_of(traced, meshes)
    uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((len(m.corners), 3, 2))
                          for m in meshes])
    for mat in state.materials:
        tex, test = mat.texture, mat.alpha_test
        if tex is None and test is None:
            continue
        if test is not None and mat.color_material is not None:
            raise ValueError(f"{mat.name}: the alpha test under colour material (a vertex "
                             "alpha) is not modelled here")
        sel = which == mat.name
        if not sel.any():
            continue
        alpha = np.full(int(sel.sum()), gl_spec.lit_alpha({"diffuse": mat.diffuse}))
        if tex is not None:
            uv = np.einsum("pk,pki->pi", traced.bary[sel], uvs[traced.triangle[sel]])
            texels = np.asarray(tex.texels, np.float64)
            cc = list(tex.env_color)
            alpha = np.array([gl_spec.texture_env(
                [0.0, 0.0, 0.0], a, gl_spec.sample(texels, s, t, tex.filter, tex.wrap),
                tex.env_mode, tex.format, cc)[1] for a, (s, t) in zip(alpha, uv)])
            th, tw = texels.shape[:2]
            out.textured |= sel
            out.gradient[sel] = _texel_gradient(texels, uv, tex.wrap)
            uv_texels = np.zeros((h, w, 2))
            uv_texels[sel] = uv * (tw, th)
            out.texels_per_px[sel] = _texels_per_px(uv_texels, sel)[sel]
            out.size[sel] = max(tw, th)
        if test is not None:
            out.to_ref[sel] = alpha - min(max(test.ref, 0.0), 1.0)
            out.cut[sel] = [not gl_spec.alpha_test(test.func, test.ref, a) for a in alpha]
    return out
