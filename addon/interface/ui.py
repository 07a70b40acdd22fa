"""Panels where Blender users look: Light, Material and Scene properties, and the 3D
viewport's sidebar (with a first step while the scene has no classic material, and the
manual's Documentation button)."""

import bpy

from .manual_ops import draw_button as draw_manual

AREA_NOTE = "Area light: lit as a spot (cutoff 90, exponent 1)"


def getting_started(scene):
    """What to do first, while the scene has no classic material (None once it has one)."""
    objects = list(scene.objects)
    mats = [s.material for o in objects for s in getattr(o, "material_slots", ())
            if s.material is not None]
    if any(m.classic_shading.use for m in mats):
        return None
    if scene.camera is None:
        return "Add a camera"
    if not any(o.type == "LIGHT" for o in objects):
        return "Add a light (Sun, Point or Spot)"
    if not mats:
        return "Give a mesh a material"
    return PRESS_UPDATE


PRESS_UPDATE = "Press Update Classic Materials"


class PropertiesPanel:
    """Mixin of the panels in the Properties editor (Blender reads the bl_ settings and poll
    through the bases)."""

    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"


class SidebarPanel:
    """Mixin of the panels in the 3D viewport's sidebar, under its Classic tab."""

    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Classic"


class _SettingsPanel(PropertiesPanel):
    """Mixin of the Light and Material panels: the classic settings of ``context.<id_name>``,
    switched on in the header."""

    bl_label = "Classic Shading"
    id_name = ""

    @classmethod
    def poll(cls, context):
        return getattr(context, cls.id_name) is not None

    def draw_header(self, context):
        self.layout.prop(getattr(context, self.id_name).classic_shading, "use", text="")


def _settings_layout(layout, cs):
    """The layout of a Light or Material panel, greyed out while its settings are off."""
    layout.use_property_split = True
    layout.active = cs.use
    return layout


class CLASSIC_SHADING_PT_light(_SettingsPanel, bpy.types.Panel):
    bl_context = "data"
    id_name = "light"

    def draw(self, context):
        light = context.light
        cs = light.classic_shading
        layout = _settings_layout(self.layout, cs)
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
        from . import presets  # presets and conversion (addon/interface/presets.py)
        presets.draw_light_presets(self, context)


class CLASSIC_SHADING_PT_material(_SettingsPanel, bpy.types.Panel):
    bl_context = "material"
    id_name = "material"

    def draw(self, context):
        cs = context.material.classic_shading
        layout = _settings_layout(self.layout, cs)
        layout.prop(cs, "mode")
        if cs.mode == "FLAT":
            layout.prop(cs, "flat_rule")
        layout.prop(cs, "vertex_normals")
        col = layout.column()
        for key in ("emission", "ambient", "diffuse", "specular", "shininess",
                    "specular_model", "full_tree"):
            col.prop(cs, key)
        layout.operator("classic_shading.update_materials", icon="NODETREE").scope = "SELECTED"
        from . import presets  # presets and conversion (addon/interface/presets.py)
        presets.draw_material_presets(self, context)


def _mesh_of(context):
    """The active object's mesh, where the UV map and colour attribute are chosen from."""
    obj = getattr(context, "object", None)
    data = getattr(obj, "data", None) if obj is not None else None
    return data if isinstance(data, bpy.types.Mesh) else None


def _prop_from_mesh(layout, context, data, key, collection):
    """``data.key`` chosen from the active mesh's ``collection``, or typed in without one."""
    mesh = _mesh_of(context)
    if mesh is not None:
        layout.prop_search(data, key, mesh, collection)
    else:
        layout.prop(data, key)


class MaterialSubpanel(PropertiesPanel):
    """Mixin of the folded panels under the material's Classic Shading panel."""

    bl_context = "material"
    bl_parent_id = "CLASSIC_SHADING_PT_material"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context):
        return context.material is not None


class _PartSubpanel(MaterialSubpanel):
    """Mixin of the sub-panels of a material part (``part_name`` of its classic settings),
    with its own ``use`` toggled in the header."""

    part_name = ""

    def draw_header(self, context):
        part = getattr(context.material.classic_shading, self.part_name)
        self.layout.prop(part, "use", text="")

    def _part_layout(self, context):
        """The part and its layout, greyed out unless both the material and the part are
        on."""
        cs = context.material.classic_shading
        part = getattr(cs, self.part_name)
        layout = self.layout
        layout.use_property_split = True
        layout.active = cs.use and part.use
        return part, layout


class CLASSIC_SHADING_PT_material_texture(_PartSubpanel, bpy.types.Panel):
    """glTexImage2D + glTexEnvi: the texture combined with the lit colour per fragment."""

    bl_label = "Texture"
    part_name = "texture"

    def draw(self, context):
        t, layout = self._part_layout(context)
        layout.prop(t, "image")
        _prop_from_mesh(layout, context, t, "uv_map", "uv_layers")
        layout.prop(t, "env_mode")
        if t.env_mode == "BLEND":
            layout.prop(t, "env_color")
        for key in ("filter", "wrap", "format"):
            layout.prop(t, key)


class CLASSIC_SHADING_PT_material_color(_PartSubpanel, bpy.types.Panel):
    """glColorMaterial: a colour attribute of the mesh as the per-vertex colour."""

    bl_label = "Colour Material"
    part_name = "color_material"

    def draw(self, context):
        cm, layout = self._part_layout(context)
        _prop_from_mesh(layout, context, cm, "attribute", "color_attributes")
        layout.prop(cm, "mode")


class CLASSIC_SHADING_PT_material_alpha(MaterialSubpanel, bpy.types.Panel):
    """glAlphaFunc and glBlendFunc: what the fragment's alpha does (cut-outs, glass)."""

    bl_label = "Alpha"

    def draw(self, context):
        cs = context.material.classic_shading
        a, layout = cs.alpha, self.layout
        layout.use_property_split = True
        layout.active = cs.use
        layout.prop(a, "test")
        col = layout.column()
        col.active = a.test
        col.prop(a, "func")
        col.prop(a, "ref")
        layout.prop(a, "blend")


class CLASSIC_SHADING_PT_scene(PropertiesPanel, bpy.types.Panel):
    bl_label = "Classic Shading"
    bl_context = "scene"

    def draw(self, context):
        from ..refresh import live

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
        from . import presets  # conversion and headlight (addon/interface/presets.py)
        presets.draw_scene_tools(self, context)
        draw_manual(layout)


class CLASSIC_SHADING_PT_scene_fog(PropertiesPanel, bpy.types.Panel):
    """glFog: the scene's fog, applied per fragment after texturing and the colour sum."""

    bl_label = "Fog"
    bl_context = "scene"
    bl_parent_id = "CLASSIC_SHADING_PT_scene"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context):
        self.layout.prop(context.scene.classic_shading.fog, "use", text="")

    def draw(self, context):
        f = context.scene.classic_shading.fog
        layout = self.layout
        layout.use_property_split = True
        layout.active = f.use
        layout.prop(f, "mode")
        if f.mode == "LINEAR":
            col = layout.column(align=True)
            col.prop(f, "start")
            col.prop(f, "end")
        else:
            layout.prop(f, "density")
        layout.prop(f, "color")
        layout.prop(f, "distance")


class CLASSIC_SHADING_PT_sidebar(SidebarPanel, bpy.types.Panel):
    """One place to work: the scene's classic lights and materials, their modes, bake
    state and warnings, and the buttons."""

    bl_label = "Classic Shading"

    def draw(self, context):
        from ..refresh import bake, live
        from ..scene.gather import renders

        scene, layer = context.scene, context.view_layer
        layout = self.layout
        cs = scene.classic_shading
        first = getting_started(scene)
        if first:  # what to do first, on two lines: a narrow sidebar clips long labels
            box = layout.box()
            box.label(text="Getting started:", icon="INFO")
            box.label(text=first)
            if first == PRESS_UPDATE:
                box.operator("classic_shading.update_materials", icon="FILE_REFRESH")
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
        draw_manual(layout)


classes = (CLASSIC_SHADING_PT_light, CLASSIC_SHADING_PT_material,
           CLASSIC_SHADING_PT_material_texture, CLASSIC_SHADING_PT_material_color,
           CLASSIC_SHADING_PT_material_alpha,
           CLASSIC_SHADING_PT_scene, CLASSIC_SHADING_PT_scene_fog, CLASSIC_SHADING_PT_sidebar)
