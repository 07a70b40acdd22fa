"""Operators: the stable entry points that the interface, scripts and tests call."""

import bpy
from bpy.props import EnumProperty

from ..lighting.state import StateError
from ..refresh import update
from .op_scope import object_scope, objects_in_scope, report_warnings, run_reported


class CLASSIC_SHADING_OT_update_materials(bpy.types.Operator):
    """Make or update the classic node trees of the selected or all materials: OpenGL's
    glLight/glMaterial/glLightModel equation as shader nodes. A scene made classic gets the
    OpenGL Look (Raw view) unless you chose a view transform"""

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
        return run_reported(
            self, lambda warnings, refused: update.update_materials(
                scene, targets, context.view_layer, warnings, refused),
            lambda done: f"Classic Shading: {len(done)} material(s) updated")


class CLASSIC_SHADING_OT_bake_gouraud(bpy.types.Operator):
    """Bake the Gouraud colours (glShadeModel(GL_SMOOTH): lit per vertex) and flat lighting
    points (GL_FLAT) of the selected objects, or of all objects with classic Gouraud or flat
    materials. Esc cancels a long bake; an object is written whole or not at all"""

    bl_idname = "classic_shading.bake_gouraud"  # the id of 0.1.0 (it bakes flat too): kept
    bl_label = "Bake Gouraud and Flat Lighting"
    bl_options = {"REGISTER", "UNDO"}

    scope: object_scope("that need a bake", "Every object with a classic Gouraud or flat material")

    _timer = None

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def _objects(self, context):
        from ..refresh import bake

        layer = context.view_layer
        wanted = [o for o in context.scene.objects
                  if bake.wants_bake(o) and update.renders(o, layer)]
        return objects_in_scope(context, self.scope, wanted)

    def execute(self, context):
        objects = self._objects(context)
        return run_reported(
            self, lambda warnings, refused: update.bake_objects(
                context.scene, context.view_layer, objects, warnings, refused),
            lambda done: f"Classic Shading: baked {len(done)} object(s)")

    def invoke(self, context, event):
        """Interactively: one object per step, with progress in the status bar."""
        self._queue = self._objects(context)
        total = sum(len(o.data.vertices) for o in self._queue if o.type == "MESH")
        if len(self._queue) <= 1 or total < 200_000:
            return self.execute(context)
        self._done, self._count = [], len(self._queue)
        wm = context.window_manager
        wm.progress_begin(0, self._count)
        self._timer = wm.event_timer_add(0.01, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        wm = context.window_manager
        if event.type == "ESC":
            self._finish(context)
            self.report({"WARNING"}, f"Classic Shading: bake cancelled after "
                                     f"{len(self._done)} of {self._count} object(s)")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        obj = self._queue.pop(0)
        warnings = []
        try:
            self._done += update.bake_objects(context.scene, context.view_layer, [obj],
                                              warnings)
        except StateError as exc:
            self._finish(context)
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        report_warnings(self, warnings)  # a refused object: the next one is baked
        wm.progress_update(self._count - len(self._queue))
        context.workspace.status_text_set(
            f"Classic Shading: baked {len(self._done)} of {self._count} (Esc to cancel)")
        if self._queue:
            return {"RUNNING_MODAL"}
        self._finish(context)
        self.report({"INFO"}, f"Classic Shading: baked {len(self._done)} object(s)")
        return {"FINISHED"}

    def _finish(self, context):
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
        wm.progress_end()
        context.workspace.status_text_set(None)


class CLASSIC_SHADING_OT_add_node_groups(bpy.types.Operator):
    """Add every Classic Shading node group (ambient, diffuse, Phong and Blinn-Phong
    specular, the three light types) to this file, for wiring by hand"""

    bl_idname = "classic_shading.add_node_groups"
    bl_label = "Add Classic Node Groups"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        from ...node_groups import ensure_all

        groups = ensure_all(update.VERSION)
        for tree in groups.values():
            tree.use_fake_user = True
        self.report({"INFO"}, f"Classic Shading: {len(groups)} node groups")
        return {"FINISHED"}


classes = (CLASSIC_SHADING_OT_update_materials, CLASSIC_SHADING_OT_bake_gouraud,
           CLASSIC_SHADING_OT_add_node_groups)

