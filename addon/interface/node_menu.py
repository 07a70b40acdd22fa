"""Shader editor > Add > Classic Shading: every named group, before anything is generated.

Blender's own Add > Group lists only the groups a file already has; this submenu lists the
Classic groups always, and choosing one builds it (from the equation, as *Add Classic Node
Groups* does) when the file lacks it, then adds a group node at the mouse. The submenu hangs
on ``NODE_MT_shader_node_add_all``, the shader part of the Add menu in Blender 4.2 to 5.3.
"""

import bpy
from bpy.props import StringProperty

from ...node_groups import TERMS


def add_group_node(tree, name, location=(0.0, 0.0)):
    """A group node of the Classic group ``name`` in ``tree`` at ``location``, the group
    built first if the file lacks it (or holds an outdated one); returns the node."""
    from ...node_groups.node_backend import ensure_group
    from ..refresh.update import VERSION

    if name not in TERMS:
        raise KeyError(f"{name!r} is not a Classic node group (one of {', '.join(TERMS)})")
    group = ensure_group(name, TERMS[name], VERSION)
    for node in tree.nodes:
        node.select = False
    node = tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    if hasattr(group, "default_group_node_width"):  # 5.x: the width Add > Group gives it
        node.width = group.default_group_node_width
    node.location = location
    node.select = True
    tree.nodes.active = node
    return node


class CLASSIC_SHADING_OT_add_node_group(bpy.types.Operator):
    """Add a Classic node group to the edited shader tree, building the group if the file
    does not have it yet"""

    bl_idname = "classic_shading.add_node_group"
    bl_label = "Add Classic Node Group"
    bl_options = {"REGISTER", "UNDO"}

    group: StringProperty(name="Group", description="The Classic node group to add")

    @classmethod
    def poll(cls, context):
        space = context.space_data
        if space is None or space.type != "NODE_EDITOR" or space.tree_type != "ShaderNodeTree":
            cls.poll_message_set("Needs the shader editor")
            return False
        if space.edit_tree is None or not space.edit_tree.is_editable:
            cls.poll_message_set("No editable node tree")
            return False
        return True

    def invoke(self, context, event):
        space = context.space_data  # the node goes where the mouse is, as Blender's own do
        if context.region is not None and context.region.type == "WINDOW":
            space.cursor_location_from_region(event.mouse_region_x, event.mouse_region_y)
        else:
            space.cursor_location = space.edit_tree.view_center
        result = self.execute(context)
        if result == {"FINISHED"}:  # the new node follows the mouse, as Add > Group's do
            bpy.ops.node.translate_attach_remove_on_cancel("INVOKE_DEFAULT")
        return result

    def execute(self, context):
        space = context.space_data
        try:
            add_group_node(space.edit_tree, self.group, tuple(space.cursor_location))
        except KeyError as exc:
            self.report({"ERROR"}, str(exc.args[0]))
            return {"CANCELLED"}
        return {"FINISHED"}


class NODE_MT_classic_shading_add(bpy.types.Menu):
    """The Classic node groups (ambient, diffuse, specular, lights, ...)"""

    bl_idname = "NODE_MT_classic_shading_add"
    bl_label = "Classic Shading"

    def draw(self, context):
        layout = self.layout
        for name in TERMS:
            props = layout.operator(CLASSIC_SHADING_OT_add_node_group.bl_idname,
                                    text=name)
            props.group = name


def _draw_submenu(self, context):
    if getattr(context.space_data, "tree_type", None) == "ShaderNodeTree":
        self.layout.separator()
        self.layout.menu(NODE_MT_classic_shading_add.bl_idname)


classes = (CLASSIC_SHADING_OT_add_node_group, NODE_MT_classic_shading_add)
HOST = "NODE_MT_shader_node_add_all"  # the shader part of Add (space_node.NODE_MT_add)


def register():  # after the classes (addon/__init__.py registers them)
    getattr(bpy.types, HOST).append(_draw_submenu)


def unregister():
    getattr(bpy.types, HOST).remove(_draw_submenu)
