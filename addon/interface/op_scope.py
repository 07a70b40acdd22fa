"""What the object operators share: which objects a scope names, and how a run reports.

One place, so that bake, the Gouraud error and the material update choose their objects and
turn a StateError or a refused object into the same reports."""

from bpy.props import EnumProperty

from ..lighting.state import StateError


def object_scope(auto, every):
    """The ``scope`` property of an operator over objects: AUTO (the selected ones ``auto``
    describes, or all), SELECTED, or ALL (``every`` says which)."""
    return EnumProperty(
        name="Objects", default="AUTO",
        items=[("AUTO", "Selected or All", f"The selected objects {auto}, or all"),
               ("SELECTED", "Selected", "Only the selected objects"),
               ("ALL", "All", every)])


def objects_in_scope(context, scope, wanted):
    """The objects of ``wanted`` that ``scope`` names: the selected ones for SELECTED (and
    for AUTO when any is selected), else all of them."""
    selected = [o for o in wanted if o.select_get(view_layer=context.view_layer)]
    if scope == "SELECTED" or (scope == "AUTO" and selected):
        return selected
    return wanted


def report_warnings(op, warnings):
    """Each warning (an object refused, a curve skipped) as a WARNING report: the status bar
    shows the last, the Info log lists them all."""
    for w in warnings:
        op.report({"WARNING"}, w)


def run_reported(op, work, info):
    """Run ``work(warnings, refused)`` (it returns what it did) as an operator's execute: a
    StateError, or every object refused, cancels with an ERROR report naming it; else each
    warning is reported and ``info(done)`` is the closing INFO line."""
    warnings, refused = [], []
    try:
        done = work(warnings, refused)
    except StateError as exc:
        op.report({"ERROR"}, str(exc))
        return {"CANCELLED"}
    if refused and not done:  # nothing could be done: an error, naming each object
        op.report({"ERROR"}, "\n".join(warnings))
        return {"CANCELLED"}
    report_warnings(op, warnings)
    op.report({"INFO"}, info(done))
    return {"FINISHED"}
