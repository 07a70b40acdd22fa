"""Where Gouraud misses, in Blender: the face attribute written by
``classic_shading.gouraud_error``, the heatmap material against two renders, live and in a
saved file without the extension, and the advice on a sphere at three tessellations."""

import re
from types import SimpleNamespace

import numpy as np
import pytest

import gouraud_error as script
from classic_shading.addon.interface import gouraud_error_op
from classic_shading.addon.lighting import gouraud_error
from classic_shading.addon.scene import gather, gather_mesh
from classic_shading.addon.scene.mesh_read import read_evaluated
from classic_shading.addon.trees import heatmap_tree
from fresh_process import render_fresh
from gouraud_error_reference import RATIO, dense_max, spec_error
from scenes import builders as scenes
from tolerances import FLOAT32_FLOOR


def _world_triangles(scene, obj):
    """The scene's state, and ``obj``'s evaluated triangles in world space and its arrays."""
    import bpy

    bpy.context.view_layer.update()
    depsgraph = bpy.context.evaluated_depsgraph_get()
    arrays = read_evaluated(obj, depsgraph)
    mesh = gather_mesh.mesh_data(obj, depsgraph)
    return gather.gather(scene).state, mesh, arrays


def test_operator_writes_the_face_attribute_against_a_dense_evaluation(bpy_clean):
    scene = scenes.highlight_sphere_scene(12, 6)
    bpy_clean.ops.classic_shading.update_materials()
    scene.classic_shading.gouraud_error_budget = 0.05
    assert bpy_clean.ops.classic_shading.gouraud_error(select=True) == {"FINISHED"}
    obj = bpy_clean.data.objects["Sphere"]
    attr = obj.data.attributes[gouraud_error_op.ATTRIBUTE]
    assert (attr.domain, attr.data_type) == ("FACE", "FLOAT")
    values = np.empty(len(obj.data.polygons), np.float32)
    attr.data.foreach_get("value", values)
    assert np.isfinite(values).all() and values.min() >= 0.0
    state, mesh, arrays = _world_triangles(scene, obj)
    mat = state.material("Shiny")
    # the six worst faces: the value is the error at a point of the face (recomputed there
    # from gl_spec alone: no overstatement), and close to the dense float64 maximum
    named = gouraud_error.mesh_triangle_errors(state, mesh)
    ratios = []
    for face in np.argsort(-values)[:6]:
        tris = np.nonzero(arrays.tri_poly == face)[0]
        t = tris[np.argmax(named.error[tris])]
        at = spec_error(state, mat, mesh.corners[t], mesh.normals[t], named.bary[t])
        assert abs(at - values[face]) <= 1e-6 * at + 1e-9, (face, at, values[face])
        true = max(dense_max(state, mat, mesh.corners[t], mesh.normals[t], m=300,
                             fine=30000) for t in tris)
        ratios.append(values[face] / true)
    print(f"\nattribute of the 6 worst faces / dense float64 maximum: min {min(ratios):.6f}, "
          f"max {max(ratios):.6f} (above 1: the dense grid fell short); worst "
          f"{values.max():.4g}")
    assert min(ratios) >= RATIO
    over = values > 0.05
    selected = np.zeros(len(values), bool)
    obj.data.polygons.foreach_get("select", selected)
    assert over.any() and (selected == over).all()
    line = scene[gouraud_error_op.REPORT_KEY]
    assert line.startswith(f"Gouraud error: worst {values.max():.3g} on Sphere face "
                           f"{int(values.argmax())}; {int(over.sum())} of {len(values)} faces")


def test_a_user_attribute_of_that_name_is_refused(bpy_clean):
    scene = scenes.highlight_sphere_scene(8, 4)
    bpy_clean.ops.classic_shading.update_materials()
    mesh = bpy_clean.data.objects["Sphere"].data
    mine = mesh.attributes.new(gouraud_error_op.ATTRIBUTE, "FLOAT", "FACE")
    mine.data.foreach_set("value", np.full(len(mesh.polygons), 7.0, np.float32))
    with pytest.raises(RuntimeError) as info:
        bpy_clean.ops.classic_shading.gouraud_error()
    assert "Sphere: attribute = 'classic_shading_gouraud_error' exists on the mesh but was " \
           "not made by Classic Shading" in str(info.value)
    values = np.empty(len(mesh.polygons), np.float32)
    mesh.attributes[gouraud_error_op.ATTRIBUTE].data.foreach_get("value", values)
    assert (values == 7.0).all()
    assert gouraud_error_op.REPORT_KEY not in scene


def _grey_ramp(mat):
    """The heatmap's ramp made black (0) to white (1): the render is then error / scale."""
    r = heatmap_tree.ramp_node(mat).color_ramp
    while len(r.elements) > 1:
        r.elements.remove(r.elements[-1])
    r.elements[0].position, r.elements[0].color = 0.0, (0.0, 0.0, 0.0, 1.0)
    r.elements.new(1.0).color = (1.0, 1.0, 1.0, 1.0)


def _heatmap_against_two_renders(scene, mat, scale):
    err, covered = script.two_renders(scene)
    mat.classic_shading.mode = "GOURAUD"
    mat.classic_shading.show_gouraud_error = True
    mat.classic_shading.gouraud_error_scale = scale
    import bpy

    bpy.ops.classic_shading.update_materials()
    ramp = script.render(scene)
    _grey_ramp(mat)
    grey = script.render(scene)
    covered &= (ramp[..., 3] > 0.999)
    d_grey = np.abs(grey[..., 0] - np.minimum(err / scale, 1.0))[covered] * scale
    d_ramp = np.abs(ramp[..., :3] - script.ramp_colors(err / scale)).max(axis=2)[covered]
    return err, covered, float(d_grey.max()), float(d_ramp.max())


# Where a renderer samples a Color Ramp through a table of 256 entries (EEVEE's GPU ramp
# does), interpolated linearly, the legend's inner stops (0.25, 0.5, 0.75, between entries)
# are cut by at most (slope change) x (entry spacing) / 4 = 8 x (1/255) / 4 = 7.8e-3 of a
# channel; Cycles on the CPU measured 0.
RAMP_TABLE = 8.0 / 255.0 / 4.0


def test_heatmap_render_is_the_difference_of_two_renders(bpy_clean):
    scene = scenes.coarse_sphere_scene("PIXEL")
    mat = bpy_clean.data.materials["Shiny"]
    err, covered, d_grey, d_ramp = _heatmap_against_two_renders(scene, mat, 1.0)
    print(f"\nheatmap (scale 1, black-to-white ramp) against |per-pixel - Gouraud| from two "
          f"Cycles renders: max difference {d_grey:.3g} over {covered.sum()} px (largest "
          f"error {err[covered].max():.3g}); the legend's ramp against it in numpy: "
          f"{d_ramp:.3g}")
    assert covered.sum() > 1000 and err[covered].max() > 0.2
    assert d_grey <= FLOAT32_FLOOR
    assert d_ramp <= RAMP_TABLE


def test_heatmap_follows_a_moved_light_and_renders_in_a_saved_file(bpy_clean, tmp_path):
    scene = scenes.coarse_sphere_scene("PIXEL")
    mat = bpy_clean.data.materials["Shiny"]
    mat.classic_shading.mode = "GOURAUD"
    mat.classic_shading.show_gouraud_error = True
    mat.classic_shading.gouraud_error_scale = 0.5
    bpy_clean.ops.classic_shading.update_materials()
    before = script.render(scene)
    blend = tmp_path / "heatmap.blend"
    bpy_clean.ops.wm.save_as_mainfile(filepath=str(blend))
    moved = (-1.0, -2.5, -1.5)
    there = render_fresh(blend, tmp_path / "there.exr", move=",".join(map(str, moved)))
    bpy_clean.data.objects["Point"].location = moved
    bpy_clean.context.view_layer.update()
    here = script.render(scene)  # no operator called: drivers and the modifier follow
    err, covered = script.two_renders(scene)
    covered &= here[..., 3] > 0.999
    d_ramp = float(np.abs(here[..., :3] - script.ramp_colors(err / 0.5)).max(axis=2)[covered]
                   .max())
    changed = float(np.abs(here - before).max())
    fresh = float(np.abs(here - there).max())
    print(f"\nheatmap after moving the light: changed by up to {changed:.3g}; against the "
          f"ramp of two renders after the move {d_ramp:.3g} over {covered.sum()} px; the saved "
          f"file in a fresh process without the extension, auto-exec off: {fresh:.3g} from it")
    assert changed > 0.2
    assert d_ramp <= RAMP_TABLE
    assert fresh <= 1e-6


ADVICE_BUDGET = 0.07
# The prediction splits the faces at their edges' midpoints, on the flat triangles, with
# interpolated normals; Blender's Catmull-Clark also moves the vertices onto a smoother
# surface and recomputes the normals: a model, within PREDICTION of the measured worst face.
PREDICTION = 0.35


@pytest.mark.parametrize("segments, rings", [(8, 4), (16, 8), (32, 16)])
def test_advice_predicted_against_measured_after_subdivision(bpy_clean, segments, rings):
    scene = scenes.highlight_sphere_scene(segments, rings)
    bpy_clean.ops.classic_shading.update_materials()
    before = script.measure(scene, ADVICE_BUDGET)
    advice = before[0].advice
    level = script.advised_level(before)
    assert level is not None and 1 <= level <= 4  # over the budget, and a level brings it under
    assert advice.predicted <= ADVICE_BUDGET
    after = script.check_advice(scene, before, level)
    measured = float(after[0].faces.max())
    err, covered = script.two_renders(scene)
    rendered = float(err[covered].max())
    print(f"\nsphere {segments}x{rings}: worst {before[0].faces.max():.4g}, "
          f"{len(advice.over)} of {len(before[0].faces)} faces over {ADVICE_BUDGET}; advised "
          f"Subdivision level {level}: predicted {advice.predicted:.4g}, measured "
          f"{measured:.4g} (estimate on the {len(after[0].faces)} subdivided faces), "
          f"{rendered:.4g} (two renders, pixel centres)")
    assert abs(measured - advice.predicted) <= PREDICTION * advice.predicted
    # pixel centres sample the error the estimate maximizes (float32 renders: 1e-4)
    assert rendered <= measured / RATIO + 1e-4


HALF = 2.4e-4  # EEVEE's half-float film: rounding of a value below 1 (tests/renders/test_eevee.py)
RAMP_SLOPE = 4.0  # the legend's ramp changes a channel by at most 4 per unit of error / scale


@pytest.mark.slow
def test_heatmap_in_eevee(bpy_clean):
    """EEVEE's heatmap against the ramp of two EEVEE renders (scale 1): three half floats
    (two renders and the heatmap) through the ramp's slope, plus the ramp's table."""
    from harness import measure

    scene = scenes.coarse_sphere_scene("GOURAUD", resolution=(64, 64))
    with script.shading("PIXEL"):
        pixel = measure.render_exr(scene, engine="eevee").astype(np.float64)
    with script.shading("GOURAUD"):
        gouraud = measure.render_exr(scene, engine="eevee").astype(np.float64)
    with script.shading("GOURAUD", heatmap=True, scale=1.0):
        heat = measure.render_exr(scene, engine="eevee").astype(np.float64)
    err = np.abs(pixel[..., :3] - gouraud[..., :3]).max(axis=2)
    covered = (heat[..., 3] > 0.999) & (pixel[..., 3] > 0.999) & (gouraud[..., 3] > 0.999)
    d = float(np.abs(heat[..., :3] - script.ramp_colors(err)).max(axis=2)[covered].max())
    print(f"\nEEVEE heatmap against the ramp of two EEVEE renders: {d:.3g} over "
          f"{covered.sum()} px (largest error {err[covered].max():.3g})")
    assert covered.sum() > 300 and err[covered].max() > 0.2
    assert d <= RAMP_SLOPE * 3 * HALF + RAMP_TABLE


def test_panels_show_the_legend_and_the_advice_line(bpy_clean):
    from classic_shading.addon.interface import gouraud_error_ui
    from panel_draw import draw

    scene = scenes.highlight_sphere_scene(8, 4)
    mat = bpy_clean.data.materials["Shiny"]
    mat.classic_shading.show_gouraud_error = True
    mat.classic_shading.gouraud_error_scale = 0.2
    bpy_clean.ops.classic_shading.update_materials()
    log = draw(gouraud_error_ui.CLASSIC_SHADING_PT_material_gouraud_error, material=mat)
    labels = [text for kind, text in log if kind == "label"]
    assert ("prop", "show_gouraud_error") in log and ("prop", "gouraud_error_scale") in log
    assert labels == ["0", "0.05", "0.1", "0.15", "0.2+", gouraud_error_ui.UNITS]
    bpy_clean.ops.classic_shading.gouraud_error()
    log = draw(gouraud_error_ui.CLASSIC_SHADING_PT_sidebar_gouraud_error, scene=scene)
    assert ("operator", "classic_shading.gouraud_error") in log
    line = scene[gouraud_error_op.REPORT_KEY]
    assert [text for kind, text in log if kind == "label"] == line.split("; ")
    assert "Subdivision level" in line or "no Subdivision" in line


def test_the_toggle_rebuilds_the_tree_by_itself(bpy_clean):
    """Switching Show Gouraud Error (or its scale) is followed by the automatic refresh, as
    every classic setting is; switching it off gives the Gouraud tree back."""
    scenes.highlight_sphere_scene(8, 4)
    bpy_clean.ops.classic_shading.update_materials()
    mat = bpy_clean.data.materials["Shiny"]
    assert heatmap_tree.ramp_node(mat) is None
    mat.classic_shading.show_gouraud_error = True  # no operator called
    assert heatmap_tree.ramp_node(mat) is not None
    mat.classic_shading.show_gouraud_error = False
    assert heatmap_tree.ramp_node(mat) is None


class _WindowManager:
    """What the modal operator asks of the window manager, recorded."""

    def __init__(self):
        self.calls = []

    def progress_begin(self, low, high):
        self.calls.append(("begin", low, high))

    def progress_update(self, value):
        self.calls.append(("update", value))

    def progress_end(self):
        self.calls.append(("end",))

    def event_timer_add(self, seconds, window=None):
        self.calls.append(("timer",))
        return "timer"

    def event_timer_remove(self, timer):
        self.calls.append(("timer removed",))

    def modal_handler_add(self, op):
        self.calls.append(("modal",))
        return True


class _Workspace:
    def __init__(self):
        self.texts = []

    def status_text_set(self, text):
        self.texts.append(text)


class _Context:
    """bpy.context with a window, a window manager and a workspace that record: the modal
    path runs here as it does in the interface (background mode has no window)."""

    def __init__(self):
        import bpy

        self._real = bpy.context
        self.window, self.window_manager, self.workspace = object(), _WindowManager(), \
            _Workspace()

    def __getattr__(self, name):
        return getattr(self._real, name)


def _operator():
    """The operator's own methods on a plain object (a registered operator class cannot be
    instantiated from Python): the code the window manager would call."""
    op_class = gouraud_error_op.CLASSIC_SHADING_OT_gouraud_error

    class Driver:
        scope, select, bl_label = "AUTO", False, op_class.bl_label
        _timer = _steps = None

        def __init__(self):
            self.reports = []

        def report(self, kind, message):
            self.reports.append((set(kind), message))

    for name in ("execute", "invoke", "begin_modal", "modal", "cancel", "_stop",
                 "start_steps", "finish_steps", "_objects"):
        setattr(Driver, name, getattr(op_class, name))
    Driver._measure = staticmethod(op_class._measure)
    return Driver()


TIMER, ESC, MOUSE = (SimpleNamespace(type=t) for t in ("TIMER", "ESC", "MOUSEMOVE"))


def _face_values(obj):
    attr = obj.data.attributes.get(gouraud_error_op.ATTRIBUTE)
    if attr is None:
        return None
    values = np.empty(len(obj.data.polygons), np.float32)
    attr.data.foreach_get("value", values)
    return values


def test_modal_measurement_reports_progress_and_esc_writes_nothing(bpy_clean, monkeypatch):
    """In the interface the operator runs a step a timer event, with progress in the status
    bar and the cursor; Esc stops it with nothing written: no attribute on a mesh that had
    none, the old values on one that had them, no advice line."""
    from classic_shading.addon.interface import modal_steps

    monkeypatch.setattr(modal_steps, "STEP_SECONDS", 0.0)  # one step an event
    scene = scenes.highlight_sphere_scene(32, 16)
    bpy_clean.ops.classic_shading.update_materials()
    obj = bpy_clean.data.objects["Sphere"]
    op, context = _operator(), _Context()
    assert op.begin_modal(context) == {"RUNNING_MODAL"}
    assert context.window_manager.calls == [("begin", 0.0, 1.0), ("timer",), ("modal",)]
    assert op.modal(context, MOUSE) == {"PASS_THROUGH"}
    assert op.modal(context, TIMER) == {"RUNNING_MODAL"}
    assert op.modal(context, TIMER) == {"RUNNING_MODAL"}
    updates = [c[1] for c in context.window_manager.calls if c[0] == "update"]
    assert len(updates) == 2 and 0.0 < updates[0] < updates[1] <= 1.0
    assert context.workspace.texts[-1].startswith("Measure Gouraud Error: Sphere: triangles ")
    assert context.workspace.texts[-1].endswith(" of 960 (Esc to cancel)")
    assert op.modal(context, ESC) == {"CANCELLED"}
    assert context.window_manager.calls[-2:] == [("timer removed",), ("end",)]
    assert context.workspace.texts[-1] is None
    assert op.reports == [({"WARNING"}, "Measure Gouraud Error: cancelled, nothing written")]
    assert _face_values(obj) is None and gouraud_error_op.REPORT_KEY not in scene

    # measured once (headless), then a light moves and a second measurement is cancelled
    assert bpy_clean.ops.classic_shading.gouraud_error() == {"FINISHED"}
    before, line = _face_values(obj), scene[gouraud_error_op.REPORT_KEY]
    bpy_clean.data.objects["Light"].location = (3.0, -5.0, -3.0)
    op, context = _operator(), _Context()
    assert op.begin_modal(context) == {"RUNNING_MODAL"}
    assert op.modal(context, TIMER) == {"RUNNING_MODAL"}
    assert op.modal(context, ESC) == {"CANCELLED"}
    assert (_face_values(obj) == before).all() and scene[gouraud_error_op.REPORT_KEY] == line


def test_modal_measurement_to_the_end_writes_what_execute_writes(bpy_clean, monkeypatch):
    """Timer events until it finishes: every stage's progress rises to its total, and the
    attribute and the advice line are the headless operator's, to the bit."""
    from classic_shading.addon.interface import modal_steps

    monkeypatch.setattr(modal_steps, "STEP_SECONDS", 0.0)
    scene = scenes.highlight_sphere_scene(32, 16)
    bpy_clean.ops.classic_shading.update_materials()
    obj = bpy_clean.data.objects["Sphere"]
    op, context = _operator(), _Context()
    assert op.begin_modal(context) == {"RUNNING_MODAL"}
    for events in range(1, 1000):  # noqa: B007  (the count is read after the loop)
        result = op.modal(context, TIMER)
        if result != {"RUNNING_MODAL"}:
            break
    assert result == {"FINISHED"} and events > 4
    stages = [re.fullmatch(r"Measure Gouraud Error: (.+) ([0-9,]+) of ([0-9,]+) \(Esc to "
                           r"cancel\)", t).groups() for t in context.workspace.texts if t]
    names = list(dict.fromkeys(name for name, _, _ in stages))
    # the triangles, then the advice: first the worst faces sampled ahead
    # (uniform_level_steps; here they show a face beyond level 4, which decides the line)
    assert names[:2] == ["Sphere: triangles", "Sphere: advice, ahead for the worst faces, "
                                              "level 1"]
    assert all(n.startswith("Sphere: advice, ") for n in names[1:])
    for name in names:
        done = [int(d.replace(",", "")) for n, d, _ in stages if n == name]
        (total,) = {int(t.replace(",", "")) for n, _, t in stages if n == name}
        assert done == sorted(done) and done[-1] == total, (name, done, total)
    assert context.workspace.texts[-1] is None
    modal_values, modal_line = _face_values(obj), scene[gouraud_error_op.REPORT_KEY]
    assert op.reports[-1] == ({"INFO"}, modal_line)
    assert bpy_clean.ops.classic_shading.gouraud_error() == {"FINISHED"}
    assert (_face_values(obj) == modal_values).all()
    assert scene[gouraud_error_op.REPORT_KEY] == modal_line


def test_invoked_in_background_mode_runs_to_the_end(bpy_clean):
    """No window (a script, a farm): INVOKE_DEFAULT measures at once, as EXEC does."""
    scenes.highlight_sphere_scene(8, 4)
    bpy_clean.ops.classic_shading.update_materials()
    assert bpy_clean.ops.classic_shading.gouraud_error("INVOKE_DEFAULT") == {"FINISHED"}
    assert _face_values(bpy_clean.data.objects["Sphere"]).max() > 0.05


def test_a_mesh_changed_during_the_measurement_is_not_written(bpy_clean, monkeypatch):
    """The scene may change between timer events: a mesh whose faces changed is refused at
    the end, by name, and nothing is written."""
    from classic_shading.addon.interface import modal_steps

    monkeypatch.setattr(modal_steps, "STEP_SECONDS", 0.0)
    scenes.highlight_sphere_scene(16, 8)
    bpy_clean.ops.classic_shading.update_materials()
    scenes.add_sphere("Other", location=(2.5, 0.0, 0.0), segments=8, rings=4,
                      material=bpy_clean.data.materials["Shiny"])
    op, context = _operator(), _Context()
    assert op.begin_modal(context) == {"RUNNING_MODAL"}
    assert op.modal(context, TIMER) == {"RUNNING_MODAL"}
    import bmesh

    other = bpy_clean.data.objects["Other"]
    bm = bmesh.new()
    bm.from_mesh(other.data)
    bmesh.ops.delete(bm, geom=[next(iter(bm.faces))], context="FACES_ONLY")
    bm.to_mesh(other.data)
    bm.free()
    while (result := op.modal(context, TIMER)) == {"RUNNING_MODAL"}:
        pass
    assert result == {"CANCELLED"}
    assert op.reports[-1][0] == {"ERROR"} and op.reports[-1][1].startswith("Other: faces = 31")
    assert _face_values(other) is None
    assert _face_values(bpy_clean.data.objects["Sphere"]) is None


def test_another_scene_shown_at_the_end_is_not_written(bpy_clean, monkeypatch):
    """The measurement is of the scene it started in: if another is shown when it ends,
    nothing is written and the error names both."""
    from classic_shading.addon.interface import modal_steps

    monkeypatch.setattr(modal_steps, "STEP_SECONDS", 0.0)
    scene = scenes.highlight_sphere_scene(8, 4)
    bpy_clean.ops.classic_shading.update_materials()
    op, context = _operator(), _Context()
    assert op.begin_modal(context) == {"RUNNING_MODAL"}
    context.scene = bpy_clean.data.scenes.new("Other")
    while (result := op.modal(context, TIMER)) == {"RUNNING_MODAL"}:
        pass
    assert result == {"CANCELLED"}
    assert op.reports[-1] == ({"ERROR"}, f"{scene.name}: current scene = 'Other' changed "
                                         "during the measurement")
    assert _face_values(bpy_clean.data.objects["Sphere"]) is None
    assert gouraud_error_op.REPORT_KEY not in scene
