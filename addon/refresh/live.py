"""Keeping classic materials current without the user pressing anything.

A change of a classic setting (an RNA update) or of anything else the trees are built from
(a light added, removed or retyped; a new camera) marks the trees stale: each tree stores a
fingerprint of the state it was built for. In the interface the refresh waits for a short
timer, so a slider drag regenerates once; in background mode (scripts, farms) it runs at
once. Light and camera transforms are not among these: drivers carry them, and the Classic
Shading modifier lights Gouraud and flat meshes from every evaluation. At a frame change
(and before each frame of a background render) only ``frame_jobs`` needs Python: meshes the
modifier cannot express on this Blender (split or custom normals on 4.2) and animated classic
settings; a scene without either runs no Python per frame.

A move (a light, the camera or an object: depsgraph updates of object transforms and of what
they feed, nothing else) needs no refresh either: the fingerprints hold no transform, and
the trees and the modifier read transforms live. The exception is the numpy bake: after each
refresh ``refresh_now`` records, per scene, whether any object is left to it
(``numpy_baked``); a move refreshes where one is, or where nothing was recorded (a file just
opened, an update that was not a move since), or where the last refresh failed.

Whether a refresh is pending is asked of Blender (``bpy.app.timers.is_registered``), never
kept in a flag: opening a file drops non-persistent timers, and a flag left set then would
stop every later change from scheduling one. The timer is persistent besides, so a refresh
asked for just before a file is opened still runs (on the file now open, which load_post
refreshes anyway).
"""

from __future__ import annotations

import math
import sys

import bpy
from bpy.app.handlers import persistent

# suspended is live.suspended too, for the scripts and tests
from .refresh_guard import forget_baked, held, may_be_baked, record_baked, suspended

DEBOUNCE_S = 0.1
last_error = ""


def refresh_now(scenes=None):
    """Regenerate every stale classic tree; errors are kept, printed once, never raised."""
    from ..lighting.state import StateError
    from . import update

    if held():
        return
    for scene in scenes or list(bpy.data.scenes):
        if not bpy.app.background and bpy.app.is_job_running("RENDER"):
            request_rebuild()  # never while a render reads the meshes: try again later
            return
        record_baked(scene, None)
        try:
            notes = update.refresh(scene)
        except StateError as exc:
            _report(f"Classic Shading: not updated: {exc}", "ERROR")
            continue
        record_baked(scene, numpy_baked(scene, moves=True))
        if notes:  # objects refused one by one (the others were updated): listed, a warning
            _report("\n".join(notes), "WARNING")
        else:
            _clear()


def _clear():
    global last_error
    last_error = ""


def _report(message, level):
    """Print and show ``message`` once (the refresh runs on every depsgraph update)."""
    global last_error
    if message != last_error:
        print(message, file=sys.stderr)
        from . import notify

        notify.to_interface(message, level)  # the status bar and the Info log
    last_error = message


def _on_timer():
    refresh_now()
    return None  # once; the next change schedules it again


def _schedule():
    """The debounced refresh of the interface: one timer, however many changes."""
    if not bpy.app.timers.is_registered(_on_timer):
        bpy.app.timers.register(_on_timer, first_interval=DEBOUNCE_S, persistent=True)


def request_rebuild():
    if held():
        return
    forget_baked()  # recorded again by the refresh (none while the automatic one is off)
    from ..scene import settings

    if not bpy.app.background and not settings.get().auto_refresh:
        return
    if bpy.app.background:
        refresh_now()
    else:
        _schedule()


def is_move(updates) -> bool:
    """Whether ``updates`` (a depsgraph's) are a move and what it fed alone: some object's
    transform changed (finite: a NaN goes to the refresh, which names it), and everything
    else updated is an object, mesh, material or node tree re-evaluated because of it (the
    drivers, the modifier's Object Info). A relation (parenting, the scene's camera), light
    or camera data, a mesh's geometry, a collection or the scene itself: not a move. Runs
    on every update (hundreds of entries a move in a big scene): types looked up once."""
    obj_t, mesh_t, fed = bpy.types.Object, bpy.types.Mesh, (bpy.types.Material,
                                                            bpy.types.NodeTree)
    moved = []
    for u in updates:
        idb = u.id
        if isinstance(idb, obj_t):
            if u.is_updated_transform:
                moved.append(idb)
        elif isinstance(idb, mesh_t):
            if u.is_updated_geometry or u.is_updated_transform:
                return False  # edited (a move re-evaluates a mesh's shading only)
        elif not isinstance(idb, fed):
            return False
    return bool(moved) and all(math.isfinite(x) for obj in moved
                               for row in obj.matrix_world for x in row)


def _needs_refresh(depsgraph) -> bool:
    if not is_move(depsgraph.updates):
        return True
    # a move: only the numpy bake depends on it (of every scene, which may share objects)
    return bool(last_error) or may_be_baked(bpy.data.scenes)


@persistent
def _on_depsgraph_update(scene, depsgraph=None):
    if held():
        return
    if any(isinstance(u.id, (bpy.types.Light, bpy.types.Object, bpy.types.Scene,
                             bpy.types.Material, bpy.types.Mesh, bpy.types.Camera))
           for u in depsgraph.updates) and _needs_refresh(depsgraph):
        request_rebuild()


@persistent
def _on_load(*_args):
    request_rebuild()


def numpy_baked(scene, view_layer=None, moves=False):
    """Names of the objects lit by the numpy bake in ``scene``: meshes the Classic Shading
    modifier cannot express on this Blender (Blender's split or custom normals on 4.2,
    ``shading_modifier.plan``). Frames re-bake them; ``moves``: only those a move makes
    stale (a Gouraud material: flat and per-pixel bakes are in object space)."""
    from ..modifier import shading_modifier
    from ..scene import gather
    from . import bake

    return [obj.name for obj in gather.drawn_objects(scene, view_layer) if obj.type == "MESH"
            and bake.wants_bake(obj) and
            not shading_modifier.ours(obj) and obj.library is None and
            not (moves and all(s.material is None or bake.transform_free(s.material)
                               for s in obj.material_slots))]


def frame_jobs(scene, view_layer=None):
    """What a frame change still needs Python for in ``scene``: names of the objects lit by
    the numpy bake (meshes the Classic Shading modifier cannot express on this Blender:
    Blender's split or custom normals on 4.2, ``shading_modifier.plan``), and of the classic
    materials and lights whose data is animated (an animated classic setting rebuilds
    trees). Everything else follows a frame by itself: transforms through drivers and the
    modifier, evaluated by Blender. Empty: the frame handlers do nothing."""
    jobs = numpy_baked(scene, view_layer)
    for obj in scene.objects:
        if obj.type == "LIGHT" and obj.data is not None and obj.data.animation_data \
                is not None and obj.data.classic_shading.use:
            jobs.append(obj.data.name)
        for slot in getattr(obj, "material_slots", ()):
            m = slot.material
            if m is not None and m.classic_shading.use and m.animation_data is not None:
                jobs.append(m.name)
    if scene.animation_data is not None:
        jobs.append(scene.name)
    return sorted(set(jobs))


@persistent
def _on_frame_change(scene, depsgraph=None):
    """Animations of what only Python can follow (``frame_jobs``: meshes left to the numpy
    bake, animated classic settings). In background mode (``blender -b -a``, farms) this
    runs before each frame renders; with no such job it does nothing."""
    if held() or not frame_jobs(scene):
        return
    if bpy.app.background:
        refresh_now([scene])
    else:
        request_rebuild()


@persistent
def _on_render_pre(scene, *_args):
    """Background renders (scripts, farms) of a scene with a ``frame_jobs`` job: bring it up
    to date first. In the interface a render runs in a job thread, where data must not
    change; there the depsgraph handler has already refreshed."""
    if bpy.app.background and not held() and frame_jobs(scene):
        # An animation render evaluates its own depsgraph: bring the scene's objects to this
        # frame first (matrix_world and all), or the bake would light the previous frame.
        with suspended():
            scene.frame_set(scene.frame_current, subframe=scene.frame_subframe)
        refresh_now([scene])


HANDLERS = (("depsgraph_update_post", _on_depsgraph_update), ("load_post", _on_load),
            ("frame_change_post", _on_frame_change), ("render_pre", _on_render_pre))


def register():
    for name, fn in HANDLERS:
        getattr(bpy.app.handlers, name).append(fn)


def unregister():
    for name, fn in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        while fn in handlers:
            handlers.remove(fn)
    if bpy.app.timers.is_registered(_on_timer):
        bpy.app.timers.unregister(_on_timer)
