"""What the trees leave out, decided in equation.py without Blender: the lights that reach a
tree's objects (light linking) and fog that changes no fragment. Against values worked out by
hand here, so that the mutation run (scripts/mutation.py) tests these decisions too; the trees
that use them are tested in Blender (tests/renders/test_pruning_fragment.py,
test_tree_keys_fragment.py).
"""

import math

import pytest

from classic_shading.addon.lighting import equation
from classic_shading.addon.lighting.state import Camera, Fog, Light, LightingState, ObjectLights

EYE = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 5), (0, 0, 0, 1))


def _state(objects=(), fog=None, camera=None):
    lights = [Light(name, "POINT") for name in ("A", "B", "C")]
    return LightingState(lights, [], camera=camera, fog=fog, objects=list(objects))


def test_every_light_reaches_a_tree_without_light_linking():
    assert equation.light_reach(_state(), ["Cube"]) == (None, ())
    linked = _state([ObjectLights("Cube", ("A",))])
    assert equation.light_reach(linked, []) == (None, ())


def test_a_tree_gets_the_union_of_its_objects_lights_and_switches_the_others():
    state = _state([ObjectLights("One", ("A", "B")), ObjectLights("Two", ("B",))])
    lights, switched = equation.light_reach(state, ["One", "Two"])
    assert [light.name for light in lights] == ["A", "B"] and switched == ("A",)
    lights, switched = equation.light_reach(state, ["Two"])
    assert [light.name for light in lights] == ["B"] and switched == ()
    # an object not listed is reached by every light: all of them, A and B switched
    lights, switched = equation.light_reach(state, ["Two", "Free"])
    assert lights is None and switched == ("A", "C")
    # every light reaches one of them and none misses: nothing to switch
    state = _state([ObjectLights("One", ("A", "B", "C"))])
    assert equation.light_reach(state, ["One", "Free"]) == (None, ())


@pytest.mark.parametrize("ortho", [False, True])
def test_the_fog_distance_bound_is_the_far_plane_and_its_corners(ortho):
    cam = Camera("C", EYE, (-0.4, 0.3, -0.2, 0.25), ortho=ortho, clip_end=50.0)
    assert equation.max_fog_distance(cam, "EYE_PLANE_ABSOLUTE") == 50.0
    if ortho:  # the frame in scene units: the corner (0.4, 0.25) at distance 50
        want = math.sqrt(50.0 ** 2 + 0.4 ** 2 + 0.25 ** 2)
    else:  # the frame at distance 1: the corner (0.4, 0.25, 1) x 50
        want = 50.0 * math.sqrt(1.0 + 0.4 ** 2 + 0.25 ** 2)
    assert equation.max_fog_distance(cam, "EYE_RADIAL") == pytest.approx(want, rel=1e-15)
    assert equation.max_fog_distance(None, "EYE_RADIAL") is None


def test_fog_is_needed_unless_it_changes_no_fragment():
    assert not equation.fog_needed(None)
    for mode in ("EXP", "EXP2"):
        assert equation.fog_needed(Fog(mode, density=1e-30))
        assert not equation.fog_needed(Fog(mode, density=0.0))
    linear = Fog("LINEAR", start=10.0, end=20.0)
    assert equation.fog_needed(linear) and equation.fog_needed(linear, None)
    assert equation.fog_needed(linear, 10.0 + 1e-12)  # a fragment past start is fogged
    assert not equation.fog_needed(linear, 10.0)  # c <= start everywhere: f = 1
    assert not equation.fog_needed(linear, 3.0)
    # end <= start: OpenGL's f = (end - c) / (end - start) is not 1 at c <= start
    assert equation.fog_needed(Fog("LINEAR", start=10.0, end=10.0), 3.0)
    assert equation.fog_needed(Fog("LINEAR", start=10.0, end=5.0), 3.0)


@pytest.mark.parametrize("distance, far_corner", [
    ("EYE_PLANE_ABSOLUTE", 40.0), ("EYE_RADIAL", 40.0 * math.sqrt(1 + 0.4 ** 2 + 0.3 ** 2))])
def test_scene_fog_is_pruned_where_linear_fog_starts_beyond_every_fragment(distance,
                                                                            far_corner):
    cam = Camera("C", EYE, (-0.4, 0.4, -0.3, 0.3), clip_end=40.0)
    behind = Fog("LINEAR", start=far_corner, end=far_corner + 5.0, distance=distance)
    assert equation.scene_fog(_state(fog=behind, camera=cam)) is None
    reaching = Fog("LINEAR", start=far_corner - 1e-9, end=far_corner + 5.0, distance=distance)
    assert equation.scene_fog(_state(fog=reaching, camera=cam)) is reaching
    assert equation.scene_fog(_state(fog=None, camera=cam)) is None
    exp = Fog("EXP", density=0.5, distance=distance)
    assert equation.scene_fog(_state(fog=exp, camera=cam)) is exp
    assert equation.scene_fog(_state(fog=Fog("EXP", density=0.0), camera=cam)) is None
    assert equation.scene_fog(_state(fog=behind, camera=None)) is behind  # no bound known
