"""The extension's preferences: the mode new classic materials start in, and whether the
trees and bakes follow the scene by themselves."""

import bpy
from bpy.props import BoolProperty, EnumProperty

from ..scene.settings import ROOT, get  # noqa: F401 (preferences.get: where the panel is)


class ClassicShadingPreferences(bpy.types.AddonPreferences):
    bl_idname = ROOT

    default_mode: EnumProperty(
        name="Default Shading", default="PIXEL",
        description="The mode a material starts in when it is made classic",
        items=[("PIXEL", "Per-Pixel (Phong)", "", 0), ("GOURAUD", "Gouraud", "", 1),
               ("FLAT", "Flat", "", 2)])  # numbered as the material's mode (userpref.blend)
    auto_refresh: BoolProperty(
        name="Automatic Re-Bake", default=True,
        description="Regenerate classic trees and re-bake Gouraud and flat lighting when the "
                    "scene changes. Off: only the Update and Bake buttons do (background "
                    "renders and farms still bring everything up to date before each frame)")

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "default_mode")
        layout.prop(self, "auto_refresh")
        from .manual_ops import draw_button  # the manual, offline (Blender has no such row)

        draw_button(layout)


classes = (ClassicShadingPreferences,)
