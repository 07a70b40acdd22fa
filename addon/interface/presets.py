"""Presets through Blender's preset system, and a headlight.

The tables (OpenGL materials, glLight defaults) and the files' text are pure data in
``addon/lighting/preset_tables.py``; this module finds, applies and writes them.

Presets go through Blender's own preset system. The shipped ones are ``.py`` files under
``presets/classic_shading/{material,light}/`` at the extension root, found through
``bpy.utils.register_preset_path`` (in Blender since 4.2); the user's own ones (the + button,
an ``AddPresetBase`` operator) go to the user's ``scripts/presets/classic_shading/...``. The
menus are ordinary preset menus (``script.execute_preset``); the operators
``classic_shading.apply_material_preset`` / ``apply_light_preset`` apply one by name to a
named material or light, headless included, reading the file's values without running it.
"""

from __future__ import annotations

import os

import bpy
from bpy.props import BoolProperty, EnumProperty, StringProperty

from bl_operators.presets import AddPresetBase

from ..lighting.preset_tables import (
    LIGHT_KEYS,
    LIGHT_SUBDIR,
    MATERIAL_KEYS,
    MATERIAL_SUBDIR,
    shipped_files,
)
from ..refresh import live, refresh_guard

# the extension root, which holds presets/
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHIPPED = os.path.join(ROOT, "presets")


def write_shipped_presets(folder=SHIPPED):
    """(Re)write the shipped preset files from the tables (a developer's tool)."""
    for rel, text in shipped_files().items():
        path = os.path.join(folder, *rel.split("/"))
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)


# --- finding presets ---------------------------------------------------------------------

def _key(name):
    return bpy.path.display_name(name, has_ext=False, title_case=False).casefold().strip()


def preset_files(subdir):
    """{display name: path} of every preset in ``subdir``; the first path found wins (the
    user's presets come before the shipped ones in ``bpy.utils.preset_paths``)."""
    found = {}
    for directory in bpy.utils.preset_paths(subdir):
        for f in sorted(os.listdir(directory)):
            if f.endswith(".py") and not f.startswith("."):
                found.setdefault(bpy.path.display_name(f, title_case=False),
                                 os.path.join(directory, f))
    return found


def find_preset(subdir, name):
    """The path of the preset called ``name``: "Black Plastic", "black_plastic" and
    "Black_Plastic.py" are the same."""
    wanted = _key(os.path.splitext(name)[0] if name.endswith(".py") else name)
    for display, path in preset_files(subdir).items():
        if _key(display) == wanted:
            return path
    return None


def is_shipped(path):
    try:
        return os.path.commonpath([os.path.realpath(path), os.path.realpath(SHIPPED)]) == \
            os.path.realpath(SHIPPED)
    except ValueError:
        return False


class PresetError(ValueError):
    pass


def read_preset(path, owner, keys):
    """The values a preset file sets, read without running it: only the lines Blender's
    preset files have (``import bpy``, ``cs = bpy.context.<owner>.classic_shading``,
    ``cs.<key> = <literal>``) are accepted."""
    import ast

    name = os.path.basename(path)
    with open(path, encoding="utf-8") as f:
        try:
            tree = ast.parse(f.read(), name)
        except SyntaxError as exc:
            raise PresetError(f"{name}: not Python ({exc.msg}, line {exc.lineno})") from None
    define = f"bpy.context.{owner}.classic_shading"
    values = {}
    for stmt in tree.body:
        if isinstance(stmt, ast.Import) and [a.name for a in stmt.names] == ["bpy"]:
            continue
        if isinstance(stmt, ast.Assign) and len(stmt.targets) == 1:
            target = stmt.targets[0]
            if isinstance(target, ast.Name) and target.id == "cs" and \
                    ast.unparse(stmt.value) == define:
                continue
            if isinstance(target, ast.Attribute) and isinstance(target.value, ast.Name) and \
                    target.value.id == "cs" and target.attr in keys:
                try:
                    values[target.attr] = ast.literal_eval(stmt.value)
                    continue
                except ValueError:
                    pass
        raise PresetError(f"{name}, line {stmt.lineno}: not a classic {owner} preset line "
                          f"({ast.unparse(stmt)[:60]!r})")
    return values


def apply_preset(path, settings, owner, keys):
    """Set ``settings`` (a classic property group) from a preset file; all or nothing."""
    values = read_preset(path, owner, keys)
    before = {key: getattr(settings, key) for key in values}
    before = {k: (tuple(v) if not isinstance(v, (int, float, str)) else v)
              for k, v in before.items()}
    with refresh_guard.suspended():
        try:
            for key, value in values.items():
                setattr(settings, key, value)
        except (TypeError, ValueError) as exc:
            for key, value in before.items():
                setattr(settings, key, value)
            raise PresetError(f"{os.path.basename(path)}: {exc}") from None
    live.request_rebuild()
    return values


# Preset menus: one refresh after the whole file, not one per line.
_menu_suspend = []


def _preset_begin(context, filepath):
    cm = refresh_guard.suspended()
    cm.__enter__()
    _menu_suspend.append(cm)


def _preset_end(context, filepath):
    while _menu_suspend:
        _menu_suspend.pop().__exit__(None, None, None)
    live.request_rebuild()


class CLASSIC_SHADING_MT_material_presets(bpy.types.Menu):
    """The classic OpenGL materials (teapots.c) and your own"""

    bl_label = "Material Presets"
    preset_subdir = MATERIAL_SUBDIR
    preset_operator = "script.execute_preset"
    reset_cb = staticmethod(_preset_begin)
    post_cb = staticmethod(_preset_end)
    draw = bpy.types.Menu.draw_preset


class CLASSIC_SHADING_MT_light_presets(bpy.types.Menu):
    """OpenGL's light defaults (GL_LIGHT0, GL_LIGHT1-7) and your own"""

    bl_label = "Light Presets"
    preset_subdir = LIGHT_SUBDIR
    preset_operator = "script.execute_preset"
    reset_cb = staticmethod(_preset_begin)
    post_cb = staticmethod(_preset_end)
    draw = bpy.types.Menu.draw_preset


class _KeepShipped:
    """Shipped presets are read-only, also when the extension runs from a checkout."""

    def remove(self, context, filepath):
        if is_shipped(filepath):
            raise PermissionError(f"{os.path.basename(filepath)} ships with Classic Shading")
        os.remove(filepath)


class CLASSIC_SHADING_OT_material_preset_add(_KeepShipped, AddPresetBase, bpy.types.Operator):
    """Add or remove a classic material preset (emission, ambient, diffuse, specular,
    shininess)"""

    bl_idname = "classic_shading.material_preset_add"
    bl_label = "Add Classic Material Preset"
    preset_menu = "CLASSIC_SHADING_MT_material_presets"
    preset_subdir = MATERIAL_SUBDIR
    preset_defines = ["cs = bpy.context.material.classic_shading"]
    preset_values = [f"cs.{key}" for key in MATERIAL_KEYS]


class CLASSIC_SHADING_OT_light_preset_add(_KeepShipped, AddPresetBase, bpy.types.Operator):
    """Add or remove a classic light preset (ambient, diffuse, specular, attenuation, spot
    exponent)"""

    bl_idname = "classic_shading.light_preset_add"
    bl_label = "Add Classic Light Preset"
    preset_menu = "CLASSIC_SHADING_MT_light_presets"
    preset_subdir = LIGHT_SUBDIR
    preset_defines = ["cs = bpy.context.light.classic_shading"]
    preset_values = [f"cs.{key}" for key in LIGHT_KEYS]


def _context_material(context):
    mat = getattr(context, "material", None)
    if mat is None and getattr(context, "object", None) is not None:
        mat = context.object.active_material
    return mat


def _context_light(context):
    light = getattr(context, "light", None)
    obj = getattr(context, "object", None)
    if light is None and obj is not None and obj.type == "LIGHT":
        light = obj.data
    return light


class CLASSIC_SHADING_OT_apply_material_preset(bpy.types.Operator):
    """Apply a classic material preset by name to a material (the context's by default)"""

    bl_idname = "classic_shading.apply_material_preset"
    bl_label = "Apply Classic Material Preset"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Preset", description="The preset's name, e.g. Gold or "
                                                    "Black Plastic (case and _ do not matter)")
    material: StringProperty(name="Material", description="The material to change (empty: "
                             "the context's material, else the active object's)")
    make_classic: BoolProperty(
        name="Make Classic", default=False,
        description="Also switch Classic Material on and build its tree (default off: only "
                    "the GL_EMISSION, GL_AMBIENT, GL_DIFFUSE, GL_SPECULAR and GL_SHININESS values "
                    "change)")

    def execute(self, context):
        from ..lighting.state import StateError
        from ..refresh import update

        if self.material:
            mat = bpy.data.materials.get(self.material)
            if mat is None:
                self.report({"ERROR"}, f"No material called {self.material!r}")
                return {"CANCELLED"}
        else:
            mat = _context_material(context)
            if mat is None:
                self.report({"ERROR"}, "No material: name one or make one active")
                return {"CANCELLED"}
        path = find_preset(MATERIAL_SUBDIR, self.name)
        if path is None:
            self.report({"ERROR"}, f"No material preset called {self.name!r}; there are: "
                                   + ", ".join(sorted(preset_files(MATERIAL_SUBDIR))))
            return {"CANCELLED"}
        try:
            apply_preset(path, mat.classic_shading, "material", MATERIAL_KEYS)
        except PresetError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if self.make_classic:
            try:
                update.update_materials(context.scene, [mat], context.view_layer)
            except StateError as exc:
                self.report({"ERROR"}, str(exc))
                return {"CANCELLED"}
        self.report({"INFO"}, f"Classic Shading: {mat.name} is now "
                              f"{bpy.path.display_name(path, title_case=False)}")
        return {"FINISHED"}


class CLASSIC_SHADING_OT_apply_light_preset(bpy.types.Operator):
    """Apply a classic light preset by name to a light (the context's by default)"""

    bl_idname = "classic_shading.apply_light_preset"
    bl_label = "Apply Classic Light Preset"
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Preset", description="The preset's name, e.g. GL_LIGHT0")
    light: StringProperty(name="Light", description="The light object or light data to "
                          "change (empty: the context's light)")

    def execute(self, context):
        light = None
        if self.light:
            obj = bpy.data.objects.get(self.light)
            light = obj.data if obj is not None and obj.type == "LIGHT" else \
                bpy.data.lights.get(self.light)
            if light is None:
                self.report({"ERROR"}, f"No light called {self.light!r}")
                return {"CANCELLED"}
        else:
            light = _context_light(context)
            if light is None:
                self.report({"ERROR"}, "No light: name one or make one active")
                return {"CANCELLED"}
        path = find_preset(LIGHT_SUBDIR, self.name)
        if path is None:
            self.report({"ERROR"}, f"No light preset called {self.name!r}; there are: "
                                   + ", ".join(sorted(preset_files(LIGHT_SUBDIR))))
            return {"CANCELLED"}
        try:
            apply_preset(path, light.classic_shading, "light", LIGHT_KEYS)
        except PresetError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Classic Shading: {light.name} is now "
                              f"{bpy.path.display_name(path, title_case=False)}")
        return {"FINISHED"}


class CLASSIC_SHADING_OT_add_headlight(bpy.types.Operator):
    """Add a light parented to the scene camera, at its position and shining along the view
    (it follows the camera)"""

    bl_idname = "classic_shading.add_headlight"
    bl_label = "Add Headlight"
    bl_options = {"REGISTER", "UNDO"}

    type: EnumProperty(
        name="Type", default="POINT",
        items=[("POINT", "Point", "A point light at the camera (OpenGL's headlight: a "
                                  "positional light at the eye)"),
               ("SUN", "Directional", "A directional light along the view"),
               ("SPOT", "Spot", "A spot light at the camera, along the view")])
    name: StringProperty(name="Name", default="Headlight",
                         description="The new light's name (default Headlight)")

    @classmethod
    def poll(cls, context):
        if context.scene is None or context.scene.camera is None:
            cls.poll_message_set("The scene has no camera")
            return False
        return True

    def execute(self, context):
        scene = context.scene
        cam = scene.camera
        data = bpy.data.lights.new(self.name, self.type)
        obj = bpy.data.objects.new(self.name, data)
        collection = context.collection or scene.collection
        collection.objects.link(obj)
        # Blender's lights and cameras both look along their local -Z: the camera's own
        # transform is the headlight's.
        obj.parent = cam
        obj.matrix_parent_inverse.identity()
        obj.location = (0.0, 0.0, 0.0)
        obj.rotation_mode = "XYZ"
        obj.rotation_euler = (0.0, 0.0, 0.0)
        obj.scale = (1.0, 1.0, 1.0)
        layer = context.view_layer
        if layer is not None:
            try:  # (the view layer's object list may not be synced yet inside an operator)
                for other in context.selected_objects:
                    other.select_set(False)
                obj.select_set(True)
                layer.objects.active = obj
            except RuntimeError:
                pass  # not in this view layer (an excluded collection): nothing to select
        live.request_rebuild()
        self.report({"INFO"}, f"Classic Shading: {obj.name} follows {cam.name}")
        return {"FINISHED"}


# --- drawn at the end of the panels of ui.py ---------------------------------------------

def _preset_row(layout, menu, add_operator):
    row = layout.row(align=True)
    row.menu(menu.__name__, text=menu.bl_label, icon="PRESET")
    row.operator(add_operator, text="", icon="ADD")
    row.operator(add_operator, text="", icon="REMOVE").remove_active = True


def draw_material_presets(panel, context):
    layout = panel.layout
    _preset_row(layout, CLASSIC_SHADING_MT_material_presets,
                "classic_shading.material_preset_add")
    op = layout.operator("classic_shading.convert_materials", text="From Blender Material",
                         icon="SHADING_RENDERED")
    op.scope = "ACTIVE"


def draw_light_presets(panel, context):
    layout = panel.layout
    _preset_row(layout, CLASSIC_SHADING_MT_light_presets, "classic_shading.light_preset_add")
    op = layout.operator("classic_shading.convert_lights", text="From Blender Light",
                         icon="LIGHT")
    op.scope = "ACTIVE"


def draw_scene_tools(panel, context):
    row = panel.layout.row()
    row.operator("classic_shading.convert_scene", icon="SHADING_RENDERED")
    row.operator("classic_shading.add_headlight", icon="LIGHT_POINT")


classes = (CLASSIC_SHADING_MT_material_presets, CLASSIC_SHADING_MT_light_presets,
           CLASSIC_SHADING_OT_material_preset_add, CLASSIC_SHADING_OT_light_preset_add,
           CLASSIC_SHADING_OT_apply_material_preset, CLASSIC_SHADING_OT_apply_light_preset,
           CLASSIC_SHADING_OT_add_headlight)


def register():  # after the classes (addon/__init__.py registers them)
    bpy.utils.register_preset_path(ROOT)


def unregister():
    bpy.utils.unregister_preset_path(ROOT)
