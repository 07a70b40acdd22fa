"""What the texture, colour-material and fog render tests share
(tests/renders/test_cycles_fragment.py, test_convert.py, test_eevee.py,
test_tree_keys_fragment.py): the tolerance at Cycles' sample point and the pixel masks off
texel boundaries and off the edges of what an alpha test cuts."""

import numpy as np

from classic_shading.addon.lighting import texturing
from harness import measure

# float32 through a longer program than the lighting alone (texture environment, colour sum,
# fog: about 12 more steps) and Cycles' bilinear filter on float32 UVs: a UV off by 1 ulp
# (6e-8) moves a linear texel by |dtexel| w 6e-8 <= 6 x 6e-8; 4 x the lighting's floor
SAMPLE_POINT_TOL = 4 * 2 * 64 * 2.0 ** -24  # 3.1e-5


# bpy 5.x per-pixel: Cycles stores smooth normals as 2 x 16-bit octahedral values, off by up
# to 6.5e-5 (scripts/stability.py), which the lighting turns into at most 6.5e-5 x
# (k_d I_d + n_shiny k_s I_s summed over the lights) = 6.5e-5 x (1.25 + 12 x 0.7) = 6.3e-4
# for fragment_scene's material and lights (texture and fog only scale it by <= 1)
NORMAL_5X = 6.5e-5 * (1.25 + 12 * 0.7)


def sample_point_tolerance(mode):
    import bpy

    if mode == "PIXEL" and bpy.app.version >= (5, 0, 0):
        return SAMPLE_POINT_TOL + NORMAL_5X
    return SAMPLE_POINT_TOL


def off_texel_boundaries(scene, result):
    """Pixels whose texture coordinate is not near a texel boundary (or centre line)."""
    import bpy

    from classic_shading.addon.scene import gather, gather_mesh

    keep = np.ones(result.mask.shape, bool)
    meshes = gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())
    state = gather.gather(scene).state
    offset = 0
    for mesh in meshes:
        T = len(mesh.corners)
        sel = result.mask & (result.triangle >= offset) & (result.triangle < offset + T)
        material = state.material(mesh.material_names[0])
        if material.texture is not None and sel.any():
            material.texture.texels = gather.texels_of(bpy.data.images[material.texture.image])
            t = result.triangle[sel] - offset
            uv = np.einsum("pk,pki->pi", result.bary[sel], mesh.uvs[t])
            near = texturing.near_texel_boundary(material.texture, uv)
            ys, xs = np.nonzero(sel)
            keep[ys[near], xs[near]] = False
        offset += T
    return keep


def layers_agree(scene, at_sample):
    """Pixels whose layers (what is seen through cut-outs and blends) stay the same a third
    of a pixel either way: off the edges of what the alpha test cuts, which a sub-pixel
    shift moves."""
    x, y = measure.cycles_sample_offset()
    keep = np.ones(at_sample.mask.shape, bool)
    for dx, dy in ((0.3, 0.0), (-0.3, 0.0), (0.0, 0.3), (0.0, -0.3)):
        moved = measure.reference_of(scene, (x + dx, y + dy)).layers
        k = min(moved.shape[2], at_sample.layers.shape[2])
        keep &= np.all(moved[..., :k] == at_sample.layers[..., :k], axis=2)
        for extra in (moved[..., k:], at_sample.layers[..., k:]):
            keep &= np.all(extra == -1, axis=2)
    return keep
