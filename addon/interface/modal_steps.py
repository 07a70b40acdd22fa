"""An operator whose work is a stepped computation (``lighting/steps.py``): run whole from a
script or in background mode, a step at a time in the interface, with progress and Esc.

Interactively, ``invoke`` prepares the work (reading Blender's data, which may fail with a
StateError naming what is wrong) and goes modal: each timer event runs steps for about
``STEP_SECONDS``, so that Blender redraws and reads Esc between them, and shows the progress
in the status bar and the cursor's progress (``window_manager.progress_*``, as a long bake
does). Esc closes the computation: nothing has been written by then, since the operator
writes only in ``finish_steps``, after the last step. From a script (``execute``; also
``invoke`` in background mode, where there is no window) the computation runs to its end.
"""

from __future__ import annotations

import time

import bpy

from ..lighting import steps
from ..lighting.state import StateError

STEP_SECONDS = 0.1  # work per timer event: Esc is read at least this often
TIMER_SECONDS = 0.01


class ModalSteps:
    """Mixin for a ``bpy.types.Operator``: subclasses define ``start_steps(context)`` (the
    stepped computation, or a StateError) and ``finish_steps(context, result)`` (writes and
    reports; returns the operator's result set), and ``bl_label`` names the work."""

    _timer = None
    _steps = None

    def execute(self, context):
        try:
            result = steps.run(self.start_steps(context))
        except StateError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        return self.finish_steps(context, result)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        return self.begin_modal(context)

    def begin_modal(self, context):
        """Prepare the work and go modal (``invoke`` with a window)."""
        try:
            self._steps = self.start_steps(context)
        except StateError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0.0, 1.0)
        self._timer = wm.event_timer_add(TIMER_SECONDS, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._stop(context)
            self.report({"WARNING"}, f"{self.bl_label}: cancelled, nothing written")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        deadline = time.perf_counter() + STEP_SECONDS
        try:
            while True:
                progress = next(self._steps)
                if time.perf_counter() >= deadline:
                    break
        except StopIteration as stop:
            self._stop(context)
            return self.finish_steps(context, stop.value)
        except StateError as exc:
            self._stop(context)
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        except BaseException:
            self._stop(context)
            raise
        total = max(progress.total, 1)
        context.window_manager.progress_update(progress.done / total)
        context.workspace.status_text_set(
            f"{self.bl_label}: {progress.stage} {progress.done:,} of {progress.total:,} "
            "(Esc to cancel)")
        return {"RUNNING_MODAL"}

    def cancel(self, context):
        """Blender ends the operator (a file loaded, the window closed): stop, write nothing."""
        self._stop(context)

    def _stop(self, context):
        if self._steps is not None:
            self._steps.close()
            self._steps = None
        if self._timer is not None:
            wm = context.window_manager
            wm.event_timer_remove(self._timer)
            self._timer = None
            wm.progress_end()
            context.workspace.status_text_set(None)
