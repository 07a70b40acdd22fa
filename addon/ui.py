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
        from . import presets  # presets and conversion (addon/presets.py)
        presets.draw_light_presets(self, context)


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
        if cs.mode == "FLAT":
            layout.prop(cs, "flat_rule")
        layout.prop(cs, "vertex_normals")
        col = layout.column()
        for key in ("emission", "ambient", "diffuse", "specular", "shininess",
                    "specular_model", "full_tree"):
            col.prop(cs, key)
        layout.operator("classic_shading.update_materials", icon="NODETREE").scope = "SELECTED"
        from . import presets  # presets and conversion (addon/presets.py)
        presets.draw_material_presets(self, context)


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
        from . import presets  # conversion and headlight (addon/presets.py)
        presets.draw_scene_tools(self, context)


def register():
    for cls in classes():
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes()):
        bpy.utils.unregister_class(cls)


class CLASSIC_SHADING_PT_sidebar(bpy.types.Panel):
    """One place to work: the scene's classic lights and materials, their modes, bake
    state and warnings, and the buttons."""

    bl_label = "Classic Shading"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Classic"

    def draw(self, context):
        from . import bake, live
        from .gather import renders

        scene, layer = context.scene, context.view_layer
        layout = self.layout
        cs = scene.classic_shading
        row = layout.row(align=True)
        row.prop(cs, "local_viewer", toggle=True)
        row.prop(cs, "two_side", toggle=True)
        row.prop(cs, "clamp", toggle=True)
        layout.prop(cs, "opengl_look")

        box = layout.box()
        box.label(text="Lights", icon="LIGHT")
        lights = [o for o in scene.objects if o.type == "LIGHT"]
        for obj in sorted(lights, key=lambda o: o.name):
            row = box.row(align=True)
            row.prop(obj.data.classic_shading, "use", text="")
            icon = {"SUN": "LIGHT_SUN", "POINT": "LIGHT_POINT", "SPOT": "LIGHT_SPOT",
                    "AREA": "LIGHT_AREA"}.get(obj.data.type, "LIGHT")
            text = obj.name + ("" if renders(obj, layer) else " (hidden)")
            row.label(text=text, icon=icon)
            if obj.data.type == "AREA":
                row.label(text="as spot", icon="INFO")
        if not lights:
            box.label(text="No lights")

        box = layout.box()
        box.label(text="Materials", icon="MATERIAL")
        users = {}
        for obj in scene.objects:
            for slot in getattr(obj, "material_slots", ()):
                if slot.material is not None:
                    users.setdefault(slot.material.name, []).append(obj)
        for name in sorted(users):
            mat = bpy.data.materials[name]
            mcs = mat.classic_shading
            row = box.row(align=True)
            row.prop(mcs, "use", text="")
            row.label(text=name)
            sub = row.row(align=True)
            sub.active = mcs.use
            sub.prop(mcs, "mode", text="")
            if mcs.use and mcs.mode in ("GOURAUD", "FLAT"):
                stale = [o.name for o in users[name] if o.type == "MESH" and
                         bake.KEY not in o]
                other = [o.name for o in users[name] if o.type != "MESH"]
                if stale:
                    box.label(text=f"  not baked: {', '.join(stale)}", icon="ERROR")
                if other:
                    box.label(text=f"  not a mesh: {', '.join(other)}", icon="ERROR")
        if not users:
            box.label(text="No materials")
        if live.last_error:
            layout.label(text=live.last_error, icon="ERROR")
        col = layout.column(align=True)
        col.operator("classic_shading.update_materials", icon="FILE_REFRESH").scope = "ALL"
        col.operator("classic_shading.bake_gouraud", icon="RENDER_STILL")
        col.operator("export_scene.classic_gl_lighting", icon="EXPORT")
        col.operator("import_scene.classic_gl_lighting", icon="IMPORT")


def classes():
    return (CLASSIC_SHADING_PT_light, CLASSIC_SHADING_PT_material, CLASSIC_SHADING_PT_scene,
            CLASSIC_SHADING_PT_sidebar)
