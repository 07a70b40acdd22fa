"""Errors of the automatic refresh where Blender users look: the status bar and Info log.

A timer or a handler cannot report (only an operator can), and an operator run from Python
keeps its reports to itself -- unless it goes modal: then the window manager takes them over
and shows them in the status bar and the Info editor. So the refresh invokes this tiny modal
operator in the first window; it reports at its first timer event. In background mode
(scripts, farms) there is no window, and stderr (where live.py prints) is the place.
"""

import bpy
from bpy.props import EnumProperty, StringProperty


def to_interface(message, level="ERROR") -> bool:
    """Show ``message`` in the status bar and the Info log; False where there is no window
    (background mode) or the report could not be made (the refresh never fails on it)."""
    wm = bpy.context.window_manager
    if bpy.app.background or wm is None or not wm.windows:
        return False
    window = wm.windows[0]
    try:
        with bpy.context.temp_override(window=window, screen=window.screen):
            bpy.ops.classic_shading.report("INVOKE_DEFAULT", message=message, level=level)
    except (RuntimeError, TypeError) as exc:
        print(f"Classic Shading: could not report in the interface: {exc}")
        return False
    return True


class CLASSIC_SHADING_OT_report(bpy.types.Operator):
    """Show a message of the automatic refresh in the status bar and the Info log"""

    bl_idname = "classic_shading.report"
    bl_label = "Classic Shading Report"
    bl_options = {"INTERNAL"}

    message: StringProperty(name="Message", options={"SKIP_SAVE"})
    level: EnumProperty(name="Level", default="ERROR", items=[
        ("ERROR", "Error", ""), ("WARNING", "Warning", ""), ("INFO", "Info", "")])

    def invoke(self, context, event):
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.0, window=context.window)
        wm.modal_handler_add(self)  # modal: the window manager will own the report
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        context.window_manager.event_timer_remove(self._timer)
        return self.execute(context)

    def execute(self, context):
        self.report({self.level}, self.message)
        return {"FINISHED"}


classes = (CLASSIC_SHADING_OT_report,)
