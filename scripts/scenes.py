"""Test and demo scenes, built with bpy from nothing (no .blend fixtures needed)."""

import math

import bpy


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def add_camera(location=(0.0, -6.0, 0.0), rotation=(math.pi / 2, 0.0, 0.0), lens=50.0,
               resolution=(64, 64)):
    scene = bpy.context.scene
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location, cam.rotation_euler = location, rotation
    cam.data.lens = lens
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    return cam


def add_light(name, kind, location, rotation=(0.0, 0.0, 0.0), **classic):
    scene = bpy.context.scene
    data = bpy.data.lights.new(name, kind)
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    spot_size = classic.pop("spot_size", None)
    if spot_size is not None:
        data.spot_size = spot_size
    for key, value in classic.items():
        setattr(data.classic_shading, key, value)
    return obj


def add_material(name, **classic):
    mat = bpy.data.materials.new(name)
    for key, value in classic.items():
        setattr(mat.classic_shading, key, value)
    return mat


def add_sphere(name="Sphere", location=(0.0, 0.0, 0.0), radius=1.0, segments=48, rings=24,
               material=None, smooth=True):
    import bmesh

    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=segments, v_segments=rings, radius=radius)
    bm.to_mesh(mesh)
    bm.free()
    for poly in mesh.polygons:
        poly.use_smooth = smooth
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location = location
    if material is not None:
        mesh.materials.append(material)
    return obj


def add_plane(name="Plane", location=(0.0, 0.0, 0.0), size=2.0, rotation=(0.0, 0.0, 0.0),
              material=None):
    half = size / 2.0
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)],
                     [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    if material is not None:
        mesh.materials.append(material)
    return obj


def three_lights_scene(resolution=(64, 64)):
    """A smooth shiny sphere under one light of each type: the foundation's test scene."""
    clear()
    add_camera(resolution=resolution)
    shiny = add_material("Shiny", use=True, diffuse=(0.7, 0.3, 0.2, 1.0),
                         specular=(0.9, 0.9, 0.9, 1.0), shininess=40.0,
                         ambient=(0.2, 0.2, 0.2, 1.0))
    add_sphere(material=shiny)
    add_light("Sun", "SUN", (0, 0, 5), rotation=(math.radians(40), math.radians(-30), 0),
              diffuse=(0.5, 0.5, 0.6, 1.0), specular=(0.5, 0.5, 0.5, 1.0))
    add_light("Point", "POINT", (2.0, -2.5, 1.5), diffuse=(0.6, 0.6, 0.5, 1.0),
              ambient=(0.05, 0.05, 0.05, 1.0), linear_attenuation=0.05,
              quadratic_attenuation=0.02)
    add_light("Spot", "SPOT", (-2.5, -3.0, 2.0),
              rotation=(math.radians(55), 0.0, math.radians(-40)),
              spot_size=math.radians(50), spot_exponent=8.0, diffuse=(0.3, 0.5, 0.9, 1.0),
              specular=(0.4, 0.4, 1.0, 1.0))
    bpy.context.scene.classic_shading.local_viewer = True
    return bpy.context.scene
