"""Operators: the stable entry points that the interface, scripts and tests call."""

import bpy
from bpy.props import EnumProperty

from . import update
from .lighting.state import StateError


class CLASSIC_SHADING_OT_update_materials(bpy.types.Operator):
    """Make or update the classic node trees of the selected or all materials"""

    bl_idname = "classic_shading.update_materials"
    bl_label = "Update Classic Materials"
    bl_options = {"REGISTER", "UNDO"}

    scope: EnumProperty(
        name="Materials", default="ALL",
        items=[("ALL", "All", "Every material on the scene's rendered objects"),
               ("SELECTED", "Selected", "The materials of the selected objects"),
               ("CLASSIC", "Classic", "Only materials that are classic already")])

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        scene = context.scene
        if self.scope == "CLASSIC":
            targets = None
        else:
            targets = update.scene_materials(scene, context.view_layer,
                                             selected_only=self.scope == "SELECTED",
                                             context=context)
        try:
            done = update.update_materials(scene, targets, context.view_layer)
        except StateError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        self.report({"INFO"}, f"Classic Shading: {len(done)} material(s) updated")
        return {"FINISHED"}


class CLASSIC_SHADING_OT_add_node_groups(bpy.types.Operator):
    """Add every Classic Shading node group to this file, for wiring by hand"""

    bl_idname = "classic_shading.add_node_groups"
    bl_label = "Add Classic Node Groups"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        from ..node_groups import ensure_all

        groups = ensure_all(update.VERSION)
        for tree in groups.values():
            tree.use_fake_user = True
        self.report({"INFO"}, f"Classic Shading: {len(groups)} node groups")
        return {"FINISHED"}


CLASSES = (CLASSIC_SHADING_OT_update_materials, CLASSIC_SHADING_OT_add_node_groups)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
