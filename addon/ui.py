"""Panels where Blender users look: Light, Material and Scene properties."""

import bpy

AREA_NOTE = "Area light: lit as a spot (cutoff 90, exponent 1)"


class CLASSIC_SHADING_PT_light(bpy.types.Panel):
    bl_label = "Classic Shading"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.light is not None

    def draw_header(self, context):
        self.layout.prop(context.light.classic_shading, "use", text="")

    def draw(self, context):
        light = context.light
        cs = light.classic_shading
        layout = self.layout
        layout.use_property_split = True
        layout.active = cs.use
        if light.type == "AREA":
            layout.label(text=AREA_NOTE, icon="INFO")
        col = layout.column()
        col.prop(cs, "ambient")
        col.prop(cs, "diffuse")
        col.prop(cs, "specular")
        if light.type in {"POINT", "SPOT", "AREA"}:
            col = layout.column(heading="Attenuation", align=True)
            col.prop(cs, "constant_attenuation")
            col.prop(cs, "linear_attenuation")
            col.prop(cs, "quadratic_attenuation")
        if light.type == "SPOT":
            col = layout.column()
            col.prop(light, "spot_size", text="Cone (cutoff = half)")
            col.prop(cs, "spot_exponent")


class CLASSIC_SHADING_PT_material(bpy.types.Panel):
    bl_label = "Classic Shading"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "material"

    @classmethod
    def poll(cls, context):
        return context.material is not None

    def draw_header(self, context):
        self.layout.prop(context.material.classic_shading, "use", text="")

    def draw(self, context):
        cs = context.material.classic_shading
        layout = self.layout
        layout.use_property_split = True
        layout.active = cs.use
        layout.prop(cs, "mode")
        if cs.mode == "flat":
            layout.prop(cs, "flat_rule")
        layout.prop(cs, "vertex_normals")
        col = layout.column()
        for key in ("emission", "ambient", "diffuse", "specular", "shininess",
                    "specular_model", "full_tree"):
            col.prop(cs, key)
        layout.operator("classic_shading.update_materials", icon="NODETREE").scope = "SELECTED"


class CLASSIC_SHADING_PT_scene(bpy.types.Panel):
    bl_label = "Classic Shading"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "scene"

    def draw(self, context):
        from . import live

        cs = context.scene.classic_shading
        layout = self.layout
        layout.use_property_split = True
        for key in ("ambient", "local_viewer", "two_side", "color_control", "clamp",
                    "opengl_look"):
            layout.prop(cs, key)
        row = layout.row()
        row.operator("classic_shading.update_materials", icon="FILE_REFRESH").scope = "ALL"
        row.operator("classic_shading.bake_gouraud", icon="RENDER_STILL")
        layout.operator("classic_shading.add_node_groups", icon="NODE")
        if live.last_error:
            layout.label(text=live.last_error, icon="ERROR")


CLASSES = (CLASSIC_SHADING_PT_light, CLASSIC_SHADING_PT_material, CLASSIC_SHADING_PT_scene)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
