"""A move (a light, the camera or an object) runs no automatic refresh unless an object is
left to the numpy bake (``live.is_move``, ``live.numpy_baked``): the trees read transforms
through drivers and the Classic Shading modifier through Object Info, and no fingerprint
holds a transform.

Counted by wrapping ``update.refresh`` while the extension's handlers run as in a background
render (the refresh runs at once on every depsgraph update). That skipping was right is
checked independently: the refresh, run by hand after the moves, finds nothing stale and
plans nothing, and the colours the modifier stores after the moves are those of the float64
transcription of the specification (test_refused_per_object.reference_colours, TOL32).
Anything else (a light's colour, a parent, a NaN position) still refreshes.
"""

import math

import numpy as np
import pytest

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import live, update
from classic_shading.addon.scene import gather
from mesh_references import TOL32, corner_reference, faceted_scene, reference_colors, stored
from scenes import builders as scenes


@pytest.fixture
def refreshes(bpy_clean, monkeypatch):
    calls = []
    original = update.refresh
    monkeypatch.setattr(update, "refresh",
                        lambda *a, **k: calls.append(1) or original(*a, **k))
    return bpy_clean, calls


def lit_by_the_modifier(bpy):
    """The coarse Gouraud sphere (the modifier's) beside a per-pixel one (drivers)."""
    scene = scenes.coarse_sphere_scene("GOURAUD")
    pixel = scenes.add_material("Pixel", use=True, diffuse=(0.4, 0.6, 0.3, 1.0))
    scenes.add_sphere("Ball", location=(1.6, 0.5, -0.4), radius=0.5, material=pixel)
    bpy.ops.classic_shading.update_materials(scope="ALL")
    return scene


def moves(bpy):
    objects = bpy.data.objects
    yield "point light", lambda: setattr(objects["Point"], "location", (1.5, -2.0, 2.5))
    yield "sun rotated", lambda: setattr(objects["Sun"], "rotation_euler", (0.5, -0.2, 0.3))
    yield "spot moved", lambda: setattr(objects["Spot"], "location", (-2.0, -2.5, 2.5))
    yield "camera", lambda: setattr(objects["Camera"], "location", (0.5, -6.0, 1.0))
    yield "gouraud sphere", lambda: setattr(objects["Sphere"], "location", (0.2, 0.1, 0.0))
    yield "gouraud sphere scaled", lambda: setattr(objects["Sphere"], "scale", (1.0, 1.3, 1.0))
    yield "pixel sphere", lambda: setattr(objects["Ball"], "location", (1.4, 0.7, -0.2))


def test_a_move_runs_no_refresh_where_nothing_is_baked(refreshes):
    bpy, calls = refreshes
    scene = lit_by_the_modifier(bpy)
    layer = bpy.context.view_layer
    sphere = bpy.data.objects["Sphere"]
    assert shading_modifier.ours(sphere) and live.numpy_baked(scene) == []
    layer.update()
    calls.clear()
    for name, move in moves(bpy):
        move()
        layer.update()
        assert calls == [], name
        # what the skipped refresh would have done: nothing
        assert update.stale_materials(scene, layer) == [], name
        assert update.plan_bakes(scene, gather.gather(scene, layer), layer) == [], name
        domain, got = stored(bpy, sphere)
        err = float(np.abs(got - reference_colors(bpy, sphere)).max())
        assert domain == "POINT" and err <= TOL32, (name, err)


def test_what_is_not_a_move_still_refreshes(refreshes):
    bpy, calls = refreshes
    scene = lit_by_the_modifier(bpy)
    layer = bpy.context.view_layer
    point, camera = bpy.data.objects["Point"], bpy.data.objects["Camera"]
    layer.update()

    def count(change):
        calls.clear()
        change()
        layer.update()
        return len(calls)

    assert count(lambda: setattr(point.data.classic_shading, "diffuse",
                                 (0.3, 0.2, 0.1, 1.0))) >= 1
    assert count(lambda: setattr(point, "parent", camera)) >= 1  # a relation
    assert count(lambda: setattr(bpy.data.objects["Spot"].data, "spot_size", 1.0)) >= 1
    # a non-finite position is named by the refresh; the move back refreshes and clears it
    assert count(lambda: setattr(point, "location", (math.nan, 0.0, 0.0))) >= 1
    assert "not finite" in live.last_error
    assert count(lambda: setattr(point, "location", (1.0, -2.0, 1.0))) >= 1
    assert live.last_error == ""
    assert count(lambda: setattr(point, "location", (1.2, -2.0, 1.0))) == 0
    sphere = bpy.data.objects["Sphere"]
    err = float(np.abs(stored(bpy, sphere)[1] - reference_colors(bpy, sphere)).max())
    assert err <= TOL32, err
    assert scene.classic_shading is not None


def test_a_move_rebakes_what_the_numpy_bake_lights(refreshes, monkeypatch):
    bpy, calls = refreshes
    # split normals left to the numpy bake, as on 4.x (5.x's modifier reads them itself)
    monkeypatch.setattr(shading_modifier, "_corner_normals", lambda: False)
    scene, sphere, faceted = faceted_scene(bpy)
    layer = bpy.context.view_layer
    assert live.numpy_baked(scene) == ["Faceted"]
    layer.update()
    before = stored(bpy, faceted)[1].copy()
    for name, change in (("point light", lambda: setattr(
            bpy.data.objects["Point"], "location", (0.5, -2.5, 1.0))),
            ("faceted itself", lambda: setattr(faceted, "location", (1.2, 0.6, 0.1))),
            ("camera", lambda: setattr(bpy.data.objects["Camera"], "location",
                                       (0.4, -6.0, 0.8)))):
        calls.clear()
        change()
        layer.update()
        assert len(calls) == 1, (name, calls)
        domain, got = stored(bpy, faceted)
        err = float(np.abs(got - corner_reference(bpy, faceted)).max())
        assert domain == "CORNER" and err <= TOL32, (name, err)
    assert np.abs(stored(bpy, faceted)[1] - before).max() > 0.01  # followed the moves

    bpy.data.objects.remove(faceted)  # the modifier's alone now: the removal refreshes,
    layer.update()  # records that nothing is baked, and moves run none
    calls.clear()
    bpy.data.objects["Point"].location = (1.0, -2.0, 1.5)
    layer.update()
    assert calls == []
    assert float(np.abs(stored(bpy, sphere)[1] - reference_colors(bpy, sphere)).max()) \
        <= TOL32
