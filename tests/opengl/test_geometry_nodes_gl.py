"""The modifier's Cycles renders against real fixed-function OpenGL (Mesa, gl_replay.py) on
the subdivided, armature-deformed, shape-keyed mesh of tests/renders/test_geometry_nodes_farm.py, at
three frames. OpenGL lights the evaluated mesh's vertices itself from the exported state;
target 2/255 off triangle edges, as tests/opengl/test_gl_replay.py."""

import pytest

import needs
from farm_frames import deformed_scene
from mesa_compare import OK, WHY, compare

pytestmark = needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails


@pytest.mark.parametrize("mode,rule", [("GOURAUD", "CENTER"), ("FLAT", "PROVOKING")])
def test_deformed_mesh_equals_opengl_at_three_frames(bpy_clean, mode, rule):
    bpy = bpy_clean
    scene, obj = deformed_scene(bpy, mode, flat_rule=rule)
    bpy.ops.classic_shading.update_materials()
    for frame in (1, 2, 3):
        scene.frame_set(frame)
        compare(scene, f"{mode} {rule if mode == 'FLAT' else ''} subdivided, armature, shape "
                f"key, frame {frame}", min_pixels=300)
