"""glTF with classic lighting (addon/files/gltf_export.py), read back by tests/gltf_read.py (the
glTF specification in numpy, no glTF library) and by Blender's own glTF importer:

- Gouraud: COLOR_0 is the scene's bake (``classic_shading_gouraud`` as the modifier or the
  numpy bake wrote it) bit for bit, stored as 32-bit floats; on the demo and on a real
  model of the corpus;
- flat: every triangle one colour, the OpenGL specification's at its polygon's lighting
  point (tests/core_reference.py), vertices split where polygons meet;
- two-sided lighting and separate specular as they render: the back faces again, reversed,
  with the back colours; the colour sum clamped; the linear option sRGB-decoded;
- the KHR lights as gltf_lights' fits, and the round trip through Blender's importer and
  the conversion: the OpenGL values of the lights exactly, the unlit materials as classic
  emission from the colour attribute;
- bad input: one error naming it, nothing written, the scene as it was.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest

import core_reference
import gltf_read
from figures import hold
from scenes import builders
from tolerances import FLOAT32_FLOOR

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL = (96, 54)  # no render here: the colours do not depend on it


def _export(bpy, scene, path, **options):
    from classic_shading.addon.files import gltf_export

    return gltf_export.export_gltf(scene, str(path), **options)


def _ids(bpy):
    """Every ID the export could touch, by name: the scene must come back as it was."""
    return {kind: sorted(i.name for i in getattr(bpy.data, kind))
            for kind in ("objects", "meshes", "materials", "lights", "scenes", "cameras",
                         "images")}


def _gl_key(p):
    """A Blender object-space position as the glTF stores it (Y up: x, z, -y), as bytes."""
    return np.ascontiguousarray(np.stack([p[:, 0], p[:, 2], -p[:, 1]], axis=1),
                                np.float32).view(np.uint8).reshape(len(p), -1)


def _evaluated(bpy, obj):
    return obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()


def _colors_by_position(bpy, obj, name):
    """{position key: set of RGB bytes} of the evaluated mesh's colour attribute ``name``."""
    mesh = _evaluated(bpy, obj)
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    attr = mesh.attributes[name]
    values = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", values)
    values = values.reshape(-1, 4)[:, :3]
    corner_vert = np.empty(len(mesh.loops), np.int64)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    if attr.domain == "CORNER":
        where, values = corner_vert, values
    else:
        where = np.arange(len(mesh.vertices))
    keys = _gl_key(co.reshape(-1, 3))
    found = {}
    for v, rgb in zip(where, values):
        found.setdefault(keys[v].tobytes(), set()).add(np.float32(rgb).tobytes())
    obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    return found


def _check_bake_exactly(bpy, g, obj, name="classic_shading_gouraud"):
    """Every COLOR_0 of ``obj``'s primitives is the bake's at its position, bit for bit
    (float32 storage). Returns how many vertices were compared."""
    baked = _colors_by_position(bpy, obj, name)
    compared = 0
    for prim in g.primitives(obj.data.name):
        color = prim["attributes"]["COLOR_0"]
        assert g.json["accessors"][color]["componentType"] == 5126  # 32-bit float
        rgb = g.accessor(color)
        assert rgb.dtype == np.float32 and rgb.shape[1] == 3, rgb.shape
        pos = g.accessor(prim["attributes"]["POSITION"])
        use = np.arange(len(pos))
        keys = pos.view(np.uint8).reshape(len(pos), -1)
        for i in use:
            assert rgb[i].tobytes() in baked[keys[i].tobytes()], (obj.name, i, rgb[i])
        compared += len(use)
    return compared


def _outward(g, prim, sign):
    """The triangles (index triples) of a sphere's ``prim`` (centred at its origin) whose
    winding faces outwards (sign +1: the front faces) or inwards (-1: the reversed copies),
    each with stored normals the same way."""
    tri = g.accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
    p = g.accessor(prim["attributes"]["POSITION"]).astype(np.float64)
    n = g.accessor(prim["attributes"]["NORMAL"]).astype(np.float64)
    face = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    out = np.sign(np.einsum("ij,ij->i", face, p[tri].sum(axis=1)))
    assert (np.sign(np.einsum("ij,ij->i", n[tri].sum(axis=1), p[tri].sum(axis=1))) == out).all()
    return tri[out == sign]


def test_gouraud_color0_is_the_bake_bit_for_bit(bpy_clean, tmp_path):
    scene = builders.classic_demo(resolution=SMALL)
    before = _ids(bpy_clean)
    report = _export(bpy_clean, scene, tmp_path / "demo.glb")
    assert _ids(bpy_clean) == before  # every ID the export made is gone, names restored
    g = gltf_read.Gltf(tmp_path / "demo.glb")
    names = sorted(n["name"] for n in g.json["nodes"])
    assert names == ["Camera", "Floor", "Point", "Sphere", "Spot", "Sun", "Torus"], names
    assert sorted(m["name"] for m in g.json["materials"]) == \
        ["Matte Floor", "Shiny Gold", "Shiny Red"]
    for m in g.json["materials"]:
        assert m["extensions"] == {"KHR_materials_unlit": {}} and m["doubleSided"] is True
    compared = sum(_check_bake_exactly(bpy_clean, g, bpy_clean.data.objects[name])
                   for name in report.objects)
    assert compared == 4 + 1986 + 2048  # every vertex: floor, sphere, torus
    hold("gltf demo COLOR_0 = bake", 0.0, 0.0,
         "glTF COLOR_0 against the demo's Gouraud bake, 32-bit floats (max |difference|)",
         "==")


def test_a_corpus_model_exports_its_bake_bit_for_bit(bpy_clean, tmp_path):
    """The corpus's glTF model of six materials on one object, COLOR_0 as its colour
    material (scenes/corpus.py), lit per vertex."""
    from scenes import corpus

    scene = corpus.corpus_scene("gltf_slots", "GOURAUD")
    report = _export(bpy_clean, scene, tmp_path / "slots.glb")
    g = gltf_read.Gltf(tmp_path / "slots.glb")
    compared = sum(_check_bake_exactly(bpy_clean, g, bpy_clean.data.objects[name])
                   for name in report.objects)
    assert compared > 0 and len(report.materials) == 6, (compared, report.materials)
    hold("gltf corpus COLOR_0 = bake", 0.0, 0.0,
         "glTF COLOR_0 against a corpus model's Gouraud bake (six materials, colour "
         "material), 32-bit floats", "==")


def test_flat_is_split_vertices_of_each_polygons_color(bpy_clean, tmp_path):
    from classic_shading.addon.lighting import mesh_geometry as mg
    from classic_shading.addon.scene import gather
    from classic_shading.addon.scene.mesh_read import read_evaluated

    scene = builders.classic_demo("FLAT", resolution=SMALL)
    _export(bpy_clean, scene, tmp_path / "flat.glb")
    g = gltf_read.Gltf(tmp_path / "flat.glb")
    state = gather.gather(scene).state
    depsgraph = bpy_clean.context.evaluated_depsgraph_get()
    worst, counts = 0.0, {}
    for name in ("Sphere", "Torus"):
        obj = bpy_clean.data.objects[name]
        arrays = read_evaluated(obj, depsgraph)
        poly = arrays.poly
        # each polygon's lighting point (CENTER: centre and facet normal), world space
        P = mg.transform_points(arrays.matrix_world, mg.face_centers(poly))
        n = mg.transform_normals(arrays.matrix_world, mg.face_normals(poly))
        mat = state.material(obj.material_slots[0].material.name)
        keys = _gl_key(poly.positions.astype(np.float32))
        polygons_of = {}
        for f, (s, t) in enumerate(zip(poly.loop_start, poly.loop_total)):
            for v in poly.corner_vert[s:s + t]:
                polygons_of.setdefault(keys[v].tobytes(), set()).add(f)
        (prim,) = g.primitives(obj.data.name)
        rgb = g.accessor(prim["attributes"]["COLOR_0"])
        pos = g.accessor(prim["attributes"]["POSITION"])
        tri = g.accessor(prim["indices"]).reshape(-1, 3)
        pkeys = pos.view(np.uint8).reshape(len(pos), -1)
        assert (rgb[tri] == rgb[tri[:, :1]]).all()  # one colour per triangle, exactly
        for t in tri[::7]:  # every 7th triangle against the specification
            (f,) = set.intersection(*(polygons_of[pkeys[i].tobytes()] for i in t))
            want = core_reference.color(state, mat, P[f], n[f])
            worst = max(worst, float(np.abs(rgb[t[0]] - want).max()))
        counts[name] = (len(poly.corner_vert), len(pos), len(poly.positions))
    print("flat split vertices (corners, glTF vertices, mesh vertices):", counts)
    for corners, written, shared in counts.values():
        assert shared < written <= corners  # split where polygons meet, merged where equal
    hold("gltf flat COLOR_0 vs spec", worst, FLOAT32_FLOOR,
         "glTF flat COLOR_0 against the specification at each polygon's centre", "<=")


def test_two_sided_and_separate_specular_as_they_render(bpy_clean, tmp_path):
    scene = builders.classic_demo(resolution=SMALL, two_side=True,
                                  color_control="SEPARATE_SPECULAR_COLOR")
    _export(bpy_clean, scene, tmp_path / "two.glb")
    g = gltf_read.Gltf(tmp_path / "two.glb")
    obj = bpy_clean.data.objects["Sphere"]
    mesh = _evaluated(bpy_clean, obj)

    def attribute(name):
        attr = mesh.attributes[name]
        v = np.empty(len(attr.data) * 4, np.float32)
        attr.data.foreach_get("color", v)
        return v.reshape(-1, 4)[:, :3].astype(np.float64)

    # the colour sum, clamped (OpenGL 2.1 section 3.9), per vertex (point domain here)
    front = np.clip(attribute("classic_shading_gouraud")
                    + attribute("classic_shading_gouraud_specular"), 0, 1).astype(np.float32)
    back = np.clip(attribute("classic_shading_gouraud_back")
                   + attribute("classic_shading_gouraud_back_specular"), 0,
                   1).astype(np.float32)
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    index = {k.tobytes(): i for i, k in enumerate(_gl_key(co.reshape(-1, 3)))}
    obj.evaluated_get(bpy_clean.context.evaluated_depsgraph_get()).to_mesh_clear()
    (prim,) = g.primitives(obj.data.name)
    assert g.json["materials"][prim["material"]].get("doubleSided", False) is False
    rgb = g.accessor(prim["attributes"]["COLOR_0"])
    keys = g.accessor(prim["attributes"]["POSITION"]).view(np.uint8).reshape(len(rgb), -1)
    for sign, want in ((1, front), (-1, back)):
        tri = _outward(g, prim, sign)
        assert len(tri) == 64 * 30 * 2 + 64 * 2  # the sphere's triangles, once each way
        for i in np.unique(tri.ravel()):
            assert np.array_equal(rgb[i], want[index[keys[i].tobytes()]]), (sign, i)


def test_linear_colors_are_srgb_decoded(bpy_clean, tmp_path):
    scene = builders.classic_demo(resolution=SMALL)
    _export(bpy_clean, scene, tmp_path / "gl.glb")
    _export(bpy_clean, scene, tmp_path / "lin.glb", linear=True)
    gl, lin = gltf_read.Gltf(tmp_path / "gl.glb"), gltf_read.Gltf(tmp_path / "lin.glb")
    for name in ("Floor", "Sphere", "Torus"):
        (a,), (b,) = gl.primitives(name), lin.primitives(name)
        v = gl.accessor(a["attributes"]["COLOR_0"]).astype(np.float64)
        # IEC 61966-2-1's decoding, written out
        want = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
        got = lin.accessor(b["attributes"]["COLOR_0"])
        assert np.allclose(got, want, rtol=0, atol=2 ** -24), np.abs(got - want).max()


def test_lights_are_the_fits_and_come_back_through_blenders_importer(bpy_clean, tmp_path):
    from classic_shading.addon.interface import convert
    from classic_shading.addon.scene import gather

    scene = builders.classic_demo(resolution=SMALL)
    original = gather.gather(scene).state
    report = _export(bpy_clean, scene, tmp_path / "demo.glb")
    g = gltf_read.Gltf(tmp_path / "demo.glb")
    written = {L["name"]: L for L in g.json["extensions"]["KHR_lights_punctual"]["lights"]}
    for light in original.lights:
        fit = next(f for f in report.lights if f.name == light.name)
        if light.positional:  # the fit over the distances to the exported vertices
            assert fit.attenuation.near > 0 and fit.attenuation.far > fit.attenuation.near
        L = written[light.name]
        assert L["type"] == fit.type
        assert np.isclose(L["intensity"], fit.intensity, rtol=1e-6, atol=0)
        assert np.allclose(L["color"], fit.color, rtol=1e-6, atol=0)
        assert ("range" in L) == (fit.range is not None)
        if fit.range is not None:
            assert np.isclose(L["range"], fit.range, rtol=1e-6, atol=0)
        if fit.type == "spot":
            assert np.isclose(L["spot"]["innerConeAngle"], fit.inner, rtol=1e-6, atol=0)
            assert np.isclose(L["spot"]["outerConeAngle"], fit.outer, rtol=1e-6, atol=0)
        if fit.type == "directional":  # exact: pi x the brightest channel, colour normalised
            assert np.isclose(L["intensity"], math.pi * max(light.diffuse[:3]), rtol=1e-6,
                              atol=0)
        node = g.node(light.name)
        x, y, z = light.position
        if light.positional:
            assert np.allclose(node["translation"], [x, z, -y], rtol=0, atol=1e-6)
    # Blender's own importer, then the conversion: the lights' OpenGL values come back
    builders.clear()
    bpy_clean.ops.import_scene.gltf(filepath=str(tmp_path / "demo.glb"),
                                    export_import_convert_lighting_mode="RAW")
    back = bpy_clean.context.scene
    notes = []
    convert.convert_scene(back, bpy_clean.context.view_layer, notes, world=False)
    state = gather.gather(back).state
    for light in original.lights:
        got = next(L for L in state.lights if L.name == light.name)
        for key in ("type", "ambient", "diffuse", "specular", "constant_attenuation",
                    "linear_attenuation", "quadratic_attenuation", "spot_exponent"):
            assert getattr(got, key) == getattr(light, key), (light.name, key)
        assert np.isclose(got.spot_cutoff, light.spot_cutoff, rtol=1e-6, atol=0)
        assert np.allclose(got.position, light.position, rtol=0, atol=1e-5)
        if light.type != "POINT":
            assert np.allclose(got.direction, light.direction, rtol=0, atol=1e-5)
    for name in ("Matte Floor", "Shiny Gold", "Shiny Red"):
        m = state.material(name)
        assert m.color_material.mode == "EMISSION" and m.texture is None
        assert m.ambient[:3] == m.diffuse[:3] == m.specular[:3] == (0.0, 0.0, 0.0)
        assert any(f"{name}: an unlit" in n for n in notes), notes
    # the lit colour as a colour attribute: COLOR_0 within the importer's storage
    obj = back.objects["Sphere"]
    attr = obj.data.color_attributes[m.color_material.attribute]
    stored = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", stored)
    stored = stored.reshape(-1, 4)[:, :3]
    (prim,) = g.primitives("Sphere")
    rgb = g.accessor(prim["attributes"]["COLOR_0"])
    assert attr.data_type == "BYTE_COLOR" or stored.dtype == np.float32

    def encode(v):  # IEC 61966-2-1: BYTE_COLOR keeps 8-bit sRGB codes of the linear value
        v = np.clip(np.asarray(v, np.float64), 0, 1)
        return np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)

    assert np.isclose(np.sort(encode(stored).ravel()).mean(), np.sort(encode(rgb).ravel()).mean(),
                      rtol=0, atol=0.5 / 255)
    lo, hi = encode(rgb).min(axis=0), encode(rgb).max(axis=0)
    assert (encode(stored) >= lo - 0.5 / 255 - 1e-6).all() and \
        (encode(stored) <= hi + 0.5 / 255 + 1e-6).all()


def test_bad_input_writes_nothing_and_leaves_the_scene(bpy_clean, tmp_path):
    from classic_shading.addon.files import gltf_export
    from classic_shading.addon.lighting.state import StateError

    scene = builders.classic_demo(resolution=SMALL)
    before = _ids(bpy_clean)
    with pytest.raises(StateError, match=r"scene\.obj: extension = '\.obj' is not \.glb"):
        gltf_export.export_gltf(scene, str(tmp_path / "scene.obj"))

    def broken(export_scene, path, fmt):  # Blender's exporter stopping half-way
        with open(path, "wb") as f:
            f.write(b"glTF")
        raise RuntimeError("Error: the exporter failed")

    exporter = gltf_export.run_exporter
    gltf_export.run_exporter = broken
    try:
        with pytest.raises(RuntimeError, match="the exporter failed"):
            gltf_export.export_gltf(scene, str(tmp_path / "x.glb"))
    finally:
        gltf_export.run_exporter = exporter
    for mat in bpy_clean.data.materials:
        mat.classic_shading.use = False
    after_switch = _ids(bpy_clean)
    with pytest.raises(StateError, match="has no mesh with a classic material"):
        gltf_export.export_gltf(scene, str(tmp_path / "none.glb"))
    assert os.listdir(tmp_path) == []  # no file, no temporary folder left
    assert _ids(bpy_clean) == after_switch == before


def test_the_operator_is_in_file_export(bpy_clean, tmp_path):
    builders.classic_demo(resolution=SMALL)
    path = tmp_path / "op.gltf"
    result = bpy_clean.ops.export_scene.classic_gltf(filepath=str(path), file_format="GLTF",
                                                     mode="FLAT", colors="LINEAR")
    assert result == {"FINISHED"}
    assert sorted(os.listdir(tmp_path)) == ["op.bin", "op.gltf"]
    g = gltf_read.Gltf(path)
    assert len(g.json["meshes"]) == 3 and g.json["buffers"][0]["uri"] == "op.bin"
    import bpy

    from classic_shading.addon.interface import io_operators

    drawn = []

    class Layout:
        def operator(self, idname, text=""):
            drawn.append((idname, text))

    assert io_operators._gltf_menu in bpy.types.TOPBAR_MT_file_export._dyn_ui_initialize()
    io_operators._gltf_menu(type("Menu", (), {"layout": Layout()})(), bpy.context)
    assert drawn == [("export_scene.classic_gltf", "glTF with Classic Lighting (.glb, .gltf)")]


def _script(*args):
    return subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "export_gltf.py"),
                           *args], capture_output=True, text=True, timeout=300, cwd=ROOT)


def test_export_gltf_py(bpy_clean, tmp_path):
    builders.classic_demo(resolution=SMALL)
    blend = tmp_path / "demo.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    bad = _script(str(blend), "--output", str(tmp_path / "x.fbx"))
    assert bad.returncode == 2 and bad.stderr.strip().count("\n") == 0, bad.stderr
    assert "--output must end in .glb or .gltf, not '.fbx'" in bad.stderr
    r = _script(str(blend), "--output", str(tmp_path / "out.glb"), "--mode", "flat")
    assert r.returncode == 0, r.stderr[-2000:]
    assert "export_gltf.py: wrote" in r.stdout and "export_gltf.py: warning: Spot: " \
        "attenuation (1, 0, 0) as inverse-square" in r.stderr, (r.stdout, r.stderr[-3000:])
    g = gltf_read.Gltf(tmp_path / "out.glb")
    (prim,) = g.primitives("Sphere")
    tri = g.accessor(prim["indices"]).reshape(-1, 3)
    rgb = g.accessor(prim["attributes"]["COLOR_0"])
    assert (rgb[tri] == rgb[tri[:, :1]]).all()  # --mode flat: one colour per triangle


def test_texture_and_alpha_as_glTF_says_them_and_the_rest_named(bpy_clean, tmp_path):
    """MODULATE as baseColorTexture x COLOR_0 (the image's filter and wrap in the sampler),
    the alpha test GEQUAL as MASK with its cutoff, blending as BLEND; DECAL, fog, GREATER
    and LESS named in the warnings."""
    from scenes import v2

    scene = v2.textured_scene(alpha_test=("GEQUAL", 0.3), filter="NEAREST", wrap="REPEAT")
    report = _export(bpy_clean, scene, tmp_path / "cut.glb")
    g = gltf_read.Gltf(tmp_path / "cut.glb")
    painted = next(m for m in g.json["materials"] if m["name"] == "Painted")
    assert painted["alphaMode"] == "MASK", painted
    assert np.isclose(painted["alphaCutoff"], 0.3, rtol=1e-6, atol=0), painted
    texture = g.json["textures"][painted["pbrMetallicRoughness"]["baseColorTexture"]["index"]]
    sampler = g.json["samplers"][texture["sampler"]]
    assert sampler.get("magFilter") == 9728 and sampler.get("wrapS", 10497) == 10497  # NEAREST
    (prim,) = g.primitives("Board")
    color = g.json["accessors"][prim["attributes"]["COLOR_0"]]
    # with the lit alpha, Blender's exporter stores COLOR_0 as 16-bit normalized integers:
    # the bake to that precision, round(65535 c), and the diffuse alpha 0.9
    assert (color["type"], color["componentType"], color["normalized"]) == ("VEC4", 5123, True)
    codes = g.accessor(prim["attributes"]["COLOR_0"], decode=False)
    baked = _colors_by_position(bpy_clean, bpy_clean.data.objects["Board"],
                                "classic_shading_gouraud")
    keys = g.accessor(prim["attributes"]["POSITION"]).view(np.uint8).reshape(len(codes), -1)
    worst = 0.0
    for i, key in enumerate(keys):
        want = [np.frombuffer(b, np.float32) for b in baked[key.tobytes()]]
        worst = max(worst, min(np.abs(codes[i, :3] / 65535.0 - w).max() for w in want))
    assert (codes[:, 3] == round(0.9 * 65535)).all()
    hold("gltf COLOR_0 16-bit", worst, 0.5 / 65535,
         "glTF COLOR_0 with alpha (16-bit normalized) against the Gouraud bake", "<=")
    assert any("light linking" in w for w in report.warnings), report.warnings
    cases = [(dict(env_mode="DECAL"), "texture environment DECAL has no glTF form"),
             (dict(alpha_test=("GREATER", 0.4)), "alpha test GREATER 0.4 as glTF's MASK"),
             (dict(alpha_test=("LESS", 0.4)), "alpha test LESS 0.4 has no glTF form"),
             (dict(fog={"mode": "LINEAR", "start": 1.0, "end": 9.0}), "fog (LINEAR)"),
             (dict(blend=True), None)]
    for settings, warning in cases:
        scene = v2.textured_scene(**settings)
        report = _export(bpy_clean, scene, tmp_path / "case.glb")
        if warning is not None:
            assert any(warning in w and w.startswith("Painted: ") for w in report.warnings), \
                (warning, report.warnings)
        painted = next(m for m in gltf_read.Gltf(tmp_path / "case.glb").json["materials"]
                       if m["name"] == "Painted")
        want = {"GREATER": "MASK", "LESS": None}.get((settings.get("alpha_test") or "x")[0],
                                                     "BLEND" if settings.get("blend") else None)
        assert painted.get("alphaMode") == want, (settings, painted)


def test_a_per_pixel_scene_exported_gouraud_is_lit_as_the_bake(bpy_clean, tmp_path):
    """The operator's Mode Gouraud on per-pixel materials lights the vertices itself (numpy,
    per corner): the same colours as the Classic Shading modifier's bake of the scene made
    Gouraud, to float32's precision (two float32 evaluations of the equation)."""
    from classic_shading.addon.refresh import update

    scene = builders.classic_demo("PIXEL", resolution=SMALL)
    report = _export(bpy_clean, scene, tmp_path / "lit.glb", mode="GOURAUD")
    assert not any("per-pixel" in w for w in report.warnings)  # asked for: no warning
    for mat in bpy_clean.data.materials:
        mat.classic_shading.mode = "GOURAUD"
    update.update_materials(scene)
    g = gltf_read.Gltf(tmp_path / "lit.glb")
    worst = 0.0
    for name in ("Sphere", "Torus"):
        baked = _colors_by_position(bpy_clean, bpy_clean.data.objects[name],
                                    "classic_shading_gouraud")
        (prim,) = g.primitives(name)
        rgb = g.accessor(prim["attributes"]["COLOR_0"])
        keys = g.accessor(prim["attributes"]["POSITION"]).view(np.uint8).reshape(len(rgb), -1)
        for i, key in enumerate(keys):
            want = [np.frombuffer(b, np.float32) for b in baked[key.tobytes()]]
            worst = max(worst, min(float(np.abs(rgb[i] - w).max()) for w in want))
    hold("gltf numpy Gouraud vs modifier", worst, FLOAT32_FLOOR,
         "glTF COLOR_0 lit by the export (numpy) against the modifier's Gouraud bake")
