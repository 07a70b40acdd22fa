"""Panels of the Gouraud error: the heatmap's toggle and legend in the material's Classic
Shading panel, and the measurement, budget and advice line in the sidebar."""

import bpy

from .ui import MaterialSubpanel, SidebarPanel

UNITS = "colour units: 1 = a channel's range (255 levels)"


class CLASSIC_SHADING_PT_material_gouraud_error(MaterialSubpanel, bpy.types.Panel):
    bl_label = "Gouraud Error"

    @classmethod
    def poll(cls, context):
        return context.material is not None and context.material.classic_shading.use

    def draw(self, context):
        from ..trees import heatmap_tree

        mat = context.material
        cs = mat.classic_shading
        layout = self.layout
        if cs.mode != "GOURAUD":
            layout.label(text="The heatmap shows a Gouraud material's error", icon="INFO")
        col = layout.column()
        col.active = cs.mode == "GOURAUD"
        col.prop(cs, "show_gouraud_error")
        col.prop(cs, "gouraud_error_scale")
        node = heatmap_tree.ramp_node(mat) if heatmap_tree.shows(mat) else None
        if node is not None:  # the legend: the ramp the tree uses, from 0 to the scale
            col.template_color_ramp(node, "color_ramp")
            row = col.row()
            scale = cs.gouraud_error_scale
            for value in (0.0, 0.25 * scale, 0.5 * scale, 0.75 * scale):
                row.label(text=f"{value:.3g}")
            row.label(text=f"{scale:.3g}+")
            col.label(text=UNITS)
        if cs.vertex_normals != "BLENDER":
            col.label(text="Compared with per-pixel on Blender's normals", icon="ERROR")


class CLASSIC_SHADING_PT_sidebar_gouraud_error(SidebarPanel, bpy.types.Panel):
    bl_label = "Gouraud Error"
    bl_parent_id = "CLASSIC_SHADING_PT_sidebar"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        from .gouraud_error_op import REPORT_KEY

        scene = context.scene
        layout = self.layout
        layout.prop(scene.classic_shading, "gouraud_error_budget")
        col = layout.column(align=True)
        col.operator("classic_shading.gouraud_error", icon="MOD_SUBSURF")
        col.operator("classic_shading.gouraud_error",
                     text="Select Faces over Budget", icon="RESTRICT_SELECT_OFF").select = True
        line = scene.get(REPORT_KEY)
        if line:  # the last measurement, one part a line: the sidebar is narrow
            for part in str(line).split("; "):
                layout.label(text=part)


classes = (CLASSIC_SHADING_PT_material_gouraud_error, CLASSIC_SHADING_PT_sidebar_gouraud_error)
