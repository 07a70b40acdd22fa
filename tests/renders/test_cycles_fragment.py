"""Textures, colour material and fog in Cycles against the float64 reference, in every mode.

One scene (scripts/scenes/builders.fragment_scene): ten grids, the five texture environments (with
nearest and linear filtering, repeat and clamp to edge, RGB and RGBA) and the five
colour-material modes, under a Point and a Sun with the separate specular colour (the colour
sum); rendered once per fog mode and shading mode (9 renders of 200x80, 1 sample).

Compared at Cycles' own sample point (the reference's rays moved by
``measure.cycles_sample_offset``), over pixels off triangle edges and off texel boundaries
(NEAREST: within 0.05 texel of a boundary the sub-pixel position decides the texel; LINEAR:
within 0.05 texel of a centre line, where the filter has a kink): what is left is float32
arithmetic, in the nodes and in the texture's filter.
"""

import numpy as np
import pytest

from classic_shading.addon.lighting.metrics import figures
from figures import hold
from fragment_checks import (
    SAMPLE_POINT_TOL,
    layers_agree,
    off_texel_boundaries,
    sample_point_tolerance,
)
from harness import measure
from scenes import builders as scenes

FOGS = {"LINEAR": dict(mode="LINEAR", start=6.0, end=12.0),
        "EXP": dict(mode="EXP", density=0.08, distance="EYE_RADIAL"),
        "EXP2": dict(mode="EXP2", density=0.1)}


MODE_WORDS = {"PIXEL": "per-pixel", "GOURAUD": "Gouraud", "FLAT": "flat (provoking vertex)"}


@pytest.mark.parametrize("fog", ["LINEAR", "EXP", "EXP2"])
@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD", "FLAT"])
def test_textures_color_material_and_fog_in_cycles(bpy_clean, mode, fog, hdr=False):
    import bpy

    scene = scenes.fragment_scene(mode)
    scene.classic_shading.clamp = not hdr
    f = scene.classic_shading.fog
    f.use, f.color = True, (0.55, 0.6, 0.7, 1.0)
    for key, value in FOGS[fog].items():
        setattr(f, key, value)
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & \
        off_texel_boundaries(scene, at_sample)
    got = figures(m.image, at_sample.color, sel)
    centre = figures(m.image, m.reference.color, m.off_edges)
    # every material is measured: each grid keeps pixels off its edges and texel boundaries
    tri = at_sample.triangle[sel]
    grids = {int(t) // 8 for t in np.unique(tri)}
    print(f"\n{mode} + {fog} fog{' (HDR)' if hdr else ''} (bpy {bpy.app.version_string}): at "
          f"Cycles' sample point, off "
          f"triangle edges and texel boundaries: {got}; at pixel centres, off edges: {centre}")
    # the comparison can fail: the reference without the fog, or in another mode, is far off
    f.use = False
    unfogged = figures(m.image, measure.reference_of(scene, measure.cycles_sample_offset()).color,
                       sel)
    f.use = True
    other = "PIXEL" if mode != "PIXEL" else "GOURAUD"
    other_mode = figures(m.image, measure.reference_of(scene, measure.cycles_sample_offset(),
                                                       mode=other).color, sel)
    print(f"  controls: reference without fog {unfogged.max_abs:.3g} off; in {other} mode "
          f"{other_mode.max_abs:.3g} off")
    hold("fragment.control.no_fog", unfogged.max_abs, 0.05, "the control: the reference "
         "without the fog, against the same renders: max abs difference (must fail)", ">")
    hold("fragment.control.other_mode", other_mode.max_abs, 100 * SAMPLE_POINT_TOL,
         "the control: the reference in another mode: max abs difference (must fail)", ">")
    assert np.isfinite(m.image).all()
    assert grids == set(range(10)), grids
    assert got.pixels > 1500
    hold(f"fragment.{mode.lower()}{'.hdr' if hdr else ''}", got.max_abs,
         sample_point_tolerance(mode),
         f"{MODE_WORDS[mode]}{', unclamped (HDR)' if hdr else ''}: the five texture environments "
         "(NEAREST and LINEAR, REPEAT and CLAMP_TO_EDGE, RGB and RGBA), the five colour-material "
         f"modes, separate specular, {'EXP' if hdr else 'LINEAR, EXP and EXP2'} fog; Cycles vs "
         "the float64 reference at its sample point, off triangle edges and texel boundaries, "
         "200x80: max abs error")
    assert (m.image[..., :3][sel].max() > 1.0) == hdr  # HDR: some colour passes 1


@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD"])
def test_hdr_textures_color_material_and_fog(bpy_clean, mode):
    """The scene unclamped (HDR): nothing is clamped, ADD and the colour sum pass 1. The
    specification has no HDR fixed-function pipeline to hold it against: this is the trees
    against the reference (one equation, two backends), at the same tolerance."""
    test_textures_color_material_and_fog_in_cycles(bpy_clean, mode, "EXP", hdr=True)


def test_the_users_image_is_not_changed(bpy_clean):
    import bpy

    scenes.fragment_scene("PIXEL", resolution=(20, 8))
    image = bpy.data.images["Codes"]
    before = (image.colorspace_settings.name, image.alpha_mode, tuple(image.pixels[:16]))
    bpy.ops.classic_shading.update_materials()
    assert (image.colorspace_settings.name, image.alpha_mode, tuple(image.pixels[:16])) == before
    twins = [i for i in bpy.data.images if i.get("classic_shading_codes_of") == "Codes"]
    assert len(twins) == 1 and twins[0].colorspace_settings.name == "Non-Color"
    assert twins[0].alpha_mode == "CHANNEL_PACKED"
    assert np.allclose(np.array(twins[0].pixels[:]), np.array(image.pixels[:]), atol=1e-6, rtol=0)
    bpy.ops.classic_shading.update_materials()  # a second update reuses the twin
    assert len([i for i in bpy.data.images if i.get("classic_shading_codes_of")]) == 1
    pixels = np.array(image.pixels[:])
    pixels[:4] = (1.0, 0.0, 0.2, 1.0)  # painted in Blender: the next rebuild copies it again
    image.pixels.foreach_set(pixels.astype(np.float32))
    bpy.data.materials["tex MODULATE"].classic_shading.texture.filter = "NEAREST"
    bpy.ops.classic_shading.update_materials()
    assert np.allclose(np.array(twins[0].pixels[:4]), (1.0, 0.0, 0.2, 1.0), atol=1e-6, rtol=0)


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_the_numpy_bake_gives_the_same_color_material(bpy_clean, mode, monkeypatch):
    """Without the modifier (no object its job: what the numpy bake does for meshes the
    modifier cannot light), colour material per vertex and per face."""
    import bpy

    from classic_shading.addon.modifier import shading_modifier

    monkeypatch.setattr(shading_modifier, "plan", lambda *a, **k: None)
    scene = scenes.fragment_scene(mode)
    bpy.ops.classic_shading.update_materials()
    assert not any(o.modifiers for o in bpy.data.objects if o.type == "MESH")
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & \
        off_texel_boundaries(scene, at_sample)
    got = figures(m.image, at_sample.color, sel)
    print(f"\n{mode}, numpy bake (bpy {bpy.app.version_string}): {got}")
    assert got.pixels > 1500 and got.max_abs <= SAMPLE_POINT_TOL, got


@pytest.mark.slow
def test_eevee_textures_color_material_and_fog(bpy_clean):
    """EEVEE (one render): the same scene per-pixel with EXP fog, against the reference at
    pixel centres, off triangle edges and texel boundaries, within EEVEE's tolerance of
    tests/renders/test_eevee.py (half-float film, 10-bit normals: 1e-2), on the grids with NEAREST
    textures and colour material. LINEAR filtering is measured, not asserted: EEVEE is off
    there by 0.074 (0.15 without the fog; median 0.01), more than its slope times any
    sub-pixel offset explains (1.4x the allowance of half a pixel). Its Linear magnification
    is not linear in the texture coordinate: between two texels (codes 51 and 204 of the
    twin) it gives weights 0.598, 0.768, 0.946 at t = 0.6, 0.8, 1.0, where GL_LINEAR's are t
    (measured on this machine's software GL, llvmpipe, which EEVEE runs on here); not
    resolved: EEVEE's own filtering, or llvmpipe's."""
    import bpy

    from tolerances import EEVEE_TOL

    scene = scenes.fragment_scene("PIXEL")
    f = scene.classic_shading.fog
    f.use, f.mode, f.density, f.color = True, "EXP", 0.08, (0.55, 0.6, 0.7, 1.0)
    bpy.ops.classic_shading.update_materials()
    m = measure.measure(scene, "eevee")
    sel = m.off_edges & off_texel_boundaries(scene, m.reference)
    grid = m.reference.triangle // 8  # 8 triangles a grid, in fragment_scene's order
    linear = [i for i, case in enumerate(scenes.ENV_CASES) if case[2] == "LINEAR"]
    asserted = sel & ~np.isin(grid, linear)
    got = figures(m.image, m.reference.color, asserted)
    lin = figures(m.image, m.reference.color, sel & np.isin(grid, linear))
    print(f"\nEEVEE, per-pixel + EXP fog (bpy {bpy.app.version_string}): NEAREST textures and "
          f"colour material {got}; LINEAR textures (not asserted) {lin}")
    assert np.isfinite(m.image).all()
    assert got.pixels > 1500 and got.max_abs <= EEVEE_TOL, got


def test_a_vertex_color_that_is_not_finite_is_refused(bpy_clean):
    import bpy

    scenes.fragment_scene("GOURAUD", resolution=(20, 8))
    bpy.ops.classic_shading.update_materials()
    grid = bpy.data.objects["Grid 7"]
    before = {o.name: o.modifiers[0].node_group.get("classic_shading_modifier_key")
              for o in bpy.data.objects if o.modifiers}
    grid.data.color_attributes["Col"].data[2].color = (0.5, float("nan"), 0.5, 1.0)
    mat = grid.data.materials[0]
    mat.classic_shading.color_material.mode = "DIFFUSE"  # a change, so that a rebuild is due
    with pytest.raises(RuntimeError, match=r"Grid 7: colour attribute 'Col' = nan is not "
                                           r"finite \(1 values of 36"):
        bpy.ops.classic_shading.update_materials()
    after = {o.name: o.modifiers[0].node_group.get("classic_shading_modifier_key")
             for o in bpy.data.objects if o.modifiers}
    assert after == before  # nothing was rebuilt


def test_why_the_tree_samples_a_twin(bpy_clean):
    """What Cycles makes of a byte sRGB image (Blender's default) with Linear interpolation,
    read straight: measured on a 2 x 1 image (codes 51 and 204) at the midpoint between the
    texel centres, Cycles filters the codes and then decodes from sRGB (0.214 = decode(0.5));
    OpenGL gives the codes' mean, 0.5. The tree samples a Non-Color twin instead, which
    needs no transform at all (0.5 in Cycles; EEVEE decodes an sRGB texture on the GPU, where
    the order may differ, and a twin is exact there too, for NEAREST at least: see the EEVEE
    test)."""
    import bpy

    scene = bpy.context.scene
    scenes.add_camera(location=(0.0, 0.0, 5.0), rotation=(0.0, 0.0, 0.0), resolution=(8, 8))
    scene.camera.data.type, scene.camera.data.ortho_scale = "ORTHO", 0.05
    image = bpy.data.images.new("Two", 2, 1, alpha=False)
    image.pixels.foreach_set(np.array([0.2, 0.2, 0.2, 1, 0.8, 0.8, 0.8, 1], np.float32))
    image.pack()
    assert image.colorspace_settings.name == "sRGB"
    mat = bpy.data.materials.new("Raw")
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    tex, emit = nodes.new("ShaderNodeTexImage"), nodes.new("ShaderNodeEmission")
    out = nodes.new("ShaderNodeOutputMaterial")
    tex.image, tex.interpolation, tex.extension = image, "Linear", "EXTEND"
    links.new(tex.outputs["Color"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    # a plane whose UVs put the midpoint (u = 1/2) of the image at the camera
    scenes.add_plane("P", size=2.0, material=mat)
    plane = bpy.data.objects["P"].data
    uv = plane.uv_layers.new(name="UVMap")
    for loop in plane.loops:
        x, y = plane.vertices[loop.vertex_index].co[:2]
        uv.data[loop.index].uv = ((x + 1) / 2, (y + 1) / 2)

    def decode(c):
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4

    def encode(x):
        return 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055

    straight = float(np.median(measure.render_exr(scene)[..., 0]))
    c0, c1 = round(0.2 * 255) / 255, round(0.8 * 255) / 255
    gl = (c0 + c1) / 2
    assert abs(straight - decode(gl)) < 2e-3  # filtered, then decoded
    assert abs(straight - gl) > 0.2
    tex.image = __import__("classic_shading.addon.trees.fragment_nodes",
                           fromlist=["codes_image"]).codes_image(image)
    twin = float(np.median(measure.render_exr(scene)[..., 0]))
    print(f"\nbyte sRGB image, Linear, midpoint of codes {c0 * 255:.0f} and {c1 * 255:.0f}: "
          f"Cycles reads {straight:.4f} (decode of the codes' mean {decode(gl):.4f}, mean of "
          f"the decoded codes {(decode(c0) + decode(c1)) / 2:.4f}; re-encoded "
          f"{encode(straight):.4f}); the twin {twin:.6f}; OpenGL {gl:.6f}")
    assert abs(twin - gl) < 1e-5


@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD"])
def test_a_saved_file_renders_the_same_without_the_extension(bpy_clean, tmp_path, mode):
    """Textures (the packed twin), colour material (the Attribute node; Gouraud: the
    modifier's Named Attribute) and fog, saved and rendered in a fresh process with the
    extension absent and auto-exec off (tests/renders/test_saved_file.py's way): the same image."""
    import bpy

    from fresh_process import here_and_fresh

    scene = scenes.fragment_scene(mode, resolution=(100, 40))
    f = scene.classic_shading.fog
    f.use, f.mode, f.density = True, "EXP2", 0.1
    bpy.ops.classic_shading.update_materials()
    diff, here = here_and_fresh(scene, tmp_path)
    print(f"\n{mode}, textures + colour material + fog, fresh process without the extension: "
          f"max difference {diff:.3g}")
    assert diff <= 1e-6 and here[..., :3].max() > 0.3


# --- version 3: the alpha test and blending -----------------------------------------------------
# scenes/v2.textured_scene with a wall behind: the board cut by its texture's alpha (0.9 x the
# texel's, MODULATE, NEAREST) or by its vertex colour's (colour material DIFFUSE, untextured),
# or blended over what is behind; "three layers": the far grid blended too (the board over
# it over the wall). The reference peels the hits along each ray (reference.render).

ALPHA_CASES = {
    "cut-out, texture alpha": dict(alpha_test=("GREATER", 0.55)),
    "cut-out, vertex alpha": dict(alpha_test=("LESS", 0.75), texture=False,
                                  color_material="DIFFUSE"),
    "blend, texture alpha": dict(blend=True),
    "blend, vertex alpha": dict(blend=True, texture=False, color_material="DIFFUSE"),
    "blend, three layers": dict(blend=True, texture=False, diffuse_alpha=0.5),
}


def _alpha_scene(mode, case):
    import bpy

    from scenes import v2

    scene = v2.textured_scene(resolution=(96, 96), mode=mode, wall=True, **ALPHA_CASES[case])
    if case == "blend, three layers":
        cs = bpy.data.materials["Plain"].classic_shading  # the far grid, before the wall,
        cs.alpha.blend, cs.diffuse = True, (0.5, 0.6, 0.7, 0.5)  # behind half the board
        far = bpy.data.objects["Far"]
        far.location, far.scale = (0.6, 2.0, 0.4), (2.5, 2.5, 2.5)
    bpy.ops.classic_shading.update_materials()
    return scene


@pytest.mark.parametrize("case", list(ALPHA_CASES))
@pytest.mark.parametrize("mode", ["PIXEL", "GOURAUD", "FLAT"])
def test_alpha_test_and_blending_in_cycles(bpy_clean, mode, case):
    """The trees' Transparent BSDF mixed by the coverage, through Cycles' transparent
    bounces, against the reference's compositing in depth order: at Cycles' sample point,
    off triangle edges (every layer's), texel boundaries and cut edges."""
    import bpy

    scene = _alpha_scene(mode, case)
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    assert at_sample.layers is not None
    through = at_sample.layers[..., 1] >= 0  # something is seen behind the first hit
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & \
        off_texel_boundaries(scene, at_sample) & layers_agree(scene, at_sample)
    got = figures(m.image, at_sample.color, sel)
    seen_through = figures(m.image, at_sample.color, sel & through)
    # the comparison can fail: the same reference with every alpha off is far off there
    for mat in bpy.data.materials:
        mat.classic_shading.alpha.test = mat.classic_shading.alpha.blend = False
    opaque = figures(m.image, measure.reference_of(scene, measure.cycles_sample_offset()).color,
                     sel & through)
    print(f"\n{case}, {mode} (bpy {bpy.app.version_string}): {got}; where something is "
          f"seen through: {seen_through}; control, the reference without alpha there: "
          f"{opaque.max_abs:.3g} off")
    assert np.isfinite(m.image).all()
    assert seen_through.pixels > 150, seen_through
    if case == "blend, three layers":
        assert (sel & (at_sample.layers[..., 2] >= 0)).sum() > 300  # three layers composited
    assert opaque.max_abs > 0.05
    assert got.max_abs <= sample_point_tolerance(mode), got


@pytest.mark.parametrize("case", ["cut-out, vertex alpha", "blend, vertex alpha"])
@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_baked_vertex_alpha_in_cycles(bpy_clean, mode, case):
    """The same after ``bake_gouraud`` (a permanent attribute, copied from what the modifier
    lit), against the reference."""
    import bpy

    from classic_shading.addon.refresh import bake, update

    scene = _alpha_scene(mode, case)
    board = bpy.data.objects["Board"]
    update.bake_objects(scene, objects=[board])
    wanted = bake.GOURAUD_ALPHA if mode == "GOURAUD" else bake.FACE_ALPHA
    assert wanted in board.data.attributes and wanted in board.data.get(bake.OWN, [])
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    sel = m.off_edges & at_sample.mask & at_sample.triangle_interior() & \
        layers_agree(scene, at_sample)
    got = figures(m.image, at_sample.color, sel)
    seen_through = figures(m.image, at_sample.color, sel & (at_sample.layers[..., 1] >= 0))
    print(f"\n{case}, {mode}, baked (bpy {bpy.app.version_string}): {got}; seen "
          f"through: {seen_through}")
    assert seen_through.pixels > 150 and got.max_abs <= sample_point_tolerance(mode), got


@pytest.mark.parametrize("mode, rule", [("GOURAUD", "PROVOKING"), ("FLAT", "PROVOKING"),
                                        ("FLAT", "CENTER")])
def test_numpy_bake_and_modifier_store_the_same_vertex_alpha(bpy_clean, mode, rule):
    """The numpy bake's stored alpha (``bake.plan``, what a mesh the modifier cannot light
    gets) against the colour attribute's alpha by hand (per corner clamped to [0, 1];
    flat: the last corner's or the mean of the corners'), and against the modifier's."""
    import bpy

    from classic_shading.addon.refresh import bake
    from classic_shading.addon.scene import gather

    scene = _alpha_scene(mode, "cut-out, vertex alpha")
    board = bpy.data.objects["Board"]
    board.active_material.classic_shading.flat_rule = rule
    bpy.ops.classic_shading.update_materials()
    mesh = board.data
    col = np.empty(len(mesh.loops) * 4, np.float32)
    mesh.attributes["Col"].data.foreach_get("color", col)
    alpha = col.reshape(-1, 4)[:, 3].astype(np.float64)  # a corner attribute
    if mode == "GOURAUD":
        name, want = bake.GOURAUD_ALPHA, np.clip(alpha, 0.0, 1.0)
    else:
        start = np.empty(len(mesh.polygons), np.int32)
        total = np.empty(len(mesh.polygons), np.int32)
        mesh.polygons.foreach_get("loop_start", start)
        mesh.polygons.foreach_get("loop_total", total)
        name = bake.FACE_ALPHA
        want = alpha[start + total - 1] if rule == "PROVOKING" else \
            np.add.reduceat(alpha, start) / total
    depsgraph = bpy.context.evaluated_depsgraph_get()
    planned = bake.plan(board, gather.gather(scene), depsgraph)
    (_, data_type, domain, values), = [w for w in planned.writes if w[0] == name]
    assert data_type == "FLOAT" and domain == ("CORNER" if mode == "GOURAUD" else "FACE")
    assert np.allclose(values[:, 0], want, rtol=0, atol=1e-7)
    evaluated = board.evaluated_get(depsgraph).data.attributes[name]  # the modifier's
    lit = np.empty(len(evaluated.data), np.float32)
    evaluated.data.foreach_get("value", lit)
    assert evaluated.domain == domain and np.allclose(lit, want, rtol=0, atol=1e-6)
    assert want.min() < 0.75 < want.max()  # the test's reference cuts some, keeps others
