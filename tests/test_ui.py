"""The panels draw without error for every kind of light and material (with a recording
layout: Blender draws panels only in a window), and show what they promise."""

import types

import pytest

import _scenes as scenes
from classic_shading.addon import preferences, ui


class Layout:
    """Stands in for UILayout: records the properties and operators drawn."""

    def __init__(self, log):
        self.log = log
        self.use_property_split = False
        self.active = True

    def __getattr__(self, name):
        def method(*args, **kwargs):
            if name == "prop":
                owner, key = args[0], args[1]
                assert hasattr(owner, key), key  # a property that does not exist
                self.log.append(("prop", key))
            elif name == "operator":
                self.log.append(("operator", args[0]))
                return types.SimpleNamespace()
            elif name == "label":
                self.log.append(("label", kwargs.get("text", "")))
            return Layout(self.log)
        return method


def draw(panel_cls, **context):
    log = []
    panel = types.SimpleNamespace(layout=Layout(log))  # Blender makes panels itself
    ctx = types.SimpleNamespace(**context)
    if "poll" in panel_cls.__dict__ and not panel_cls.poll(ctx):
        return None
    if "draw_header" in panel_cls.__dict__:
        panel_cls.draw_header(panel, ctx)
    panel_cls.draw(panel, ctx)
    return log


@pytest.mark.parametrize("kind", ["SUN", "POINT", "SPOT", "AREA"])
def test_light_panel(bpy_clean, kind):
    obj = scenes.add_light("L", kind, (0, 0, 1))
    log = draw(ui.CLASSIC_SHADING_PT_light, light=obj.data)
    props = [k for t, k in log if t == "prop"]
    assert {"use", "ambient", "diffuse", "specular"} <= set(props)
    assert ("spot_exponent" in props) == (kind == "SPOT")
    assert ("constant_attenuation" in props) == (kind != "SUN")
    assert (("label", ui.AREA_NOTE) in log) == (kind == "AREA")


def test_material_scene_and_sidebar_panels(bpy_clean):
    bpy = bpy_clean
    scenes.coarse_sphere_scene("GOURAUD")
    text = bpy.data.objects.new("Title", bpy.data.curves.new("Title", "FONT"))
    text.data.materials.append(bpy.data.materials["Shiny"])
    bpy.context.scene.collection.objects.link(text)
    ctx = dict(scene=bpy.context.scene, view_layer=bpy.context.view_layer,
               material=bpy.data.materials["Shiny"])
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_material, **ctx) if t == "prop"]
    assert {"mode", "vertex_normals", "shininess", "specular_model", "full_tree"} <= set(props)
    scene_log = draw(ui.CLASSIC_SHADING_PT_scene, **ctx)
    assert ("prop", "opengl_look") in scene_log
    assert ("operator", "classic_shading.bake_gouraud") in scene_log
    side = draw(ui.CLASSIC_SHADING_PT_sidebar, **ctx)
    labels = [k for t, k in side if t == "label"]
    assert "Point" in labels and "Sun" in labels and "Shiny" in labels
    assert "  not baked: Sphere" in labels  # nothing baked yet: the operator was not run
    assert "  not a mesh: Title" in labels
    bpy.ops.classic_shading.update_materials()
    labels = [k for t, k in draw(ui.CLASSIC_SHADING_PT_sidebar, **ctx) if t == "label"]
    assert "  not baked: Sphere" not in labels
    ops = [k for t, k in side if t == "operator"]
    assert {"classic_shading.update_materials", "classic_shading.bake_gouraud",
            "export_scene.classic_gl_lighting", "import_scene.classic_gl_lighting"} <= set(ops)


def test_preferences_defaults_from_a_checkout(bpy_clean):
    assert preferences.ROOT == "classic_shading"  # the root package (tests load it so)
    prefs = preferences.get()
    assert prefs.default_mode == "PIXEL" and prefs.auto_refresh is True
