"""At a frame change Python runs only for what Blender cannot follow by itself
(``live.frame_jobs``): meshes the Classic Shading modifier cannot express on this Blender
(Blender's split normals on 4.x, where Geometry Nodes' Normal gives the face's normal on the
face-corner domain) and animated classic settings. A scene lit by the modifier alone runs no
refresh per frame, and is still lit from each frame.

Colours are checked against the float64 transcription of the specification
(tests/core_reference.py) at the evaluated mesh's corners, with Blender's corner normals;
TOL32 as in test_geometry_nodes.py.
"""

import numpy as np

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import live, update
from mesh_references import TOL32, corner_reference, faceted_scene, reference_colors, stored
from scenes import builders as scenes


def test_frames_run_python_only_for_meshes_the_modifier_cannot_light(bpy_clean, monkeypatch):
    bpy = bpy_clean
    scene, sphere, faceted = faceted_scene(bpy)
    numpy_lit = not shading_modifier.ours(faceted)
    assert numpy_lit == (not shading_modifier._corner_normals())  # 4.x: True; 5.x: False
    assert shading_modifier.ours(sphere)
    assert live.frame_jobs(scene) == (["Faceted"] if numpy_lit else [])
    calls = []
    original = update.refresh
    monkeypatch.setattr(update, "refresh", lambda *a, **k: calls.append(1) or original(*a, **k))
    before = stored(bpy, faceted)[1].copy()
    scene.frame_set(5)
    assert len(calls) == (1 if numpy_lit else 0), calls
    domain, got = stored(bpy, faceted)
    assert domain == "CORNER" and np.abs(got - before).max() > 0.01  # followed the light
    err = float(np.abs(got - corner_reference(bpy, faceted)).max())
    print(f"\nsplit normals at frame 5 ({'numpy bake' if numpy_lit else 'modifier'}): "
          f"{err:.2g} from the float64 reference")
    assert err <= TOL32

    bpy.data.objects.remove(faceted)  # the modifier's alone: no Python per frame
    calls.clear()
    assert live.frame_jobs(scene) == []
    scene.frame_set(3)
    assert calls == []
    domain, got = stored(bpy, sphere)  # lit from frame 3 by Blender alone
    assert domain == "POINT"
    assert float(np.abs(got - reference_colors(bpy, sphere)).max()) <= TOL32


def test_an_animated_classic_setting_is_followed(bpy_clean):
    bpy = bpy_clean
    scene = scenes.coarse_sphere_scene("GOURAUD")
    shiny = bpy.data.materials["Shiny"]
    shiny.keyframe_insert("classic_shading.shininess", frame=1)
    shiny.classic_shading.shininess = 8.0
    shiny.keyframe_insert("classic_shading.shininess", frame=5)
    scene.frame_set(1)
    bpy.ops.classic_shading.update_materials()
    assert live.frame_jobs(scene) == ["Shiny"]
    scene.frame_set(5)
    assert shiny.classic_shading.shininess == 8.0
    sphere = bpy.data.objects["Sphere"]
    domain, got = stored(bpy, sphere)
    assert domain == "POINT"
    assert float(np.abs(got - reference_colors(bpy, sphere)).max()) <= TOL32
