"""Blender's flat and Gouraud renders against real fixed-function OpenGL (Mesa), and the
exported C form run as a C program against gl_replay.py.

The export is what a GL programmer gets; replaying it in OpenGL and comparing with Cycles'
EXR proves that the two agree. The issue's target was 2/255 over pixels not on a triangle
edge; the assertion is at the level measured (0.014/255), derived per pixel (``allowed``).
"""

import math
import struct
import subprocess

import numpy as np
import pytest

import gl_replay
import needs
from classic_shading.addon.files import gl_io
from figures import hold
from harness import measure
from mesa_compare import OK, WHY, allowed, compare, replayed
from scenes import builders as scenes

pytestmark = needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails
TOL = 2.0 / 255.0  # the target, for the record; what is asserted is ``allowed``


def lit_scene(mode, **model):
    scene = scenes.coarse_sphere_scene(mode, flat_rule="PROVOKING")
    for key, value in model.items():
        setattr(scene.classic_shading, key, value)
    return scene


CASES = {
    "three light types, local viewer": {},
    "infinite viewer": {"local_viewer": False},
    "two-sided": {"two_side": True},
    "separate specular": {"color_control": "SEPARATE_SPECULAR_COLOR"},
}


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("case", list(CASES))
def test_blender_equals_opengl(bpy_clean, mode, case):
    scene = lit_scene(mode, **CASES[case])
    bpy_clean.ops.classic_shading.update_materials()
    compare(scene, f"{mode}, {case}", claim=f"{mode.lower()}.vs_opengl",
            what=("Gouraud" if mode == "GOURAUD" else "flat (OpenGL's provoking vertex)")
            + ", the coarse 16x8 sphere, 128x128, Sun + Point + Spot; local and infinite "
            "viewer, two-sided, separate specular")


def test_a_wrong_bake_fails_against_opengl(bpy_clean):
    """The control: the comparison can fail. Blender lit without the point light's ambient
    (0.05) against the replay of the state that has it."""
    scene = lit_scene("GOURAUD")
    bpy_clean.ops.classic_shading.update_materials()
    gl = replayed(scene)
    bpy_clean.data.lights["Point"].classic_shading.ambient = (0.0, 0.0, 0.0, 1.0)
    bpy_clean.ops.classic_shading.update_materials()
    m = measure.measure(scene)
    image = gl[0]
    sel = m.off_edges & (image[..., 3] > 0.5)
    d = np.abs(image[..., :3] - m.image[..., :3])[sel]
    tol = allowed(image)[sel]
    print(f"\nwithout the point light's ambient: max {d.max() * 255:.3g}/255, "
          f"{(d / tol).max():.3g} x the allowance")
    hold("gouraud.vs_opengl.control", (d / tol).max(), 1.0,
         "the control: Gouraud without the point light's ambient (0.05) against OpenGL with it:"
         " worst difference / allowance (must fail)", relation=">")


def test_spot_cone_edge_and_attenuation(bpy_clean):
    scene = lit_scene("GOURAUD")
    bpy = bpy_clean
    for name in ("Sun", "Point"):
        bpy.data.objects.remove(bpy.data.objects[name])
    spot = bpy.data.objects["Spot"]
    spot.location = (0.0, -3.0, 0.0)
    spot.rotation_euler = (math.radians(90), 0.0, 0.0)  # straight at the sphere
    spot.data.spot_size = math.radians(24)  # the cone's edge crosses the sphere
    spot.data.classic_shading.quadratic_attenuation = 0.05
    spot.data.classic_shading.linear_attenuation = 0.2
    bpy.ops.classic_shading.update_materials()
    compare(scene, "spot cone edge with attenuation")


def test_eye_frame_and_gl_axes_replay_the_same(bpy_clean):
    scene = lit_scene("GOURAUD")
    bpy_clean.ops.classic_shading.update_materials()
    world, _, _ = replayed(scene)
    eye, _, _ = replayed(scene, frame="eye", axes="gl")
    assert np.abs(world - eye).max() <= 1e-5


def _export_beside(scene, folder, frame):
    path = folder / "state.json"
    gl_io.export_file(scene, str(path), frame=frame)
    return path


def _geometry_file(path, doc, draws):
    with open(path, "wb") as f:
        f.write(struct.pack("<i", len(draws)))
        for draw in draws:
            name = draw.name.encode()
            f.write(struct.pack("<i", len(name)) + name)
            f.write(np.asarray(draw.model, np.float32).T.tobytes())
            f.write(struct.pack("<i", len(draw.groups)))
            for group in draw.groups:
                name = group.entry["name"].encode()
                f.write(struct.pack("<i", len(name)) + name)
                f.write(struct.pack("<i", len(group.positions)))
                f.write(np.asarray(group.positions, np.float32).tobytes())
                f.write(np.asarray(group.normals, np.float32).tobytes())
                flags = (1 if group.uvs is not None else 0) | (2 if group.colors is not None
                                                                else 0)
                f.write(struct.pack("<i", flags))
                for extra in (group.uvs, group.colors):
                    if extra is not None:
                        f.write(np.asarray(extra, np.float32).tobytes())


def _v2_scene():
    """Texture, colour material, fog and a light that skips an object (format version 2)."""
    from scenes import v2

    return v2.textured_scene(env_mode="DECAL", color_material="AMBIENT_AND_DIFFUSE",
                             fog={"mode": "EXP2", "density": 0.15, "color": (0.6, 0.6, 0.7, 1),
                                  "distance": "EYE_RADIAL"}, resolution=(96, 96))


@pytest.mark.parametrize("frame, version", [("world", 1), ("eye", 1), ("world", 2),
                                            ("eye", 2)])
def test_c_form_draws_what_gl_replay_draws(bpy_clean, tmp_path, frame, version):
    needs.check(needs.has_c_compiler(), needs.C_COMPILER)
    needs.check(needs.has_gl_headers(), needs.GL_HEADERS)
    if version == 1:
        scene = lit_scene("GOURAUD", two_side=True)
        bpy_clean.ops.classic_shading.update_materials()
    else:
        scene = _v2_scene()
    text, _ = gl_io.export_text(scene, form="c", frame=frame)
    (tmp_path / "state.c").write_text(text)
    harness = str(__import__("pathlib").Path(__file__).parents[1] / "gl_c_harness.c")
    exe = tmp_path / "harness"
    build = subprocess.run(["cc", "-std=c99", "-O1", harness, str(tmp_path / "state.c"),
                            "-lEGL", "-lGL", "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    doc = gl_io.read_file(str(_export_beside(scene, tmp_path, frame)))
    assert doc["version"] == version
    w, h = doc["camera"]["resolution"]
    image = gl_replay.replay(doc, gl_replay.scene_draws(scene, doc), w, h)
    _geometry_file(tmp_path / "geometry.bin", doc, gl_replay.scene_draws(scene, doc))
    run = subprocess.run([str(exe), str(tmp_path / "geometry.bin"), str(tmp_path / "out.raw"),
                          str(w), str(h)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    c_image = np.fromfile(tmp_path / "out.raw", np.float32).reshape(h, w, 4)
    diff = float(np.abs(c_image - image).max())
    print(f"\nC form ({frame} frame) as a C program against gl_replay.py: max {diff:.3g}")
    assert (c_image[..., 3] > 0.5).sum() > 500
    hold("c_form.vs_gl_replay", diff, 1e-6, "the exported C form (versions 1 and 2, world and "
         "eye frames) compiled and run as a C program, against `gl_replay.py`: max difference")


def test_gl_replay_script(bpy_clean, tmp_path):
    import sys

    scene = lit_scene("FLAT")
    bpy_clean.ops.classic_shading.update_materials()
    blend, state = tmp_path / "s.blend", tmp_path / "s.json"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    gl_io.export_file(scene, str(state))
    root = __import__("pathlib").Path(__file__).parents[2]
    out = tmp_path / "gl.exr"
    r = subprocess.run([sys.executable, str(root / "scripts" / "gl_replay.py"), str(blend),
                        str(state), "--output", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "llvmpipe" in r.stdout or "Mesa" in r.stdout or "softpipe" in r.stdout, r.stdout
    gl_img = measure.read_exr(out)
    m = measure.measure(scene)
    sel = m.off_edges & (gl_img[..., 3] > 0.5)
    assert sel.sum() > 500, int(sel.sum())
    assert (np.abs(gl_img[..., :3] - m.image[..., :3])[sel] <= allowed(gl_img)[sel]).all()


@pytest.mark.parametrize("two_side", [False, True])
@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_back_faces_in_opengl(bpy_clean, two_side, mode):
    scene = scenes.back_faces_scene(mode, two_side)
    bpy_clean.ops.classic_shading.update_materials()
    m, _ = compare(scene, f"back faces, {mode}, two_side={two_side}", min_pixels=1000)
    lit = float(m.image[..., 0][m.covered].mean())
    assert (lit > 0.3) if two_side else (lit < 0.25)
