"""Reading the Blender scene into a ``LightingState``: the only place that knows both.

Nothing is changed here. The state is validated before anything uses it, so a bad value
stops an operator before it has touched the scene.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import bpy

from mathutils import Vector

from ..lighting.state import (
    DIRECTIONAL,
    POINT,
    SPOT,
    AlphaTest,
    Blend,
    Camera,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    LightModel,
    Material,
    StateError,
    Texture,
)
from . import instance_sources, light_linking

CLASSIC_TYPE = {"SUN": DIRECTIONAL, "POINT": POINT, "SPOT": SPOT, "AREA": SPOT}


@dataclass
class Gathered:
    state: LightingState
    light_objects: dict = field(default_factory=dict)  # state light name -> bpy object
    camera_object: object = None
    warnings: list = field(default_factory=list)
    excluded: list = field(default_factory=list)  # (light name, why it takes no part)


def renders(obj, view_layer) -> bool:
    """Whether ``obj`` takes part in a render of ``view_layer`` (one object: for many,
    ``render_test``)."""
    if obj.hide_render:
        return False
    if view_layer is not None and obj.name not in view_layer.objects:
        return False
    for coll in obj.users_collection:
        if coll.hide_render:
            return False
    return True


def render_test(view_layer):
    """``renders`` for many objects of ``view_layer``: the view layer's objects and those of
    the collections hidden from rendering looked up once (through Blender's API each is a
    walk over every object, for each object: a cost that grew with the square of the
    scene)."""
    import bpy

    def members(objects):
        return {o.as_pointer() for o in objects}

    layer = None if view_layer is None else members(view_layer.objects)
    hidden = set()
    for coll in list(bpy.data.collections) + [s.collection for s in bpy.data.scenes]:
        if coll.hide_render:
            hidden |= members(coll.objects)

    def test(obj) -> bool:
        if obj.hide_render:
            return False
        key = obj.as_pointer()
        return (layer is None or key in layer) and key not in hidden
    return test


def rendered_objects(scene, view_layer) -> list:
    """The scene's objects that a render of ``view_layer`` renders (``renders``)."""
    test = render_test(view_layer)
    return [o for o in scene.objects if test(o)]


def drawn_objects(scene, view_layer, depsgraph=None):
    """The objects a render of ``view_layer`` draws: those it renders, and those it draws
    only through instances (``instance_sources.drawn_sources``: a collection excluded from
    the view layer and only instanced, say), in name order."""
    rendered = rendered_objects(scene, view_layer)
    return sorted(rendered + instance_sources.drawn_sources(rendered, view_layer, depsgraph),
                  key=lambda o: o.name)


def _floats(seq):
    return tuple(float(x) for x in seq)


def _parented_to(obj, target) -> bool:
    parent = obj.parent
    while parent is not None:
        if parent == target:
            return True
        parent = parent.parent
    return False


def light_from_object(obj, camera_obj=None) -> Light:
    if obj.data is None:
        raise StateError(obj.name, "data", None, "is missing: a light object needs light data")
    data = obj.data
    cs = data.classic_shading
    kind = CLASSIC_TYPE.get(data.type)
    if kind is None:
        raise StateError(obj.name, "type", data.type, "is not a light type Classic Shading knows")
    M = obj.matrix_world
    R = M.to_3x3()
    forward = R @ Vector((0.0, 0.0, -1.0))
    light = Light(
        name=obj.name, type=kind,
        ambient=_floats(cs.ambient), diffuse=_floats(cs.diffuse), specular=_floats(cs.specular),
        position=_floats(M.translation),
        direction=_floats(-forward) if forward.length > 0 else (0.0, 0.0, 0.0),
        spot_direction=_floats(forward) if forward.length > 0 else (0.0, 0.0, 0.0),
        constant_attenuation=float(cs.constant_attenuation),
        linear_attenuation=float(cs.linear_attenuation),
        quadratic_attenuation=float(cs.quadratic_attenuation),
        fixed_to="camera" if camera_obj is not None and _parented_to(obj, camera_obj) else "world",
    )
    if data.type == "SPOT":
        # Blender's largest spot size is float32(pi), a hair above pi: cutoff 90, not 90.0000025
        light.spot_cutoff = min(math.degrees(float(data.spot_size)) / 2.0, 90.0)
        light.spot_exponent = float(cs.spot_exponent)
    elif data.type == "AREA":
        light.spot_cutoff, light.spot_exponent, light.source_type = 90.0, 1.0, "AREA"
    if kind == DIRECTIONAL:
        light.constant_attenuation, light.linear_attenuation = 1.0, 0.0
        light.quadratic_attenuation = 0.0
    return light


def texture_from_blender(mat):
    """The material's texture as the state describes it (texels are read on demand, by
    ``texels_of``: a refresh needs only the image's name and size)."""
    t = mat.classic_shading.texture
    if not t.use:
        return None
    if t.image is None:
        raise StateError(mat.name, "texture.image", None, "is not set (choose an image)")
    image = t.image
    if tuple(image.size) == (0, 0) or image.size[0] * image.size[1] == 0:
        where = f" ({image.filepath})" if image.filepath else ""
        raise StateError(mat.name, f"texture image {image.name!r}", tuple(image.size),
                         f"has no pixels: its file is missing or empty{where}")
    return Texture(image=image.name, uv_map=t.uv_map, env_mode=t.env_mode,
                   env_color=_floats(t.env_color), filter=t.filter, wrap=t.wrap,
                   format=t.format)


def texels_of(image):
    """What OpenGL samples from ``image``: (height, width, 4) float32, row 0 at the bottom
    (Blender's own pixel order), codes / 255 for a byte image."""
    import numpy as np

    w, h = image.size
    channels = image.channels
    flat = np.empty(w * h * channels, dtype=np.float32)
    image.pixels.foreach_get(flat)
    px = flat.reshape(h, w, channels)
    if channels == 4:
        return px
    out = np.ones((h, w, 4), dtype=np.float32)
    out[..., :min(channels, 3)] = px[..., :3]
    if channels == 1:
        out[..., 1] = out[..., 2] = px[..., 0]
    return out


def color_material_from_blender(mat):
    cm = mat.classic_shading.color_material
    if not cm.use:
        return None
    return ColorMaterial(attribute=cm.attribute, mode=cm.mode)


def material_from_blender(mat) -> Material:
    cs = mat.classic_shading
    alpha = cs.alpha
    return Material(
        name=mat.name, emission=_floats(cs.emission), ambient=_floats(cs.ambient),
        diffuse=_floats(cs.diffuse), specular=_floats(cs.specular),
        shininess=float(cs.shininess), specular_model=cs.specular_model, mode=cs.mode,
        flat_rule=cs.flat_rule, vertex_normals=cs.vertex_normals,
        texture=texture_from_blender(mat), color_material=color_material_from_blender(mat),
        alpha_test=AlphaTest(alpha.func, float(alpha.ref)) if alpha.test else None,
        blend=Blend() if alpha.blend else None)


def fog_from_scene(scene):
    f = scene.classic_shading.fog
    if not f.use:
        return None
    return Fog(mode=f.mode, density=float(f.density), start=float(f.start), end=float(f.end),
               color=_floats(f.color), distance=f.distance)


def light_model_from_scene(scene) -> LightModel:
    cs = scene.classic_shading
    return LightModel(ambient=_floats(cs.ambient), local_viewer=bool(cs.local_viewer),
                      two_side=bool(cs.two_side), color_control=cs.color_control,
                      clamp=bool(cs.clamp))


def camera_from_object(cam_obj, scene) -> Camera:
    render = scene.render
    scale = render.resolution_percentage / 100.0
    res = (max(1, int(render.resolution_x * scale)), max(1, int(render.resolution_y * scale)))
    M = cam_obj.matrix_world.normalized()
    corners = cam_obj.data.view_frame(scene=scene)
    ortho = cam_obj.data.type == "ORTHO"
    if ortho:
        xs = [c.x for c in corners]
        ys = [c.y for c in corners]
    else:
        xs = [c.x / -c.z for c in corners]
        ys = [c.y / -c.z for c in corners]
    return Camera(name=cam_obj.name, matrix_world=tuple(_floats(row) for row in M),
                  frame=(min(xs), max(xs), min(ys), max(ys)), resolution=res, ortho=ortho,
                  clip_start=float(cam_obj.data.clip_start), clip_end=float(cam_obj.data.clip_end))


def classic_materials(scene, view_layer=None):
    """Classic materials used by the objects a render draws (instances' included), in name
    order."""
    found = {}
    rendered = rendered_objects(scene, view_layer)
    for mat in instance_sources.tree_materials(rendered, view_layer):
        if mat.classic_shading.use:
            found[mat.name] = mat
    for obj in drawn_objects(scene, view_layer):
        mats = [s.material for s in getattr(obj, "material_slots", ())]
        for mat in mats + instance_sources.realized_materials(obj):
            if mat is not None and mat.classic_shading.use:
                found[mat.name] = mat
    return [found[k] for k in sorted(found)]


COLOR_TYPES, COLOR_DOMAINS = ("FLOAT_COLOR", "BYTE_COLOR"), ("POINT", "CORNER")


def _mesh_attribute_problem(mesh, cm):
    """Why ``mesh`` cannot give colour material ``cm`` its per-vertex colour, or None."""
    attr = mesh.attributes.get(cm.attribute)
    if attr is None:
        have = [a.name for a in mesh.color_attributes  # the extension's own bakes aside
                if not a.name.startswith("classic_shading")]
        return cm.attribute, ("is not an attribute of the mesh (its colour attributes: "
                              f"{', '.join(have) or 'none'})")
    if attr.data_type not in COLOR_TYPES:
        return cm.attribute, f"is a {attr.data_type} attribute, not a colour"
    if attr.domain not in COLOR_DOMAINS:
        return cm.attribute, (f"is on the {attr.domain} domain; a vertex colour is per point "
                              "or per face corner")
    return None


def _mesh_uv_problem(mesh, texture):
    if texture.uv_map:
        if mesh.uv_layers.get(texture.uv_map) is None:
            have = [uv.name for uv in mesh.uv_layers]
            return texture.uv_map, f"is not a UV map of the mesh (its UV maps: " \
                                   f"{', '.join(have) or 'none'})"
    elif not len(mesh.uv_layers):
        return "", "names the active UV map, but the mesh has no UV map"
    return None


def check_meshes(scene, view_layer, state):
    """Every rendered mesh drawn with a textured or colour-material classic material has
    the UV map and colour attribute it names (raises StateError naming the object, the
    material and the value). The evaluated mesh counts: modifiers may add them."""
    wanted = {m.name: m for m in state.materials
              if m.texture is not None or m.color_material is not None}
    if not wanted:
        return
    depsgraph = None
    for obj in drawn_objects(scene, view_layer):
        if obj.type != "MESH":
            continue
        for slot in obj.material_slots:
            m = wanted.get(slot.material.name) if slot.material is not None else None
            if m is None:
                continue
            checks = []
            if m.texture is not None:
                checks.append(("texture.uv_map", _mesh_uv_problem, m.texture))
            if m.color_material is not None:
                checks.append(("color_material.attribute", _mesh_attribute_problem,
                               m.color_material))
            for key, check, setting in checks:
                problem = check(obj.data, setting)
                if problem is not None and obj.modifiers:
                    depsgraph = depsgraph or bpy.context.evaluated_depsgraph_get()
                    problem = check(obj.evaluated_get(depsgraph).data, setting)
                if problem is not None:
                    raise StateError(f"{obj.name} (material {m.name})", key, *problem)


def gather(scene, view_layer=None, materials=None) -> Gathered:
    """The validated lighting state of ``scene`` (raises StateError naming the culprit)."""
    if view_layer is None:
        view_layer = bpy.context.view_layer if bpy.context.scene == scene else scene.view_layers[0]
    camera_obj = scene.camera
    result = Gathered(state=LightingState(light_model=light_model_from_scene(scene),
                                          fog=fog_from_scene(scene)))
    rendered = render_test(view_layer)
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type != "LIGHT":
            continue
        if not rendered(obj):
            result.excluded.append((obj.name, "is hidden or disabled for rendering"))
            continue
        if obj.data is not None and not obj.data.classic_shading.use:
            result.excluded.append((obj.name, "has Classic Light switched off"))
            continue
        light = light_from_object(obj, camera_obj)
        if light.source_type == "AREA":
            result.warnings.append(
                f"{obj.name}: an Area light is lit as a spot light with cutoff 90 and "
                "exponent 1 (a Lambertian emitter)")
        result.state.lights.append(light)
        result.light_objects[light.name] = obj
    mats = classic_materials(scene, view_layer) if materials is None else materials
    result.state.materials = [material_from_blender(m) for m in mats]
    drawn = [o for o in drawn_objects(scene, view_layer) if o.type != "LIGHT"]
    result.state.objects = light_linking.object_lights(
        drawn, result.light_objects, {m.name for m in result.state.materials})
    if camera_obj is not None:
        result.state.camera = camera_from_object(camera_obj, scene)
        result.camera_object = camera_obj
    result.state.validate()
    check_meshes(scene, view_layer, result.state)
    return result
