"""The automatic refresh survives opening a file.

In the interface a change schedules a debounced timer; opening a file drops Blender's
non-persistent timers. A refresh requested just before a file was opened must not leave the
refresh believing a timer is pending: the next change has to schedule one again. In
background mode the refresh runs at once, so the interface's path is driven here through a
view of ``bpy`` whose ``app.background`` is False (everything else is the real module)."""

import os
import subprocess
import sys
import textwrap
import types

import numpy as np
import pytest

from classic_shading.addon.refresh import bake, live, update
from scenes import builders as scenes

pytestmark = pytest.mark.bpy
SCRIPTS = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "scripts")


class InterfaceBpy:
    """``bpy`` as live.py sees it in the interface: not in background mode."""

    def __init__(self, real):
        self._real = real
        self.app = types.SimpleNamespace(background=False, timers=real.app.timers,
                                         is_job_running=real.app.is_job_running,
                                         handlers=real.app.handlers)

    def __getattr__(self, name):
        return getattr(self._real, name)


@pytest.fixture
def interface(bpy_clean, monkeypatch):
    monkeypatch.setattr(live, "bpy", InterfaceBpy(bpy_clean))
    yield bpy_clean
    if bpy_clean.app.timers.is_registered(live._on_timer):
        bpy_clean.app.timers.unregister(live._on_timer)


def fire(timers):
    """The timer runs once, as Blender's event loop would run it (background has none)."""
    assert live._on_timer() is None  # None: Blender unregisters it
    timers.unregister(live._on_timer)


def saved_scene(bpy, path):
    with live.suspended():
        scenes.coarse_sphere_scene("GOURAUD")
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    bpy.ops.wm.save_as_mainfile(filepath=str(path))


def test_an_edit_after_opening_a_file_during_a_pending_refresh_regenerates(interface, tmp_path):
    bpy = interface
    saved_scene(bpy, tmp_path / "a.blend")
    timers = bpy.app.timers
    bpy.data.materials["Shiny"].classic_shading.shininess = 12.0  # a refresh is now pending
    assert timers.is_registered(live._on_timer)
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "a.blend"), load_ui=False)
    # the refresh asked for before the load (and by load_post) runs on the file now open
    assert timers.is_registered(live._on_timer)
    fire(timers)
    scene = bpy.context.scene
    assert update.stale_materials(scene) == []  # the file as saved
    mat = bpy.data.materials["Shiny"]
    mat.classic_shading.diffuse = (0.1, 0.8, 0.2, 1.0)  # an edit that must regenerate
    assert update.stale_materials(scene) == [mat]
    assert timers.is_registered(live._on_timer), "no refresh scheduled after the file load"
    fire(timers)
    assert update.stale_materials(scene) == []
    # and the Gouraud colours followed: the new diffuse's (green, not red), in the evaluated
    # mesh (the Classic Shading modifier lights it)
    evaluated = scene.objects["Sphere"].evaluated_get(bpy.context.evaluated_depsgraph_get())
    attr = evaluated.data.attributes[bake.GOURAUD]
    colors = np.empty(len(attr.data) * 4, np.float32)
    attr.data.foreach_get("color", colors)
    rgb = colors.reshape(-1, 4)[:, :3].mean(axis=0)
    assert rgb[1] > rgb[0], rgb


def test_the_pending_state_is_the_timer_itself(interface):
    """Whatever happened to a timer (a file load, another add-on), the next change schedules
    one when none is registered, and never two."""
    bpy = interface
    timers = bpy.app.timers
    live.request_rebuild()
    assert timers.is_registered(live._on_timer)
    live.request_rebuild()  # debounced: still the one timer
    timers.unregister(live._on_timer)  # as a file load drops it
    live.request_rebuild()
    assert timers.is_registered(live._on_timer)


FRESH = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[2])
    import bpy
    from harness import classic_loader
    classic_loader.ensure_registered()
    bpy.ops.wm.open_mainfile(filepath=sys.argv[1], load_ui=False)  # load_post refreshes
    from classic_shading.addon.refresh import bake, update
    obj = bpy.data.objects["Sphere"]
    layer = bpy.context.view_layer
    g = update.gather_mod.gather(bpy.context.scene, layer)
    plan = update.shading_modifier.plan(obj, g, bpy.context.evaluated_depsgraph_get(),
                                        update.VERSION)
    current = plan.current() and obj.get(bake.KEY) == plan.key and \
        update.stale_materials(bpy.context.scene) == []
    print("CURRENT=" + str(current))
    classic_loader.exit_now(0)
""")


def test_opening_a_file_first_thing_in_a_process_refreshes_it(bpy_clean, tmp_path):
    """The refresh on load reads the evaluated meshes, which a file opened first thing in a
    process has not made yet: a material edited with the refresh held back gets its tree and
    its objects' Classic Shading modifier rebuilt (a mesh edit needs nothing: the modifier
    lights whatever mesh it is given)."""
    bpy = bpy_clean
    saved_scene(bpy, tmp_path / "b.blend")
    with live.suspended():  # an edit the file's trees and modifier do not know about
        bpy.data.materials["Shiny"].classic_shading.diffuse = (0.1, 0.8, 0.2, 1.0)
        mesh = bpy.data.objects["Sphere"].data
        mesh.vertices[0].co.z += 0.2
        mesh.update()
        bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "b.blend"))
    run = subprocess.run([sys.executable, "-c", FRESH, str(tmp_path / "b.blend"), SCRIPTS],
                         capture_output=True, text=True, timeout=300)
    out = run.stdout[-3000:] + run.stderr[-3000:]
    assert run.returncode == 0, out
    assert "Error in bpy.app.handlers" not in run.stderr, out
    assert "CURRENT=True" in run.stdout, out
