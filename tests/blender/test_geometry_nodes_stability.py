"""The Classic Shading modifier on the stability suite's cases (scripts/scenes/stability_cases.py),
every material in Gouraud mode, every mesh subdivided (Simple, 4 levels: 289 points on a
plane, not its 4 corners), per stored vertex (or corner) against the float64 model.

Both the modifier and the numpy bake are float32 evaluations of the same equation on the
same evaluated mesh; the float64 evaluation (``light_points`` in float64, from the same
inputs) is the reference. The modifier must be as stable as the bake: its error may exceed
the bake's by the case-independent factor 4 (the two order their roundings differently,
about 20 operations each), or the arithmetic floor 64 u max(1, |ref|) (u = 2^-24, as in
scenes/stability_cases.py), whichever is larger; and no NaN or infinity in what it stores, ever
(what the float32 bake's guards stored instead of a NaN or infinity is counted and printed;
inside the tree nothing can count: its clamp to [0, 1] stores a NaN as 0, as the bake's does,
its HDR limit an infinity as +-1e37, as the bake's does, and a NaN as 1e37). Cases the state
edits after gathering (values Blender cannot hold) are the bake's alone: the modifier lights
the scene as Blender holds it.
"""

import warnings

import numpy as np
import pytest

from classic_shading.addon.lighting.equation import CONST_LIMIT
from classic_shading.addon.lighting.nonfinite import NonFinite, NonFiniteWarning
from classic_shading.addon.lighting.vertex_lighting import light_points
from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import bake
from classic_shading.addon.scene import gather, mesh_read
from scenes import stability_cases

U = 2.0 ** -24
CASES = [c for c in stability_cases.all_cases() if c.edit_state is None and c.renders]


def _inputs(arrays, domain):
    """Positions and normals where the modifier stored colours: vertices or corners."""
    if domain == "POINT":
        normals = np.zeros_like(arrays.poly.positions)
        normals[arrays.poly.corner_vert] = arrays.corner_normals
        return arrays.poly.positions, normals
    return arrays.poly.positions[arrays.poly.corner_vert], arrays.corner_normals


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_modifier_as_stable_as_the_bake(bpy_clean, case):
    bpy = bpy_clean
    scene = case.build((32, 32))
    for obj in scene.objects:  # more points than a plane's 4 corners: the stiff spots between
        if obj.type == "MESH" and not obj.data.has_custom_normals:  # (those: as they are)
            sub = obj.modifiers.new("Simple", "SUBSURF")
            sub.subdivision_type, sub.levels, sub.render_levels = "SIMPLE", 4, 4
    for mat in bpy.data.materials:
        if mat.classic_shading.use:
            mat.classic_shading.mode = "GOURAUD"
    bpy.ops.classic_shading.update_materials()
    dg = bpy.context.evaluated_depsgraph_get()
    state = gather.gather(scene).state
    lit = [o for o in scene.objects if o.type == "MESH" and shading_modifier.ours(o)]
    left = [o.name for o in scene.objects if o.type == "MESH" and not shading_modifier.ours(o)]
    worst, worst_bake, seen, made = 0.0, 0.0, 0, NonFinite()
    for obj in lit:
        mesh = obj.evaluated_get(dg).data
        attr = mesh.attributes[bake.GOURAUD]
        got = np.empty(len(attr.data) * 4, np.float32)
        attr.data.foreach_get("color", got)
        got = got.reshape(-1, 4)[:, :3]
        assert np.isfinite(got).all(), (case.name, obj.name)
        arrays = mesh_read.read_evaluated(obj, dg)
        P, n = _inputs(arrays, attr.domain)
        material = state.material(obj.material_slots[0].material.name)
        ref64 = light_points(state, material, P, n, dtype=np.float64,
                             matrix=arrays.matrix_world)
        ref = ref64.front
        with warnings.catch_warnings():  # what the float32 bake makes is counted, asserted below
            warnings.simplefilter("ignore", NonFiniteWarning)
            lit32 = light_points(state, material, P.astype(np.float32), n.astype(np.float32),
                                 dtype=np.float32, matrix=arrays.matrix_world)
        b32 = lit32.front
        # no NaN; an infinity only where the exact colour is beyond float32, which float64
        # holds at the HDR limit (1e37): at most one per such component
        at_limit = sum(int(np.count_nonzero(np.abs(a) >= CONST_LIMIT * (1 - 1e-6)))
                       for a in (ref64.front, ref64.back, ref64.specular, ref64.back_specular)
                       if a is not None)
        assert lit32.nonfinite.nan == 0, (case.name, lit32.nonfinite)
        assert lit32.nonfinite.inf <= at_limit, (case.name, lit32.nonfinite, at_limit)
        made = made + lit32.nonfinite
        scale = np.maximum(1.0, np.abs(ref))
        err = np.abs(got - ref) / scale
        err_bake = np.abs(b32 - ref) / scale
        assert err.max() <= max(4.0 * err_bake.max(), 64 * U), (
            case.name, obj.name, float(err.max()), float(err_bake.max()))
        worst, worst_bake = max(worst, float(err.max())), max(worst_bake, float(err_bake.max()))
        seen += len(got)
    print(f"\n{case.name}: {seen} points, modifier {worst:.2g}, numpy bake {worst_bake:.2g} "
          f"(relative to max(1, |ref|)); the float32 bake's guards stored {made}; left to the "
          f"numpy bake: {left or 'none'}")
    assert lit or left
