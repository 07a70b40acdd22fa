"""Test and demo scenes, built with bpy from nothing (no .blend fixtures needed)."""

import math

import bpy


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def _place(name, mesh, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), material=None):
    """A new object of ``mesh`` in the scene, placed, with ``material`` in its first slot."""
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    obj.location, obj.rotation_euler = location, rotation
    if material is not None:
        mesh.materials.append(material)
    return obj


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
    return _place(name, mesh, location, material=material)


def add_plane(name="Plane", location=(0.0, 0.0, 0.0), size=2.0, rotation=(0.0, 0.0, 0.0),
              material=None):
    half = size / 2.0
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)],
                     [], [(0, 1, 2, 3)])
    return _place(name, mesh, location, rotation, material)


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


def add_torus(name="Torus", location=(0.0, 0.0, 0.0), major=1.0, minor=0.35, material=None,
              rotation=(0.0, 0.0, 0.0), segments=64, sides=32):
    import bmesh

    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    # a circle swept around Z, made by hand (no operator context needed)
    verts = []
    for i in range(segments):
        a = 2 * math.pi * i / segments
        ring = []
        for j in range(sides):
            b = 2 * math.pi * j / sides
            r = major + minor * math.cos(b)
            ring.append(bm.verts.new((r * math.cos(a), r * math.sin(a), minor * math.sin(b))))
        verts.append(ring)
    for i in range(segments):
        for j in range(sides):
            a, b = verts[i][j], verts[(i + 1) % segments][j]
            c, d = verts[(i + 1) % segments][(j + 1) % sides], verts[i][(j + 1) % sides]
            bm.faces.new((a, b, c, d))
    bm.to_mesh(mesh)
    bm.free()
    for poly in mesh.polygons:
        poly.use_smooth = True
    return _place(name, mesh, location, rotation, material)


def demo_scene(resolution=(480, 270)):
    """Curved and flat surfaces, one light of each type, a shiny and a matte material."""
    clear()
    add_camera(location=(0.0, -7.5, 2.6), rotation=(math.radians(72), 0.0, 0.0), lens=35.0,
               resolution=resolution)
    shiny = add_material("Shiny Red", use=True, ambient=(0.2, 0.05, 0.05, 1.0),
                         diffuse=(0.75, 0.12, 0.1, 1.0), specular=(0.9, 0.9, 0.9, 1.0),
                         shininess=60.0)
    gold = add_material("Shiny Gold", use=True, ambient=(0.25, 0.2, 0.07, 1.0),
                        diffuse=(0.75, 0.61, 0.23, 1.0), specular=(0.63, 0.56, 0.37, 1.0),
                        shininess=51.2)
    matte = add_material("Matte Floor", use=True, ambient=(0.2, 0.2, 0.2, 1.0),
                         diffuse=(0.55, 0.6, 0.65, 1.0), specular=(0.0, 0.0, 0.0, 1.0))
    add_sphere("Sphere", location=(-1.3, 0.0, 1.0), material=shiny, segments=64, rings=32)
    add_torus("Torus", location=(1.5, 0.4, 0.75), material=gold,
              rotation=(math.radians(60), 0.0, math.radians(20)))
    add_plane("Floor", location=(0.0, 0.0, 0.0), size=9.0, material=matte)
    add_light("Sun", "SUN", (0, 0, 6), rotation=(math.radians(35), math.radians(-25), 0),
              diffuse=(0.45, 0.45, 0.5, 1.0), specular=(0.6, 0.6, 0.6, 1.0))
    add_light("Point", "POINT", (2.5, -2.0, 2.5), diffuse=(0.7, 0.6, 0.45, 1.0),
              specular=(0.8, 0.7, 0.5, 1.0), linear_attenuation=0.1,
              quadratic_attenuation=0.03)
    add_light("Spot", "SPOT", (-2.0, -3.0, 4.0),
              rotation=(math.radians(40), 0.0, math.radians(-30)),
              spot_size=math.radians(45), spot_exponent=10.0, diffuse=(0.3, 0.45, 0.9, 1.0),
              specular=(0.5, 0.6, 1.0, 1.0), ambient=(0.05, 0.05, 0.1, 1.0))
    scene = bpy.context.scene
    scene.classic_shading.local_viewer = True
    scene.classic_shading.ambient = (0.15, 0.15, 0.15, 1.0)
    return scene


def classic_demo(mode="GOURAUD", resolution=(480, 270), **scene_settings):
    """The demo with every material in ``mode`` and the scene's classic settings
    ``scene_settings`` (two_side, color_control, ...), its classic materials up to date."""
    from classic_shading.addon.refresh import update

    scene = demo_scene(resolution=resolution)
    for mat in bpy.data.materials:
        mat.classic_shading.mode = mode
    for key, value in scene_settings.items():
        setattr(scene.classic_shading, key, value)
    update.update_materials(scene)
    return scene


def coarse_sphere_scene(mode="GOURAUD", resolution=(128, 128), segments=16, rings=8,
                        **material):
    """A coarse smooth sphere under one light of each type, in ``mode``."""
    scene = three_lights_scene(resolution)
    bpy.data.objects.remove(bpy.data.objects["Sphere"])
    mat = bpy.data.materials["Shiny"]
    mat.classic_shading.mode = mode
    for key, value in material.items():
        setattr(mat.classic_shading, key, value)
    add_sphere(material=mat, segments=segments, rings=rings)
    return scene


def points_with_nodes(name, points, tree_name):
    """An object of loose ``points`` whose Geometry Nodes modifier (named ``tree_name``) has an
    empty tree: (object, tree, its Group Input, its Group Output), for a scene to fill."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(p) for p in points], [], [])
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    tree = bpy.data.node_groups.new(tree_name, "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    group_in, group_out = tree.nodes.new("NodeGroupInput"), tree.nodes.new("NodeGroupOutput")
    obj.modifiers.new(tree_name, "NODES").node_group = tree
    return obj, tree, group_in, group_out


def back_faces_scene(mode="GOURAUD", two_side=True, resolution=(128, 128)):
    """A sheet seen from behind (its back towards the camera), lit by a point light on the
    camera's side: two-sided lighting shows it, one-sided leaves it dark."""
    clear()
    add_camera(location=(0.0, -4.0, 0.0), resolution=resolution)
    mat = add_material("Matte", use=True, mode=mode, flat_rule="PROVOKING",
                       diffuse=(0.9, 0.6, 0.3, 1.0), specular=(0.5, 0.5, 0.5, 1.0),
                       shininess=8.0)
    grid = add_grid("Sheet", size=1.6, cuts=3, material=mat)
    grid.rotation_euler = (math.radians(-90), 0.3, 0.0)  # its back towards the camera
    add_light("Lamp", "POINT", (0.5, -2.0, 0.8), linear_attenuation=0.1)
    scene = bpy.context.scene
    scene.classic_shading.two_side = two_side
    scene.classic_shading.local_viewer = True
    return scene


# --- scene builders for scripts/course_pictures.py ---------------------------------------

def add_mesh(name, verts, faces, location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0),
             material=None, smooth=True):
    """A mesh object from vertex positions and polygons (vertex index tuples)."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in verts], [], [tuple(f) for f in faces])
    mesh.update()
    for poly in mesh.polygons:
        poly.use_smooth = smooth
    return _place(name, mesh, location, rotation, material)


def add_grid(name="Grid", location=(0.0, 0.0, 0.0), size=2.0, cuts=4, rotation=(0.0, 0.0, 0.0),
             material=None):
    """A flat square of ``cuts`` x ``cuts`` quads in the XY plane, facing +Z."""
    half = size / 2.0
    n = cuts + 1
    verts = [(-half + size * i / cuts, -half + size * j / cuts, 0.0)
             for j in range(n) for i in range(n)]
    faces = [(j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i)
             for j in range(cuts) for i in range(cuts)]
    return add_mesh(name, verts, faces, location, rotation, material, smooth=True)


def add_cylinder(name="Cylinder", location=(0.0, 0.0, 0.0), radius=1.0, depth=2.0,
                 segments=8, rotation=(0.0, 0.0, 0.0), material=None, smooth=True,
                 caps="FAN", side_triangles=False):
    """A cylinder along Z: ``segments`` side quads (or two triangles each, the diagonal from
    the lower left to the upper right, when ``side_triangles``), and caps that are triangle
    fans around a centre vertex ("FAN"), triangle fans from the rim's first vertex
    ("RIM_FAN", as a naive n-gon triangulation makes), one n-gon each ("NGON") or none
    (None)."""
    h = depth / 2.0
    ring = [(radius * math.cos(2 * math.pi * i / segments),
             radius * math.sin(2 * math.pi * i / segments)) for i in range(segments)]
    verts = [(x, y, -h) for x, y in ring] + [(x, y, h) for x, y in ring]
    faces = []
    for i in range(segments):
        a, b = i, (i + 1) % segments
        c, d = b + segments, a + segments
        faces += [(a, b, c), (a, c, d)] if side_triangles else [(a, b, c, d)]
    if caps == "FAN":
        bottom, top = len(verts), len(verts) + 1
        verts += [(0.0, 0.0, -h), (0.0, 0.0, h)]
        for i in range(segments):
            j = (i + 1) % segments
            faces += [(bottom, j, i), (top, i + segments, j + segments)]
    elif caps == "RIM_FAN":
        for i in range(1, segments - 1):
            faces += [(0, i + 1, i), (segments, segments + i, segments + i + 1)]
    elif caps == "NGON":
        faces += [tuple(reversed(range(segments))), tuple(range(segments, 2 * segments))]
    return add_mesh(name, verts, faces, location, rotation, material, smooth)


def animate_point_and_sun(frames=(1, 3)):
    """Keyframes the farm tests share: the Point light moves and the Sun turns between the
    first and the last of ``frames``."""
    first, last = frames
    point = bpy.data.objects["Point"]
    for frame, loc in ((first, (2.0, -2.5, 1.5)), (last, (-2.0, -2.0, -1.0))):
        point.location = loc
        point.keyframe_insert("location", frame=frame)
    sun = bpy.data.objects["Sun"]
    for frame, rot in ((first, (0.7, -0.5, 0.0)), (last, (-0.4, 0.9, 0.2))):
        sun.rotation_euler = rot
        sun.keyframe_insert("rotation_euler", frame=frame)


def highlight_sphere_scene(segments=16, rings=8, resolution=(160, 160)):
    """A shiny sphere under one point light, its highlight on the upper left (no cone edge,
    no step: every error Gouraud makes there shrinks with finer tessellation)."""
    clear()
    add_camera(location=(0.0, -6.0, 0.0), lens=70.0, resolution=resolution)
    shiny = add_material("Shiny", use=True, mode="GOURAUD", ambient=(0.2, 0.2, 0.2, 1.0),
                         diffuse=(0.7, 0.25, 0.15, 1.0), specular=(0.9, 0.9, 0.9, 1.0),
                         shininess=40.0)
    add_sphere(material=shiny, segments=segments, rings=rings)
    add_light("Light", "POINT", (-3.0, -5.0, 3.0), diffuse=(0.9, 0.9, 0.9, 1.0))
    bpy.context.scene.classic_shading.local_viewer = True
    return bpy.context.scene


# --- textures, colour material, fog (issue 14) ---------------------------------------------

ENV_CASES = [  # (env mode, format, filter, wrap): every environment, both of the rest
    ("MODULATE", "RGBA", "LINEAR", "REPEAT"), ("REPLACE", "RGB", "NEAREST", "REPEAT"),
    ("DECAL", "RGBA", "NEAREST", "CLAMP_TO_EDGE"), ("BLEND", "RGB", "LINEAR", "CLAMP_TO_EDGE"),
    ("ADD", "RGBA", "LINEAR", "REPEAT")]
COLOR_MATERIAL_CASES = ["AMBIENT_AND_DIFFUSE", "AMBIENT", "DIFFUSE", "SPECULAR", "EMISSION"]


def code_image(name="Codes", size=(6, 4), seed=3):
    """A small byte image of random 8-bit codes (sRGB colour space, Blender's default for a
    byte image: the trees must still sample codes / 255), packed into the file."""
    import numpy as np

    w, h = size
    img = bpy.data.images.new(name, w, h, alpha=True)
    codes = np.random.default_rng(seed).integers(0, 256, (h, w, 4))
    img.pixels.foreach_set((codes / 255.0).astype(np.float32).ravel())
    img.pack()
    return img


def _uv_and_colors(obj, seed):
    """A UV map running a little past [0, 1] (REPEAT against CLAMP_TO_EDGE) and a random
    per-vertex float colour attribute 'Col'."""
    import numpy as np

    mesh = obj.data
    uv = mesh.uv_layers.new(name="UVMap")
    co = np.array([v.co[:] for v in mesh.vertices])
    lo, hi = co.min(0), co.max(0)
    for loop in mesh.loops:
        x, y = (co[loop.vertex_index] - lo)[:2] / np.maximum(hi - lo, 1e-9)[:2]
        uv.data[loop.index].uv = (1.3 * x - 0.15, 1.2 * y - 0.1)
    col = mesh.color_attributes.new("Col", "FLOAT_COLOR", "POINT")
    rng = np.random.default_rng(seed)
    for d in col.data:
        d.color = tuple(rng.uniform(0.05, 0.95, 3)) + (1.0,)


def fragment_scene(mode="PIXEL", resolution=(200, 80)):
    """Ten tilted 2x2 grids facing the camera, in two rows: the five texture environments
    on top, the five colour-material modes below, all in ``mode``, under a Point and a Sun,
    separate specular colour on (the colour sum)."""
    scene = bpy.context.scene
    add_camera(location=(0.0, -9.0, 0.0), resolution=resolution, lens=50.0)
    scene.camera.data.sensor_fit = "HORIZONTAL"
    add_light("Point", "POINT", (0.5, -3.0, 1.5), diffuse=(0.9, 0.85, 0.8, 1.0),
              specular=(1.0, 1.0, 1.0, 1.0), ambient=(0.05, 0.05, 0.05, 1.0),
              linear_attenuation=0.05)
    add_light("Sun", "SUN", (0.0, 0.0, 5.0), rotation=(math.radians(-40), math.radians(25), 0),
              diffuse=(0.3, 0.35, 0.4, 1.0), specular=(0.4, 0.4, 0.4, 1.0))
    scene.classic_shading.color_control = "SEPARATE_SPECULAR_COLOR"
    image = code_image()
    base = dict(ambient=(0.3, 0.25, 0.2, 1.0), diffuse=(0.7, 0.6, 0.55, 1.0),
                specular=(0.5, 0.5, 0.5, 1.0), shininess=12.0, emission=(0.02, 0.0, 0.03, 1.0))
    cases = [("tex", c) for c in ENV_CASES] + [("cm", c) for c in COLOR_MATERIAL_CASES]
    for index, (kind, case) in enumerate(cases):
        mat = add_material(f"{kind} {case if kind == 'cm' else case[0]}", use=True,
                           mode=mode, flat_rule="PROVOKING", **base)
        if kind == "tex":
            t = mat.classic_shading.texture
            t.use, t.image = True, image
            t.env_mode, t.format, t.filter, t.wrap = case
            t.env_color = (0.2, 0.8, 0.4, 1.0)
        else:
            cm = mat.classic_shading.color_material
            cm.use, cm.attribute, cm.mode = True, "Col", case
        row, col = divmod(index, 5)
        obj = add_grid(f"Grid {index}", location=(-3.2 + 1.6 * col, 0.0, 0.8 - 1.6 * row),
                       size=1.4, cuts=2, rotation=(math.radians(75), math.radians(10 * col - 20),
                                                   0.0), material=mat)
        _uv_and_colors(obj, seed=index)
    return scene


def emission_material(name):
    """A material that is one constant Emission shader: next to nothing to compile or run."""
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    emission = nodes.new("ShaderNodeEmission")
    output = nodes.new("ShaderNodeOutputMaterial")
    mat.node_tree.links.new(emission.outputs[0], output.inputs[0])
    return mat
