"""The glTF export read by real glTF software (tests/gltf_engines.py): the Khronos validator
reports no error, and three.js's GLTFLoader in headless Chromium (materials as loaded,
colour management off, linear output, no antialiasing, the exported camera) draws what
Blender renders of the same camera with the OpenGL look: at most 2/255 apart off triangle
edges (where the two rasterisers may cover a pixel differently), in Gouraud and flat.

The linear colours in a colour-managed three.js are measured too (docs/retro.md's figure):
the vertices agree, the insides of triangles do not (three.js interpolates linear light).
"""

import numpy as np
import pytest

import gltf_engines
import gltf_read
import needs
from figures import hold
from scenes import builders

pytestmark = [needs.mark(needs.has_node(), needs.NODE),
              needs.mark(needs.has_web_packages(), needs.WEB_PACKAGES)]

W, H = 480, 270  # the demo's own size: its triangles span pixels off their edges
ENGINE_BOUND = 2.0 / 255


def _errors(path):
    issues = gltf_engines.validate(path)["issues"]
    return issues["numErrors"], issues["numWarnings"], issues["messages"]


def test_the_khronos_validator_reports_no_error(bpy_clean, tmp_path):
    from classic_shading.addon.files import gltf_export
    from scenes import v2

    files = []
    scene = builders.classic_demo("GOURAUD", resolution=(W, H), two_side=True,
                                  color_control="SEPARATE_SPECULAR_COLOR")
    files.append(gltf_export.export_gltf(scene, str(tmp_path / "two.glb")).path)
    scene = builders.classic_demo("FLAT", resolution=(W, H))
    files.append(gltf_export.export_gltf(scene, str(tmp_path / "flat.gltf"), linear=True).path)
    scene = v2.textured_scene(alpha_test=("GEQUAL", 0.5), wall=True)  # a cut-out texture
    files.append(gltf_export.export_gltf(scene, str(tmp_path / "cutout.glb")).path)
    worst = 0
    for path in files:
        errors, warnings, messages = _errors(path)
        print(path, "errors", errors, "warnings", warnings, messages[:5])
        worst = max(worst, errors)
    g = gltf_read.Gltf(files[2])
    material = next(m for m in g.json["materials"] if m["name"] == "Painted")
    assert material["alphaMode"] == "MASK" and "baseColorTexture" in \
        material["pbrMetallicRoughness"], material
    hold("gltf validator errors", worst, 0,
         "Khronos glTF validator: errors in the exports (demo two-sided, flat .gltf, a "
         "textured cut-out)", "==")


def _blender_and_three(bpy, scene, tmp_path, linear=False, managed=False):
    from classic_shading.addon.files import gltf_export
    from harness import measure

    path = tmp_path / "scene.glb"
    gltf_export.export_gltf(scene, str(path), linear=linear)
    blender = measure.render_exr(scene)  # the classic trees' float output: OpenGL's values
    three, info = gltf_engines.draw(path, W, H, tmp_path / "page.html", managed=managed)
    for m in info["materials"]:
        assert m["type"] == "MeshBasicMaterial" and m["vertexColors"] is True, m
    edges = gltf_engines.near_edges(gltf_read.Gltf(path), W, H)
    covered = (blender[..., 3] > 0.999) & (three[..., 3] > 0.999)
    keep = covered & ~edges
    assert keep.sum() >= 0.5 * covered.sum() > 0.5 * W * H * 0.5, (keep.sum(), covered.sum())
    d = np.abs(blender[..., :3] - three[..., :3]).max(axis=2)
    return d, keep, covered


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
def test_threejs_draws_what_blender_renders(bpy_clean, tmp_path, mode):
    scene = builders.classic_demo(mode, resolution=(W, H))
    d, keep, covered = _blender_and_three(bpy_clean, scene, tmp_path)
    print(f"{mode}: {keep.sum()} of {covered.sum()} covered pixels off edges, worst "
          f"{d[keep].max() * 255:.3g}/255 (on edges {d[covered].max() * 255:.3g}/255)")
    hold(f"gltf three.js {mode.lower()}", d[keep].max(), ENGINE_BOUND,
         f"three.js (GLTFLoader, headless Chromium) against Blender's OpenGL-look render, "
         f"{mode.lower()}, off triangle edges")


def test_linear_colors_in_a_color_managed_threejs(bpy_clean, tmp_path):
    """What the linear option shows in a colour-managed engine, against OpenGL: the same at
    the vertices, lighter inside triangles where colours vary across them (the issue's
    0.2 to 0.8: 0.5 in OpenGL, 0.60 interpolated in linear light)."""
    scene = builders.classic_demo("GOURAUD", resolution=(W, H))
    d, keep, _ = _blender_and_three(bpy_clean, scene, tmp_path, linear=True, managed=True)
    print(f"linear + colour-managed three.js against OpenGL, off edges: worst "
          f"{d[keep].max() * 255:.3g}/255, mean {d[keep].mean() * 255:.3g}/255, "
          f"{(d[keep] > ENGINE_BOUND).mean() * 100:.2g} % of pixels over 2/255")
    # the sRGB curve's largest departure from a straight line over [0, 1] bounds it
    t = np.linspace(0, 1, 100001)
    curve = np.where(t <= 0.0031308, 12.92 * t, 1.055 * t ** (1 / 2.4) - 0.055)
    hold("gltf linear managed three.js", d[keep].max(), float((curve - t).max()),
         "three.js colour-managed with the linear colours against OpenGL, Gouraud, off "
         "triangle edges (the vertices agree; insides of triangles interpolate linear light)")
