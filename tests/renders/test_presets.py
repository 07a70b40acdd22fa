"""Material and light presets through Blender's preset system, and the headlight.

The shipped presets are files under presets/ found through ``bpy.utils.register_preset_path``;
they are applied by the menu's own operator (``script.execute_preset``) and, headless, by
``classic_shading.apply_material_preset`` / ``apply_light_preset``.
"""

import math
import os
import types
import zipfile

import numpy as np
import pytest

from classic_shading.addon.interface import presets
from classic_shading.addon.lighting import preset_tables
from classic_shading.node_groups.node_backend import generated
from harness import measure
from scenes import builders as scenes

pytestmark = pytest.mark.bpy


# Devernay's table as published (name: ambient, diffuse, specular, shininess x 128),
# copied by hand a second time for a few rows, and pewter from McReynolds & Blythe.
SPOT_CHECKS = {
    "Gold": ((0.24725, 0.1995, 0.0745), (0.75164, 0.60648, 0.22648),
             (0.628281, 0.555802, 0.366065), 0.4 * 128),  # 51.2
    "Brass": ((0.329412, 0.223529, 0.027451), (0.780392, 0.568627, 0.113725),
              (0.992157, 0.941176, 0.807843), 0.21794872 * 128),  # 27.8974
    "Cyan Plastic": ((0.0, 0.1, 0.06), (0.0, 0.50980392, 0.50980392),
                     (0.50196078, 0.50196078, 0.50196078), 0.25 * 128),  # 32
    "Yellow Rubber": ((0.05, 0.05, 0.0), (0.5, 0.5, 0.4), (0.7, 0.7, 0.04),
                      0.078125 * 128),  # 10
    "Pearl": ((0.25, 0.20725, 0.20725), (1.0, 0.829, 0.829), (0.296648, 0.296648, 0.296648),
              0.088 * 128),  # 11.264
    "Pewter": ((0.105882, 0.058824, 0.113725), (0.427451, 0.470588, 0.541176),
               (0.333333, 0.333333, 0.521569), 9.84615),
}
NAMES = ["Black Plastic", "Black Rubber", "Brass", "Bronze", "Chrome", "Copper",
         "Cyan Plastic", "Cyan Rubber", "Emerald", "Gold", "Green Plastic", "Green Rubber",
         "Jade", "Obsidian", "Pearl", "Pewter", "Red Plastic", "Red Rubber", "Ruby", "Silver",
         "Turquoise", "White Plastic", "White Rubber", "Yellow Plastic", "Yellow Rubber"]


def rgba(settings, key):
    return tuple(getattr(settings, key))


def approx(values, rel=1e-6, abs=1e-6):  # noqa: A002
    return pytest.approx(values, rel=rel, abs=abs)


def expect_material(cs, name):
    ambient, diffuse, specular, shininess = SPOT_CHECKS[name]
    assert rgba(cs, "ambient") == approx(ambient + (1.0,))
    assert rgba(cs, "diffuse") == approx(diffuse + (1.0,))
    assert rgba(cs, "specular") == approx(specular + (1.0,))
    assert rgba(cs, "emission") == approx((0.0, 0.0, 0.0, 1.0))
    assert cs.shininess == pytest.approx(shininess, abs=1e-5, rel=0)


# --- the table and the shipped files -----------------------------------------------------

def test_table_holds_the_classic_materials():
    assert sorted(preset_tables.MATERIALS) == NAMES
    for name, row in SPOT_CHECKS.items():
        values = preset_tables.material_values(name)
        assert values["ambient"] == approx(row[0] + (1.0,))
        assert values["diffuse"] == approx(row[1] + (1.0,))
        assert values["specular"] == approx(row[2] + (1.0,))
        assert values["shininess"] == pytest.approx(row[3], abs=1e-5, rel=0)
    for name in preset_tables.MATERIALS:
        values = preset_tables.material_values(name)
        assert 0.0 < values["shininess"] <= 128.0
        for key in ("ambient", "diffuse", "specular"):
            assert all(0.0 <= x <= 1.0 for x in values[key])


def test_shipped_files_are_the_tables():
    """presets/ holds exactly what the tables generate (regenerate with
    ``presets.write_shipped_presets()``)."""
    expected = preset_tables.shipped_files()
    found = {}
    for dirpath, dirnames, filenames in os.walk(presets.SHIPPED):
        dirnames[:] = [d for d in dirnames if d != "__pycache__"]
        for f in filenames:
            path = os.path.join(dirpath, f)
            rel = os.path.relpath(path, presets.SHIPPED).replace(os.sep, "/")
            with open(path, encoding="utf-8") as fh:
                found[rel] = fh.read()
    assert sorted(found) == sorted(expected)
    for rel, text in expected.items():
        assert found[rel] == text, f"presets/{rel} differs from the table"


def test_preset_paths_are_registered(registered):
    bpy = registered
    shipped = os.path.realpath(os.path.join(presets.SHIPPED, "classic_shading", "material"))
    assert shipped in [os.path.realpath(p) for p in bpy.utils.preset_paths(
        preset_tables.MATERIAL_SUBDIR)]
    assert sorted(presets.preset_files(preset_tables.MATERIAL_SUBDIR)) == NAMES
    assert sorted(presets.preset_files(preset_tables.LIGHT_SUBDIR)) == ["GL LIGHT0", "GL LIGHT1-7"]
    menu = bpy.types.CLASSIC_SHADING_MT_material_presets
    assert menu.preset_subdir == preset_tables.MATERIAL_SUBDIR
    assert menu.preset_operator == "script.execute_preset"


class Recorder:
    """Stands in for UILayout (Blender draws panels only in a window): records menus and
    operators."""

    def __init__(self, log):
        self.log = log

    def __getattr__(self, name):
        def method(*args, **kwargs):
            if name in ("menu", "operator"):
                self.log.append((name, args[0]))
            if name == "operator":
                return types.SimpleNamespace()
            return Recorder(self.log)
        return method


def drawn(panel_cls, **context):
    log = []
    panel_cls.draw(types.SimpleNamespace(layout=Recorder(log)), types.SimpleNamespace(**context))
    return log


def test_preset_menus_list_the_presets(registered):
    """The menus as Blender draws them (Menu.draw_preset): one execute_preset entry per file."""
    bpy = registered
    for menu, count in ((bpy.types.CLASSIC_SHADING_MT_material_presets, len(NAMES)),
                        (bpy.types.CLASSIC_SHADING_MT_light_presets, 2)):
        log = []
        fake = types.SimpleNamespace(layout=Recorder(log), bl_idname=menu.__name__,
                                     preset_subdir=menu.preset_subdir,
                                     preset_operator=menu.preset_operator)
        fake.path_menu = lambda *a, fake=fake, **k: bpy.types.Menu.path_menu(fake, *a, **k)
        menu.draw(fake, bpy.context)
        assert [k for t, k in log if t == "operator"].count("script.execute_preset") == count


def test_panels_show_the_preset_menus(bpy_clean):
    bpy = bpy_clean
    from classic_shading.addon.interface import ui

    scenes.three_lights_scene()
    scene = bpy.context.scene
    log = drawn(ui.CLASSIC_SHADING_PT_material, material=bpy.data.materials["Shiny"])
    assert ("menu", "CLASSIC_SHADING_MT_material_presets") in log
    assert ("operator", "classic_shading.material_preset_add") in log
    assert ("operator", "classic_shading.convert_materials") in log
    log = drawn(ui.CLASSIC_SHADING_PT_light, light=bpy.data.lights["Spot"])
    assert ("menu", "CLASSIC_SHADING_MT_light_presets") in log
    assert ("operator", "classic_shading.convert_lights") in log
    log = drawn(ui.CLASSIC_SHADING_PT_scene, scene=scene)
    assert ("operator", "classic_shading.convert_scene") in log
    assert ("operator", "classic_shading.add_headlight") in log


# --- applying them -----------------------------------------------------------------------

def test_apply_material_preset_headless(bpy_clean):
    bpy = bpy_clean
    mat = bpy.data.materials.new("Teapot")
    for spelling in ("gold", "Gold", "GOLD.py"):
        mat.classic_shading.diffuse = (0.0, 0.0, 0.0, 1.0)
        bpy.ops.classic_shading.apply_material_preset(name=spelling, material="Teapot")
        expect_material(mat.classic_shading, "Gold")
    for spelling in ("Black Plastic", "black_plastic", "Cyan_Plastic"):
        bpy.ops.classic_shading.apply_material_preset(name=spelling, material="Teapot")
    expect_material(mat.classic_shading, "Cyan Plastic")
    assert not mat.classic_shading.use  # only the values, unless asked
    with pytest.raises(RuntimeError, match="No material preset called 'Unobtainium'"):
        bpy.ops.classic_shading.apply_material_preset(name="Unobtainium", material="Teapot")
    with pytest.raises(RuntimeError, match="No material called"):
        bpy.ops.classic_shading.apply_material_preset(name="Gold", material="Nothing")


def test_apply_material_preset_to_the_active_object_and_make_classic(bpy_clean):
    bpy = bpy_clean
    scene = scenes.three_lights_scene()
    sphere = bpy.data.objects["Sphere"]
    bpy.context.view_layer.objects.active = sphere
    bpy.ops.classic_shading.apply_material_preset(name="Pewter", make_classic=True)
    mat = sphere.active_material
    expect_material(mat.classic_shading, "Pewter")
    assert mat.classic_shading.use
    assert any(generated(n) for n in mat.node_tree.nodes)
    # the tree is the preset's: Cycles renders what the reference computes for it
    m = measure.measure(scene, "cycles")
    at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
    both = m.covered & at_sample.mask
    assert both.sum() > 200
    assert float(np.max(np.abs(m.image[both][:, :3] - at_sample.color[both][:, :3]))) < 2.5e-4


def test_the_menus_operator_applies_a_shipped_preset(bpy_clean):
    """What a click in the preset menu runs: script.execute_preset on the file."""
    bpy = bpy_clean
    mat = bpy.data.materials.new("Gem")
    light = bpy.data.lights.new("Lamp", "SPOT")
    light.classic_shading.spot_exponent = 7.0
    path = os.path.join(presets.SHIPPED, "classic_shading", "material", "Ruby.py")
    with bpy.context.temp_override(material=mat):
        bpy.ops.script.execute_preset(filepath=path,
                                      menu_idname="CLASSIC_SHADING_MT_material_presets")
    cs = mat.classic_shading
    assert rgba(cs, "diffuse") == approx((0.61424, 0.04136, 0.04136, 1.0))
    assert cs.shininess == pytest.approx(76.8)  # 0.6 x 128
    assert bpy.types.CLASSIC_SHADING_MT_material_presets.bl_label == "Ruby"
    path = os.path.join(presets.SHIPPED, "classic_shading", "light", "GL_LIGHT1-7.py")
    with bpy.context.temp_override(light=light):
        bpy.ops.script.execute_preset(filepath=path,
                                      menu_idname="CLASSIC_SHADING_MT_light_presets")
    assert rgba(light.classic_shading, "diffuse") == (0.0, 0.0, 0.0, 1.0)
    assert light.classic_shading.spot_exponent == 0.0


def test_light_presets_are_opengls_defaults(bpy_clean):
    bpy = bpy_clean
    obj = scenes.add_light("Key", "SPOT", (0, 0, 3), diffuse=(0.3, 0.2, 0.1, 1.0),
                           ambient=(0.1, 0.1, 0.1, 1.0), constant_attenuation=2.0,
                           linear_attenuation=0.5, quadratic_attenuation=0.25,
                           spot_exponent=12.0)
    cs = obj.data.classic_shading
    bpy.ops.classic_shading.apply_light_preset(name="GL_LIGHT1-7", light="Key")  # object name
    # glLight's defaults for GL_LIGHT1..7: black everything, attenuation (1, 0, 0), exponent 0
    assert rgba(cs, "ambient") == (0.0, 0.0, 0.0, 1.0)
    assert rgba(cs, "diffuse") == (0.0, 0.0, 0.0, 1.0)
    assert rgba(cs, "specular") == (0.0, 0.0, 0.0, 1.0)
    assert (cs.constant_attenuation, cs.linear_attenuation, cs.quadratic_attenuation) == \
        (1.0, 0.0, 0.0)
    assert cs.spot_exponent == 0.0
    bpy.ops.classic_shading.apply_light_preset(name="gl light0", light=obj.data.name)
    # GL_LIGHT0: white diffuse and specular
    assert rgba(cs, "diffuse") == (1.0, 1.0, 1.0, 1.0)
    assert rgba(cs, "specular") == (1.0, 1.0, 1.0, 1.0)
    assert rgba(cs, "ambient") == (0.0, 0.0, 0.0, 1.0)


def test_user_presets_add_apply_remove(bpy_clean, tmp_path, monkeypatch):
    bpy = bpy_clean
    monkeypatch.setenv("BLENDER_USER_SCRIPTS", str(tmp_path))
    mine = bpy.data.materials.new("Mine")
    cs = mine.classic_shading
    cs.diffuse, cs.specular, cs.shininess = (0.1, 0.2, 0.3, 1.0), (0.4, 0.5, 0.6, 1.0), 17.0
    with bpy.context.temp_override(material=mine):
        bpy.ops.classic_shading.material_preset_add(name="My Paint")
    written = tmp_path / "presets" / "classic_shading" / "material" / "My_Paint.py"
    assert written.exists()
    assert "My Paint" in presets.preset_files(preset_tables.MATERIAL_SUBDIR)
    other = bpy.data.materials.new("Other")
    bpy.ops.classic_shading.apply_material_preset(name="my paint", material="Other")
    assert rgba(other.classic_shading, "diffuse") == approx((0.1, 0.2, 0.3, 1.0))
    assert other.classic_shading.shininess == pytest.approx(17.0)
    # a shipped name cannot be taken, a shipped file cannot be removed
    with bpy.context.temp_override(material=mine):
        bpy.ops.classic_shading.material_preset_add(name="Gold")
        assert not (written.parent / "Gold.py").exists()
        with pytest.raises(RuntimeError):
            bpy.ops.classic_shading.material_preset_add(name="Gold", remove_name=True)
        assert os.path.exists(os.path.join(presets.SHIPPED, "classic_shading", "material",
                                           "Gold.py"))
        bpy.ops.classic_shading.material_preset_add(name="My Paint", remove_name=True)
    assert not written.exists()


def test_apply_reads_preset_files_without_running_them(bpy_clean, tmp_path, monkeypatch):
    """The apply operators read the values; a file that does anything else is refused, and a
    bad value changes nothing."""
    bpy = bpy_clean
    monkeypatch.setenv("BLENDER_USER_SCRIPTS", str(tmp_path))
    folder = tmp_path / "presets" / "classic_shading" / "material"
    folder.mkdir(parents=True)
    witness = tmp_path / "ran"
    (folder / "Evil.py").write_text(
        "import bpy\ncs = bpy.context.material.classic_shading\ncs.shininess = 5.0\n"
        f"open({str(witness)!r}, 'w').write('x')\n")
    (folder / "Short.py").write_text(
        "import bpy\ncs = bpy.context.material.classic_shading\ncs.shininess = 5.0\n"
        "cs.diffuse = (1.0, 2.0)\n")
    mat = bpy.data.materials.new("Target")
    with pytest.raises(RuntimeError, match="not a classic material preset line"):
        bpy.ops.classic_shading.apply_material_preset(name="Evil", material="Target")
    assert not witness.exists()
    with pytest.raises(RuntimeError, match="Short.py"):
        bpy.ops.classic_shading.apply_material_preset(name="Short", material="Target")
    assert mat.classic_shading.shininess == 0.0  # all or nothing
    assert rgba(mat.classic_shading, "diffuse") == approx((0.8, 0.8, 0.8, 1.0))


# --- the headlight -----------------------------------------------------------------------

def test_headlight_follows_the_camera(bpy_clean):
    bpy = bpy_clean
    from classic_shading.addon.scene import gather

    assert not bpy.ops.classic_shading.add_headlight.poll()  # no camera yet
    cam = scenes.add_camera(location=(1.0, -6.0, 2.0),
                            rotation=(math.radians(75), 0.0, math.radians(10)))
    bpy.ops.classic_shading.add_headlight(type="SUN")
    light = bpy.context.view_layer.objects.active
    assert light.type == "LIGHT" and light.data.type == "SUN" and light.parent == cam
    bpy.context.view_layer.update()
    assert np.allclose(np.array(light.matrix_world), np.array(cam.matrix_world), atol=1e-6, rtol=0)
    bpy.ops.classic_shading.add_headlight(type="POINT", name="Eye")
    cam.location = (-2.0, -5.0, 3.0)
    cam.rotation_euler = (math.radians(60), 0.0, math.radians(-30))
    bpy.context.view_layer.update()
    state = gather.gather(bpy.context.scene).state
    view = np.array(cam.matrix_world.to_3x3()) @ np.array((0.0, 0.0, -1.0))
    sun = next(li for li in state.lights if li.name == "Headlight")
    eye = next(li for li in state.lights if li.name == "Eye")
    assert sun.type == "DIRECTIONAL" and sun.fixed_to == "camera"
    assert np.allclose(sun.spot_direction, view, atol=1e-6, rtol=0)  # shines along the view
    assert np.allclose(sun.direction, -view, atol=1e-6, rtol=0)  # towards the light: the eye
    assert eye.type == "POINT" and eye.fixed_to == "camera"
    assert np.allclose(eye.position, (-2.0, -5.0, 3.0), atol=1e-6, rtol=0)


def test_headlight_renders_as_the_reference(bpy_clean):
    """A sphere under the headlight alone, rendered by Cycles against the reference; then
    the camera moves (no regeneration): the drivers carry the parented light along."""
    bpy = bpy_clean
    scene = scenes.three_lights_scene()
    for name in ("Sun", "Point", "Spot"):
        bpy.data.objects.remove(bpy.data.objects[name])
    bpy.ops.classic_shading.add_headlight(type="SPOT")
    bpy.data.objects["Headlight"].data.spot_size = math.radians(10)  # a disc on the sphere
    bpy.ops.classic_shading.update_materials()
    for location in (None, (1.5, -5.5, 1.0)):
        if location is not None:
            cam = scene.camera
            cam.location = location
            cam.rotation_euler = (math.radians(80), 0.0, math.radians(15))
            bpy.context.view_layer.update()
        m = measure.measure(scene, "cycles")
        at_sample = measure.reference_of(scene, measure.cycles_sample_offset())
        both = m.covered & at_sample.mask
        assert both.sum() > 200
        lit = both & (at_sample.color[..., 0] > 0.3)
        assert 20 < lit.sum() < both.sum() - 20  # the cone's disc, not the whole sphere
        diff = np.abs(m.image[..., :3] - at_sample.color[..., :3]).max(axis=-1)
        # away from the cone's edge (a step, where a sub-pixel offset changes everything)
        edge = np.abs(at_sample.color[..., 0] - measure.reference_of(
            scene, (0.0, 0.0)).color[..., 0]) > 1e-3
        print(f"\nheadlight, camera at {tuple(scene.camera.location)}: {int(lit.sum())} lit "
              f"of {int(both.sum())} px, {int((both & edge).sum())} on the cone's edge; max "
              f"|Cycles - reference| elsewhere {float(diff[both & ~edge].max()):.2e}")
        assert float(diff[both & ~edge].max()) < 2.5e-4


# --- shipped in the extension ------------------------------------------------------------

INSTALLED_SCRIPT = r'''
import json, os, sys
zip_path, resources = sys.argv[1], sys.argv[2]
os.environ["BLENDER_USER_RESOURCES"] = resources
import bpy
bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                         enable_on_install=True)
facts = {"paths": bpy.utils.preset_paths("classic_shading/material")}
mat = bpy.data.materials.new("Teapot")
facts["apply"] = sorted(bpy.ops.classic_shading.apply_material_preset(name="Gold",
                                                                      material="Teapot"))
facts["shininess"] = mat.classic_shading.shininess
facts["diffuse"] = list(mat.classic_shading.diffuse)
print("FACTS=" + json.dumps(facts))
sys.stdout.flush()
os._exit(0)
'''


@pytest.mark.slow
def test_installed_extension_ships_and_finds_its_presets(tmp_path):
    """The zip built by Blender's extension tool holds presets/, and the installed
    extension finds and applies them (register_preset_path on the installed folder)."""
    from packages import build_package, installed_facts

    dist = tmp_path / "dist"
    dist.mkdir()
    package = build_package(dist)
    with zipfile.ZipFile(package) as z:
        names = set(z.namelist())
    for rel in preset_tables.shipped_files():
        assert f"presets/{rel}" in names
    resources = tmp_path / "user"
    facts, _ = installed_facts(INSTALLED_SCRIPT, package, tmp_path, resources)
    installed = os.path.join(os.path.realpath(resources), "extensions", "user_default",
                             "classic_shading", "presets", "classic_shading", "material")
    assert [os.path.realpath(p) for p in facts["paths"]] == [installed]
    assert facts["apply"] == ["FINISHED"]
    assert facts["shininess"] == pytest.approx(51.2)
    assert facts["diffuse"] == approx([0.75164, 0.60648, 0.22648, 1.0])
