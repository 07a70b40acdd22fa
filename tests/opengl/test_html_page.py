"""The page (``--form html``): one self-contained HTML file drawing the scene in WebGL2 with
the GLSL ES 3.00 program, opened in headless Chromium (SwiftShader through ANGLE) and read
back, against Blender's own render (Cycles, the trees, the numbers an OpenGL framebuffer
holds) of the same scene and mode, off triangle edges: within 2/255 (the issue's bound).
The page's renderer is the one WEBGL_debug_renderer_info names, printed and checked."""

import math
import re

import numpy as np

import needs
import program_check as pc
from classic_shading.addon.files import draw_lists, gl_program_io
from classic_shading.addon.lighting import gl_import, gl_writers, reference
from figures import hold
from harness import chromium, measure
from scenes import builders as scenes, v2
from tolerances import PAGE_VS_BLENDER

pytestmark = needs.mark(needs.has_chromium(), needs.CHROMIUM)
OWN = {"Shiny Red": "PIXEL", "Shiny Gold": "GOURAUD", "Matte Floor": "FLAT"}


def demo():
    """The demo scene, small: a sphere per pixel, a torus Gouraud and a floor flat (by the
    provoking vertex) under a Sun, a Point and a Spot."""
    import bpy

    scene = scenes.demo_scene(resolution=(160, 90))
    for name, mode in OWN.items():
        cs = bpy.data.materials[name].classic_shading
        cs.mode, cs.flat_rule = mode, "PROVOKING"
    return scene


def set_modes(modes):
    import bpy

    for name, mode in modes.items():
        bpy.data.materials[name].classic_shading.mode = mode
    bpy.ops.classic_shading.update_materials()


def page(scene, tmp_path, query):
    path = tmp_path / "scene.html"
    doc = gl_program_io.export_file(scene, str(path), form="html")
    result = chromium.page_result(path, query=query, budget_ms=20000)
    print(f"\nthe page's GL: {result['renderer']}")
    assert "SwiftShader" in result["renderer"], result["renderer"]
    w, h = result["width"], result["height"]
    images = {m: chromium.pixels(result["modes"][m], w, h) for m in result["modes"]}
    canvas = {m: chromium.pixels(result["canvas"][m], w, h, np.uint8) for m in result["canvas"]}
    return path, doc, images, canvas, result["renderer"]


def compare(label, image, blender, mask, renderer, claim, edges=None, min_pixels=1000):
    """``edges``: the pixels on a spot cone's edge (``program_check.cone_edges``), left
    out and counted."""
    import bpy

    sel = mask & (image[..., 3] > 0)
    masked = 0
    if edges is not None:
        masked = int((sel & edges).sum())
        sel &= ~edges
    d = np.abs(image[..., :3] - blender[..., :3])[sel]
    print(f"{label} (bpy {bpy.app.version_string}): max {d.max():.3g} = "
          f"{d.max() * 255:.3f}/255 over {int(sel.sum())} px ({masked} on a cone's edge)")
    assert sel.sum() > min_pixels, (label, int(sel.sum()))
    hold(claim, d.max(), PAGE_VS_BLENDER,
         f"the page (`--form html`, GLSL ES 3.00) in headless Chromium ({renderer}) against "
         "Blender's Cycles render of the same scene and mode, off triangle edges: max "
         "difference")


def position_error(scene, tmp_path, state, meshes):
    """How far the page's GL puts the interpolated world position of a fragment (what per
    pixel lighting takes as P) from the exact one, off triangle edges: the page's shaders
    with the output replaced by ``classic_v_position``, drawn per pixel, against the
    reference's hit points. SwiftShader interpolates with plane equations in float32 set up
    once per triangle: on the demo floor's two 9-unit triangles, off by up to 6e-3 units
    (llvmpipe: 1e-7)."""
    import dataclasses

    from classic_shading.addon.files import gl_program_io
    from classic_shading.addon.lighting import html_page

    program, doc, textures = gl_program_io.export_program(scene, "300es")
    output = "classic_frag_color = classic_out;"
    assert output in program.fragment
    probe = dataclasses.replace(program, fragment=program.fragment.replace(output, (
        "\n#if CLASSIC_ANY_PIXEL\nclassic_frag_color = vec4(classic_v_position, 1.0);\n"
        "#else\n" + output + "\n#endif\n")))
    path = tmp_path / "position.html"
    parsed = gl_import.parse(gl_writers.to_json(doc))
    path.write_text(html_page.page(probe, doc, draw_lists.mesh_draws(scene, parsed), textures))
    result = chromium.page_result(path, query="report=pixel", budget_ms=20000)
    got = chromium.pixels(result["modes"]["pixel"], result["width"], result["height"])
    ref = reference.render(state, meshes, mode="PIXEL")
    sel = ref.triangle_interior()
    error = float(np.abs(got[..., :3] - ref.position)[sel].max())
    distance = min(float(np.linalg.norm(ref.position[sel] - np.asarray(light.position),
                                        axis=1).min())
                   for light in state.lights if light.has_cone)
    return error, distance


def test_the_page_draws_what_blender_renders_in_every_mode(bpy_clean, tmp_path):
    """Every mode of the page (the materials' own, and each forced) against Blender's render
    of the scene in that mode. Where a spot cone's edge passes within reach of the GL's
    interpolated position (measured, ``position_error``) the cone test is decided by that
    position's error, not the arithmetic: those pixels are left out and counted."""
    scene = demo()
    path, doc, images, canvas, renderer = page(scene, tmp_path, "report=own,pixel,gouraud,flat")
    renders = {}
    for mode in ("own", "pixel", "gouraud", "flat"):
        set_modes(OWN if mode == "own" else {n: mode.upper() for n in OWN})
        renders[mode] = measure.render_exr(scene)
    set_modes(OWN)
    state, meshes = measure.traced(scene)
    mask = reference.render(state, meshes).triangle_interior()  # the geometry's, every mode
    error, distance = position_error(scene, tmp_path, state, meshes)
    reach = 2.0 * error / distance  # what that error turns -l.s by, twice over
    print(f"the page's interpolated position: off by up to {error:.3g}, {distance:.3g} from "
          f"the spot: a cone's edge within {reach:.3g} of its cos cutoff is left out")
    for mode, blender in renders.items():
        edges = pc.cone_edges(state, meshes, None if mode == "own" else mode, delta=reach)
        compare(f"the demo scene, {mode}", images[mode], blender, mask & (blender[..., 3] > 0.999),
                renderer, "page.vs_blender", edges)
        # the canvas holds the same numbers in 8 bits, rounded
        eight_bit = np.abs(canvas[mode][..., :3] / 255.0 - images[mode][..., :3]).max()
        assert eight_bit <= 0.5 / 255 + 1e-6


def test_the_page_draws_a_phong_sphere_lit_on_both_sides(bpy_clean, tmp_path):
    """The replay's coarse sphere, a Phong material, two-sided, in each mode forced (its
    triangles are pixels wide here, the demo's are not)."""
    import bpy

    scene = scenes.coarse_sphere_scene("GOURAUD", resolution=(96, 96), flat_rule="PROVOKING",
                                       specular_model="PHONG")
    scene.classic_shading.two_side = True
    _, _, images, _, renderer = page(scene, tmp_path, "report=pixel,gouraud,flat")
    for mode in ("pixel", "gouraud", "flat"):
        bpy.data.materials["Shiny"].classic_shading.mode = mode.upper()
        bpy.ops.classic_shading.update_materials()
        m = measure.measure(scene)
        edges = pc.cone_edges(*measure.traced(scene), delta=1e-3)
        compare(f"the Phong sphere, two-sided, {mode}", images[mode], m.image, m.off_edges,
                renderer, "page.vs_blender", edges, min_pixels=200)


def test_the_page_draws_textures_fog_and_blending(bpy_clean, tmp_path):
    """A textured board (DECAL), colour material, fog and blending over a wall, Gouraud;
    off texel boundaries too (where a sub-pixel shift changes the texel taken)."""
    import bpy

    scene = v2.textured_scene(env_mode="DECAL", color_material="AMBIENT_AND_DIFFUSE",
                              fog={"mode": "EXP", "density": 0.08, "color": (0.6, 0.6, 0.7, 1)},
                              blend=True, wall=True, resolution=(96, 96))
    bpy.ops.classic_shading.update_materials()
    _, _, images, _, renderer = page(scene, tmp_path, "report=own")
    blender = measure.render_exr(scene)
    _, usable = pc.traced(scene)  # off triangle edges and texel boundaries
    compare("textured, fogged and blended, Gouraud", images["own"], blender,
            usable & (blender[..., 3] > 0.999), renderer, "page.vs_blender")


def test_the_orbiting_camera_lights_what_it_sees(bpy_clean, tmp_path):
    """The page at an orbit angle draws what Blender's reference draws from the camera
    turned the same way about the up axis through the meshes' centre: the view matrix is
    the only thing that moves, and the lighting follows it (local viewer)."""
    import bpy

    from mathutils import Matrix

    scene = demo()
    angle = 0.6
    _, doc, images, _, _ = page(scene, tmp_path, f"report=own&angle={angle}")
    meshes = draw_lists.mesh_draws(scene, gl_import.parse(gl_writers.to_json(doc)))
    corners = np.concatenate([(np.c_[p.positions, np.ones(len(p.positions))] @ m.model.T)[:, :3]
                              for m in meshes for p in m.parts])
    c = corners.mean(axis=0)
    cam = scene.camera
    cam.matrix_world = (Matrix.Translation(c) @ Matrix.Rotation(-angle, 4, "Z")
                        @ Matrix.Translation(-c) @ cam.matrix_world)
    bpy.context.view_layer.update()
    ref = measure.reference_of(scene)
    sel = ref.triangle_interior() & (images["own"][..., 3] > 0)
    d = np.abs(images["own"][..., :3] - ref.color)[sel]
    print(f"\norbited by {angle} rad: max {d.max():.3g} over {int(sel.sum())} px")
    assert sel.sum() > 1000 and d.max() <= PAGE_VS_BLENDER


def test_the_page_is_one_file_that_shows_the_state(bpy_clean, tmp_path):
    """Nothing outside the file: no address, no script or image source, no import; the
    lights' and the light model's state and the mode switch are on it."""
    scene = demo()
    path = tmp_path / "demo.html"
    doc = gl_program_io.export_file(scene, str(path), form="html")
    text = path.read_text()
    assert list(tmp_path.iterdir()) == [path]
    for pattern in (r"https?:", r"\bsrc\s*=", r"<link\b", r"\bimport\s*\(", r"\bfetch\s*\("):
        assert not re.search(pattern, text), pattern
    for e in doc["lights"]:
        assert f"<td>{e['name']}</td><td>{e['type']}</td>" in text
    assert "local viewer on" in text
    for value in ("own", "pixel", "gouraud", "flat"):
        assert f'<option value="{value}">' in text
    assert math.isfinite(len(text)) and "#version 300 es" in text
