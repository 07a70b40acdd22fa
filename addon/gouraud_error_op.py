"""``classic_shading.gouraud_error``: where Gouraud misses, as a face attribute and advice.

For each mesh object with a classic material (the selected ones, or all), the float face
attribute ``classic_shading_gouraud_error`` holds each face's largest |per-pixel - Gouraud|
(max over RGB, as rendered) for the current lights and camera
(``lighting/gouraud_error.py``), and the advice says which faces exceed the scene's error
budget and what subdivision brings the worst under it (``lighting/gouraud_advice.py``).
Everything is computed before anything is written; a user attribute of that name is refused,
never overwritten.
"""

from __future__ import annotations

from dataclasses import dataclass

import bpy
from bpy.props import BoolProperty

import numpy as np

from . import bake, gather, gather_mesh, refresh_guard
from .lighting import gouraud_advice, gouraud_error, reference, steps
from .lighting.state import StateError
from .mesh_read import read_evaluated
from .modal_steps import ModalSteps
from .op_scope import object_scope, objects_in_scope
from .shading_modifier import MODIFIER

ATTRIBUTE = "classic_shading_gouraud_error"
OWN_KEY = "classic_shading_gouraud_error_own"  # mesh ID property: the attribute is ours
REPORT_KEY = "classic_shading_gouraud_advice"  # scene ID property: the last report line


@dataclass
class ObjectError:
    """One object's per-face errors and the advice for them."""

    name: str
    faces: np.ndarray  # (F,) the attribute's values
    advice: gouraud_advice.Advice | None
    triangles: gouraud_error.TriangleErrors
    arrays: object  # mesh_geometry.MeshArrays of the evaluated mesh
    mesh: object  # reference.MeshData (world space)


def has_classic(obj) -> bool:
    return obj.type == "MESH" and any(
        s.material is not None and s.material.classic_shading.use for s in obj.material_slots)


def read_object(obj, depsgraph):
    """What the measurement needs of ``obj``, read from Blender once: its evaluated mesh's
    arrays and the world-space triangles of its classic materials (None: no faces)."""
    arrays = read_evaluated(obj, depsgraph)
    slots = [gather_mesh._settings(s.material) for s in obj.material_slots]
    return arrays, reference.mesh_data_of(arrays, slots)


def measure_steps(name, arrays, mesh, state, budget=None, search=None, whole_advice=True):
    """``measure_object`` stepped (``lighting/steps.py``), on what ``read_object`` read: no
    bpy. Yields Progress ("<name>: triangles", then "<name>: advice, level L"). Without
    ``whole_advice`` the advice is computed only as far as ``summary``'s line needs it
    (``gouraud_advice.uniform_level_steps``: the same line)."""
    F = len(arrays.poly.loop_start)
    if mesh is None:
        empty = gouraud_error.TriangleErrors(np.zeros(0), np.zeros((0, 3)),
                                             gouraud_error.nonfinite.NonFinite())
        return ObjectError(name, np.zeros(F), None, empty, arrays, None)
    tri = yield from gouraud_error.mesh_triangle_error_steps(
        state, mesh, stage=f"{name}: triangles", **(search or {}))
    faces = gouraud_error.face_errors(tri.error, arrays.tri_poly, F)
    advice = None
    if budget is not None:
        advise = gouraud_advice.advise_steps if whole_advice else \
            gouraud_advice.uniform_level_steps
        advice = yield from advise(state, mesh, arrays.tri_poly, F, budget, level0=tri.error,
                                   stage=f"{name}: advice")
    return ObjectError(name, faces, advice, tri, arrays, mesh)


def measure_object(obj, gathered, depsgraph, budget=None, arrays=None,
                   search=None) -> ObjectError:
    """The errors of ``obj``'s evaluated mesh (and the advice, with a ``budget``);
    ``search``: triangle_errors' search settings (default: its own)."""
    if arrays is None:
        arrays, mesh = read_object(obj, depsgraph)
    else:
        slots = [gather_mesh._settings(s.material) for s in obj.material_slots]
        mesh = reference.mesh_data_of(arrays, slots)
    return steps.run(measure_steps(obj.name, arrays, mesh, gathered.state, budget, search))


def check_writable(obj, depsgraph):
    """Raise StateError naming ``obj`` when the attribute cannot be stored on its mesh."""
    bake.check_bakeable(obj)
    mesh = obj.data
    attr = mesh.attributes.get(ATTRIBUTE)
    if attr is not None and not mesh.get(OWN_KEY):
        raise StateError(obj.name, "attribute", ATTRIBUTE,
                         "exists on the mesh but was not made by Classic Shading; rename it")
    evaluated = obj.evaluated_get(depsgraph).data
    if len(evaluated.polygons) != len(mesh.polygons):
        mods = [m.name for m in obj.modifiers if m.show_viewport and m.name != MODIFIER]
        raise StateError(obj.name, "modifiers", mods,
                         "change the number of faces: the error is stored per face of the "
                         "mesh, so apply them (scripts/gouraud_error.py measures the "
                         "evaluated mesh without storing it)")


def write(obj, faces):
    mesh = obj.data
    attr = mesh.attributes.get(ATTRIBUTE)
    if attr is not None and (attr.domain != "FACE" or attr.data_type != "FLOAT"):
        mesh.attributes.remove(attr)
        attr = None
    if attr is None:
        attr = mesh.attributes.new(ATTRIBUTE, "FLOAT", "FACE")
    attr.data.foreach_set("value", np.ascontiguousarray(faces, np.float32))
    mesh[OWN_KEY] = True
    mesh.update_tag()


def select_over(obj, over):
    """Select exactly the faces in ``over`` (object mode), for Edit Mode > Subdivide."""
    mesh = obj.data
    sel = np.zeros(len(mesh.polygons), bool)
    sel[over] = True
    mesh.polygons.foreach_set("select", sel)
    mesh.update_tag()


def summary(results, budget) -> str:
    """One line: the worst face, how many exceed the budget, the subdivision advised."""
    measured = [r for r in results if len(r.faces)]
    if not measured:
        return "Gouraud error: no classic mesh measured"
    worst = max(measured, key=lambda r: r.faces.max())
    face = int(worst.faces.argmax())
    total = sum(len(r.faces) for r in measured)
    over = sum(int((r.faces > budget).sum()) for r in measured)
    line = (f"Gouraud error: worst {worst.faces.max():.3g} on {worst.name} face {face}; "
            f"{over} of {total} faces over {budget:.3g}")
    advices = [r.advice for r in measured if r.advice is not None]
    if over and advices:
        level = max(a.level for a in advices)
        if level <= gouraud_advice.MAX_LEVEL:
            predicted = max(a.predicted for a in advices)
            line += f"; Subdivision level {level} predicted {predicted:.3g}"
        else:
            line += (f"; no Subdivision up to level {gouraud_advice.MAX_LEVEL} brings it "
                     "under (use per-pixel)")
    return line


class CLASSIC_SHADING_OT_gouraud_error(ModalSteps, bpy.types.Operator):
    """Measure where Gouraud shading misses: each face's largest |per-pixel - Gouraud| for the
    current lights and camera, stored as the face attribute classic_shading_gouraud_error,
    with the subdivision that brings the worst face under the scene's error budget. Esc
    cancels a long measurement; nothing is written until it is done"""

    bl_idname = "classic_shading.gouraud_error"
    bl_label = "Measure Gouraud Error"
    bl_options = {"REGISTER", "UNDO"}

    scope: object_scope("with a classic material", "Every object with a classic material")
    select: BoolProperty(
        name="Select Faces over Budget", default=False,
        description="Select the faces whose error exceeds the budget (and no others), for "
                    "Edit Mode > Subdivide")

    @classmethod
    def poll(cls, context):
        return context.scene is not None and context.mode == "OBJECT"

    def _objects(self, context):
        layer = context.view_layer
        wanted = [o for o in context.scene.objects if has_classic(o) and gather.renders(o, layer)]
        return objects_in_scope(context, self.scope, wanted)

    def start_steps(self, context):
        """Everything read from Blender and checked now (a StateError before any step);
        the steps that follow are numpy's."""
        scene, layer = context.scene, context.view_layer
        budget = float(scene.classic_shading.gouraud_error_budget)
        with refresh_guard.suspended():
            layer.update()
        gathered = gather.gather(scene, layer)
        if gathered.state.camera is None:
            raise StateError(scene.name, "camera", None,
                             "is missing: the error depends on the view (add a camera)")
        depsgraph = context.evaluated_depsgraph_get()
        objects = sorted(self._objects(context), key=lambda o: o.name)
        for obj in objects:
            check_writable(obj, depsgraph)
        read = [(o.name, *read_object(o, depsgraph)) for o in objects]
        return self._measure(read, gathered.state, budget, scene.name)

    @staticmethod
    def _measure(read, state, budget, scene):
        results = []
        for name, arrays, mesh in read:
            results.append((yield from measure_steps(name, arrays, mesh, state, budget,
                                                     whole_advice=False)))
        return scene, budget, results

    def finish_steps(self, context, result):
        scene, budget, results = result
        objects = [context.scene.objects.get(r.name) for r in results]
        try:  # the scene may have changed while a long measurement ran: write all or none
            if context.scene.name != scene:
                raise StateError(scene, "current scene", context.scene.name,
                                 "changed during the measurement")
            if context.mode != "OBJECT":
                raise StateError(context.scene.name, "mode", context.mode,
                                 "is not Object Mode: the attribute is written in Object Mode")
            for obj, r in zip(objects, results):
                if obj is None:
                    raise StateError(r.name, "object", None, "was removed during the measurement")
                check_writable(obj, context.evaluated_depsgraph_get())
                if len(obj.data.polygons) != len(r.faces):
                    raise StateError(obj.name, "faces", len(obj.data.polygons),
                                     f"changed during the measurement (measured {len(r.faces)})")
        except StateError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        with refresh_guard.suspended():
            for obj, r in zip(objects, results):
                write(obj, r.faces)
                if self.select:
                    select_over(obj, np.nonzero(r.faces > budget)[0])
        line = summary(results, budget)
        context.scene[REPORT_KEY] = line
        self.report({"INFO"}, line)
        return {"FINISHED"}


classes = (CLASSIC_SHADING_OT_gouraud_error,)
