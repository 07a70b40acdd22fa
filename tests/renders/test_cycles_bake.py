"""Cycles' own bake (``object.bake`` EMIT to a colour attribute) of the per-pixel tree agrees
with our Gouraud bake at the vertices: the agreement scripts/bench.py reports at 1M vertices,
held here on a small grid under the bound bench.py shows beside it."""

import numpy as np

import bench
from figures import hold


def test_cycles_bake_agrees_with_ours(bpy_clean, monkeypatch):
    bpy = bpy_clean
    from classic_shading.addon.modifier import shading_modifier
    from classic_shading.addon.refresh import bake
    from harness import render_setup

    scene, obj, mat, _ = bench.build_scene(64)  # 4,096 vertices, 8 attenuated point lights
    with monkeypatch.context() as patch:  # no modifier's job: our numpy bake writes the
        patch.setattr(shading_modifier, "plan", lambda *a, **k: None)  # colours on the mesh
        bpy.ops.classic_shading.update_materials()
    ours, domain = bench.read_colors(obj.data, bake.GOURAUD)
    mat.classic_shading.mode = "PIXEL"
    bpy.ops.classic_shading.update_materials()
    render_setup.configure(scene, "cycles", None, 1, exr=True)
    scene.render.bake.target = "VERTEX_COLORS"
    mesh = obj.data
    attr = mesh.color_attributes.new(bench.CYCLES_ATTRIBUTE, "FLOAT_COLOR", "POINT")
    mesh.color_attributes.active_color = attr
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    assert bpy.ops.object.bake(type="EMIT", target="VERTEX_COLORS") == {"FINISHED"}
    theirs, _ = bench.read_colors(mesh, bench.CYCLES_ATTRIBUTE)
    if domain == "CORNER":
        corner_vert = np.empty(len(mesh.loops), dtype=np.int32)
        mesh.loops.foreach_get("vertex_index", corner_vert)
        theirs = theirs[corner_vert]
    assert np.isfinite(theirs).all() and ours[:, :3].max() > 0.3  # lit, not black
    diff = np.abs(ours[:, :3] - theirs[:, :3]).max()
    print(f"\nCycles' bake vs ours, {len(mesh.vertices)} vertices, {domain}: max {diff:.3g}")
    hold("bake.vs_cycles_bake", diff, bench.CYCLES_BAKE_BOUND,
         "Cycles' own bake (EMIT to a colour attribute) of the per-pixel tree against our "
         "Gouraud bake, at the vertices of a curved 64x64 grid under 8 attenuated point lights:"
         " max abs difference (a measured ceiling)")
