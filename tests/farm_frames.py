"""What the render-farm tests share (tests/renders/test_farm.py, test_geometry_nodes_farm.py,
tests/opengl/test_geometry_nodes_gl.py): a saved file's frame rendered in a fresh Blender
(extension absent, auto-exec off), its error against the float64 reference, and the
subdivided, armature-deformed, shape-keyed scene."""

import os
import subprocess
import sys
import textwrap

import numpy as np

from harness import measure
from scenes import builders as scenes
from suite_files import ROOT

FRAME = textwrap.dedent("""
    import sys
    with_extension, autoexec = sys.argv[4] == "1", sys.argv[5] == "1"
    if with_extension:
        sys.path.insert(0, sys.argv[6])
        from harness import classic_loader
        classic_loader.ensure_registered()
    import bpy
    bpy.context.preferences.filepaths.use_scripts_auto_execute = autoexec
    bpy.ops.wm.open_mainfile(filepath=sys.argv[1], load_ui=False)
    assert with_extension == hasattr(bpy.types.Scene, "classic_shading")
    scene = bpy.context.scene
    if sys.argv[2] == "all":  # blender -b file.blend -a
        scene.render.filepath = sys.argv[3]
        bpy.ops.render.render(animation=True)
    else:                      # blender -b file.blend -f N
        scene.frame_set(int(sys.argv[2]))
        scene.render.filepath = sys.argv[3]
        bpy.ops.render.render(write_still=True)
    import os
    sys.stdout.flush()
    os._exit(0)
""")


def run_frame(blend, frame, out, extension=False, autoexec=False):
    r = subprocess.run([sys.executable, "-c", FRAME, str(blend), str(frame), str(out),
                        "1" if extension else "0", "1" if autoexec else "0",
                        os.path.join(ROOT, "scripts")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]


def error(bpy, scene, image, frame, mode):
    scene.frame_set(frame)
    ref = measure.reference_of(scene)
    mask = (ref.triangle_interior() if mode != "PIXEL" else ref.interior()) & \
        (image[..., 3] > 0.999)
    assert mask.sum() > 500
    return float(np.abs(image[..., :3] - ref.color)[mask].max())


def deformed_scene(bpy, mode, **material):
    """A coarse sphere: a shape key (bulge), an armature bending it, a Subdivision, all
    animated over frames 1..3 with the Point light and the Sun."""
    scene = scenes.coarse_sphere_scene(mode, resolution=(192, 192), segments=8, rings=4,
                                       **material)
    scene.frame_start, scene.frame_end = 1, 3
    obj = bpy.data.objects["Sphere"]
    obj.shape_key_add(name="Basis")
    bulge = obj.shape_key_add(name="Bulge", from_mix=False)
    for i, v in enumerate(obj.data.vertices):
        bulge.data[i].co = v.co * (1.0 + 0.15 * v.co.z)
    for frame, value in ((1, 0.0), (3, 1.0)):
        bulge.value = value
        bulge.keyframe_insert("value", frame=frame)
    arm = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
    scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    bone = arm.data.edit_bones.new("Bone")
    bone.head, bone.tail = (0.0, 0.0, -1.0), (0.0, 0.0, 1.0)
    bpy.ops.object.mode_set(mode="OBJECT")
    group = obj.vertex_groups.new(name="Bone")
    for v in obj.data.vertices:
        group.add([v.index], 0.5 + 0.25 * v.co.z, "REPLACE")
    obj.modifiers.new("Armature", "ARMATURE").object = arm
    sub = obj.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1  # the reference lights the viewport's evaluated mesh
    pose = arm.pose.bones["Bone"]
    pose.rotation_mode = "XYZ"
    for frame, angle in ((1, 0.0), (3, 0.6)):
        pose.rotation_euler = (angle, 0.0, 0.3 * angle)
        pose.keyframe_insert("rotation_euler", frame=frame)
    scenes.animate_point_and_sun((1, 3))
    scene.frame_set(1)
    return scene, obj
