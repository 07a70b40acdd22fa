"""The OpenGL look: Blender's saved 8-bit PNG equals what fixed-function OpenGL writes."""

import gl_offscreen  # first: it picks PyOpenGL's platform

import numpy as np
import pytest

import gl_replay
import needs
from classic_shading.addon.files import gl_io
from classic_shading.addon.lighting import gl_import
from classic_shading.addon.refresh import live
from harness import measure, render_setup
from look_render import read_png_bytes, render_look_png
from scenes import builders as scenes

OK, WHY = gl_offscreen.available()


@needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails
@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_opengl_look_png_matches_opengl_within_one_level(bpy_clean, tmp_path, mode):
    scene = scenes.coarse_sphere_scene(mode, flat_rule="PROVOKING")
    blender = render_look_png(bpy_clean, scene, tmp_path)
    text, _ = gl_io.export_text(scene)
    doc = gl_import.parse(text)
    gl = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), 128, 128)
    gl_bytes = np.round(np.clip(gl, 0, 1) * 255.0)
    # pixels on no triangle edge (flat colours jump there: a hair's shift picks another)
    interior = measure.reference_of(scene).triangle_interior() & (gl[..., 3] > 0.5)
    diff = np.abs(blender[..., :3] - gl_bytes[..., :3])[interior]
    print(f"\nOpenGL look, {mode}: PNG vs OpenGL framebuffer, max {diff.max():.0f}/255 "
          f"over {interior.sum()} px, {np.mean(diff > 0) * 100:.2f}% differ by one level")
    assert interior.sum() > 700
    assert diff.max() <= 1


def test_look_restores_the_view_settings(bpy_clean):
    scene = bpy_clean.context.scene
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = 0.5
    scene.classic_shading.opengl_look = True
    assert scene.view_settings.view_transform == "Raw" and scene.view_settings.exposure == 0
    assert scene.render.dither_intensity == 0
    scene.classic_shading.opengl_look = False
    assert scene.view_settings.view_transform == "Standard"
    assert scene.view_settings.exposure == 0.5 and scene.render.dither_intensity == 1.0


# --- the look by default, where the classic materials are the point --------------------

def view(scene):
    vs = scene.view_settings
    return (vs.view_transform, vs.look, vs.exposure, vs.gamma, vs.use_curve_mapping,
            scene.render.dither_intensity)


def unclassic_scene(bpy, **view_settings):
    """The three-lights scene, its materials not classic yet (the automatic refresh would
    make them classic at once in background mode), with ``view_settings`` set."""
    scene = scenes.three_lights_scene()
    with live.suspended():
        for mat in bpy.data.materials:
            mat.classic_shading.use = False
            mat.node_tree.nodes.clear() if mat.node_tree else None
        scene.classic_shading.opengl_look = False  # (the refresh already switched it on)
        scene.classic_shading.look_chosen = False  # as in a scene never made classic
        for key, value in view_settings.items():
            setattr(scene.view_settings, key, value)
    return scene


def test_the_refresh_turns_the_look_on_in_a_new_scene(bpy_clean):
    scenes.clear()
    factory = view(bpy_clean.context.scene)
    assert factory[0] in ("AgX", "Filmic") and factory[5] == 1.0  # nobody chose
    scene = scenes.three_lights_scene()  # classic materials: the refresh builds them
    assert scene.classic_shading.opengl_look and scene.view_settings.view_transform == "Raw"
    scene.classic_shading.opengl_look = False
    assert view(scene) == factory


def test_update_turns_the_look_on_and_off_restores_blenders_view(bpy_clean):
    scene = unclassic_scene(bpy_clean)
    before = view(scene)
    assert before[0] in ("AgX", "Filmic")  # a new scene's default: nobody chose
    bpy_clean.ops.classic_shading.update_materials()
    assert scene.classic_shading.opengl_look
    assert view(scene) == ("Raw", "None", 0.0, 1.0, False, 0.0)
    scene.classic_shading.opengl_look = False  # the user switches it off
    assert view(scene) == before
    bpy_clean.ops.classic_shading.update_materials()  # and it stays off
    assert not scene.classic_shading.opengl_look and view(scene) == before


@pytest.mark.parametrize("setting, value", [
    ("view_transform", "Standard"), ("exposure", 0.5), ("gamma", 1.2),
    ("use_curve_mapping", True)])
def test_a_view_the_user_chose_is_kept(bpy_clean, setting, value):
    scene = unclassic_scene(bpy_clean, **{setting: value})
    before = view(scene)
    bpy_clean.ops.classic_shading.update_materials()
    assert not scene.classic_shading.opengl_look and view(scene) == before


def test_conversion_and_import_make_the_scene_look_like_opengl(bpy_clean, tmp_path):
    scene = unclassic_scene(bpy_clean)
    bpy_clean.ops.classic_shading.convert_materials(scope="ALL")
    assert scene.classic_shading.opengl_look and scene.view_settings.view_transform == "Raw"

    text, _ = gl_io.export_text(scenes.three_lights_scene())
    path = tmp_path / "state.json"
    path.write_text(text)
    scene = unclassic_scene(bpy_clean)
    assert not scene.classic_shading.opengl_look
    bpy_clean.ops.import_scene.classic_gl_lighting(filepath=str(path))
    assert scene.classic_shading.opengl_look and scene.view_settings.view_transform == "Raw"


def one_object_around(scene, ref, margin=1):
    """Pixels whose neighbours (within ``margin``) all see the same object as they do."""
    from classic_shading.addon.scene import gather_mesh

    bpy = __import__("bpy")
    meshes = gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())
    owner = np.repeat(np.arange(len(meshes)), [len(m.material) for m in meshes])
    seen = np.where(ref.triangle >= 0, owner[np.maximum(ref.triangle, 0)], -1)
    h, w = seen.shape
    padded = np.pad(seen, margin, constant_values=-2)
    keep = seen >= 0
    for dy in range(-margin, margin + 1):
        for dx in range(-margin, margin + 1):
            keep &= padded[margin + dy:margin + dy + h, margin + dx:margin + dx + w] == seen
    return keep


def run_script(*args):
    import os
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    r = subprocess.run([sys.executable, os.path.join(root, "scripts", args[0]), *args[1:]],
                       capture_output=True, text=True, timeout=600, cwd=root)
    assert r.returncode == 0, r.stderr[-2000:]
    return r


@needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails
@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_the_demo_png_of_render_py_is_the_gl_framebuffer(bpy_clean, tmp_path, mode):
    """The demo as scripts/demo.py builds it (in a mode a GL program can draw), saved,
    rendered by render.py with no option, against gl_replay.py's 8-bit framebuffer of the
    state export_gl.py writes; and with --look blender, Blender's own view transform."""
    bpy = bpy_clean
    scenes.clear()
    blender_view = view(bpy.context.scene)  # a new scene's: what the look replaces
    scene = scenes.demo_scene()
    for mat in bpy.data.materials:
        mat.classic_shading.mode = mode
        mat.classic_shading.flat_rule = "PROVOKING"  # glShadeModel(GL_FLAT)'s rule
    bpy.ops.classic_shading.update_materials()  # what demo.py does before saving
    blend = tmp_path / "demo.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    pngs = {k: tmp_path / f"{k}.png" for k in ("opengl", "blender", "gl")}
    run_script("render.py", str(blend), "--output", str(pngs["opengl"]))
    run_script("render.py", str(blend), "--look", "blender", "--output", str(pngs["blender"]))
    run_script("export_gl.py", str(blend), "--output", str(tmp_path / "demo.json"))
    run_script("gl_replay.py", str(blend), str(tmp_path / "demo.json"),
               "--output", str(pngs["gl"]))
    got = {k: read_png_bytes(bpy, p) for k, p in pngs.items()}

    bpy.ops.wm.open_mainfile(filepath=str(blend))  # the file is saved with the look
    scene = bpy.context.scene
    assert scene.classic_shading.opengl_look and scene.view_settings.view_transform == "Raw"
    ref = measure.reference_of(scene)
    # covered in both and off object boundaries (silhouettes, and where the torus cuts the
    # floor: a depth buffer and a ray caster pick sides there differently); for flat, off
    # triangle edges too (a hair's shift there picks another polygon's colour)
    where = one_object_around(scene, ref)
    if mode == "FLAT":
        where &= ref.triangle_interior()
    where &= (got["opengl"][..., 3] == 255) & (got["gl"][..., 3] == 255)
    diff = np.abs(got["opengl"][..., :3] - got["gl"][..., :3])[where]
    print(f"\ndemo, {mode}: render.py PNG vs gl_replay.py PNG, max {diff.max():.0f}/255 "
          f"over {where.sum()} px, {np.mean(diff.max(-1) > 0) * 100:.2f}% one level apart")
    assert where.sum() > 50_000  # of 129,600: most of the picture
    assert diff.max() <= 1

    # --look blender: the view transform the look replaced, exactly as Blender renders it
    scene.classic_shading.opengl_look = False
    assert view(scene) == blender_view
    render_setup.configure(scene, "cycles", exr=False)
    render_setup.render_to(scene, str(tmp_path / "own.png"))
    own = read_png_bytes(bpy, tmp_path / "own.png")
    far = np.abs(got["blender"][..., :3] - got["gl"][..., :3])[where]
    print(f"--look blender ({blender_view[0]}) vs the GL framebuffer: max {far.max():.0f}/255, "
          f"mean {far.mean():.1f}/255; vs Blender's own render: max "
          f"{np.abs(got['blender'] - own)[..., :3].max():.0f}/255")
    assert np.array_equal(got["blender"], own)
    assert far.mean() > 10  # AgX or Filmic, not the framebuffer's numbers
