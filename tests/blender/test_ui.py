"""The panels draw without error for every kind of light and material (with a recording
layout: Blender draws panels only in a window), and show what they promise."""

import types

import pytest

from classic_shading.addon.interface import preferences, ui
from panel_draw import Layout, draw
from scenes import builders as scenes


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


def sidebar_labels(bpy):
    ctx = dict(scene=bpy.context.scene, view_layer=bpy.context.view_layer)
    return [k for t, k in draw(ui.CLASSIC_SHADING_PT_sidebar, **ctx) if t == "label"]


def started(labels):
    """The line after "Getting started:" (the sidebar draws them in a box), or None."""
    if "Getting started:" not in labels:
        return None
    return labels[labels.index("Getting started:") + 1]


def test_the_sidebar_says_what_to_do_first_until_a_material_is_classic(bpy_clean):
    bpy = bpy_clean
    assert started(sidebar_labels(bpy)) == "Add a camera"  # an empty scene
    scenes.add_camera()
    assert started(sidebar_labels(bpy)) == "Add a light (Sun, Point or Spot)"
    scenes.add_light("Sun", "SUN", (0, 0, 5))
    sphere = scenes.add_sphere(segments=8, rings=4)
    assert started(sidebar_labels(bpy)) == "Give a mesh a material"
    sphere.data.materials.append(scenes.add_material("Plain"))  # not classic yet
    assert started(sidebar_labels(bpy)) == "Press Update Classic Materials"
    bpy.ops.classic_shading.update_materials()  # the button the line names
    assert bpy.data.materials["Plain"].classic_shading.use
    assert started(sidebar_labels(bpy)) is None


def test_documentation_opens_the_shipped_manual_offline(bpy_clean, monkeypatch):
    """The sidebar, the Scene panel and the add-on's preferences have a Documentation button;
    it writes the manual's HTML from docs/ and opens its start page as a file:// address."""
    import os
    import urllib.parse
    import urllib.request
    import webbrowser

    from classic_shading.addon.interface import manual

    ctx = dict(scene=bpy_clean.context.scene, view_layer=bpy_clean.context.view_layer)
    prefs_log = []  # the preferences draw on themselves: their defaults stand in for them
    prefs = types.SimpleNamespace(layout=Layout(prefs_log), default_mode="PIXEL",
                                  auto_refresh=True)
    preferences.ClassicShadingPreferences.draw(prefs, types.SimpleNamespace(**ctx))
    for log in (draw(ui.CLASSIC_SHADING_PT_sidebar, **ctx),
                draw(ui.CLASSIC_SHADING_PT_scene, **ctx), prefs_log):
        assert ("operator", "classic_shading.open_manual") in log, log
        assert ("operator", "wm.url_open") not in log, log  # no website
    opened = []
    monkeypatch.setattr(webbrowser, "open", lambda url, *a, **k: opened.append(url) or True)
    assert bpy_clean.ops.classic_shading.open_manual() == {"FINISHED"}
    assert len(opened) == 1 and opened[0].startswith("file:///"), opened
    path = urllib.request.url2pathname(urllib.parse.urlparse(opened[0]).path)
    assert os.path.basename(path) == "index.html" and os.path.isfile(path), path
    with open(path, encoding="utf-8") as f:
        page = f.read()
    assert "<h1" in page and 'href="course.html"' in page  # the manual's contents
    pages = {p[:-3] + ".html" for p in manual.pages()}
    written = {os.path.relpath(os.path.join(d, f), os.path.dirname(path))
               for d, _, files in os.walk(os.path.dirname(path)) for f in files}
    assert pages <= written, pages - written


def test_texture_color_material_and_fog_panels(bpy_clean):
    bpy = bpy_clean
    scenes.coarse_sphere_scene("GOURAUD")
    mat, obj = bpy.data.materials["Shiny"], bpy.data.objects["Sphere"]
    ctx = dict(scene=bpy.context.scene, material=mat, object=obj)
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_material_texture, **ctx) if t == "prop"]
    assert props == ["use", "image", "uv_map", "env_mode", "filter", "wrap", "format"]
    mat.classic_shading.texture.env_mode = "BLEND"  # only BLEND reads the environment colour
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_material_texture, **ctx) if t == "prop"]
    assert "env_color" in props
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_material_color, **ctx) if t == "prop"]
    assert props == ["use", "attribute", "mode"]
    no_mesh = dict(ctx, object=None)  # no active mesh: the names are typed in
    assert [k for t, k in draw(ui.CLASSIC_SHADING_PT_material_color, **no_mesh)
            if t == "prop"] == ["use", "attribute", "mode"]
    fog = bpy.context.scene.classic_shading.fog
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_scene_fog, **ctx) if t == "prop"]
    assert props == ["use", "mode", "density", "color", "distance"]
    fog.mode = "LINEAR"
    props = [k for t, k in draw(ui.CLASSIC_SHADING_PT_scene_fog, **ctx) if t == "prop"]
    assert props == ["use", "mode", "start", "end", "color", "distance"]
