"""glTF with classic lighting, written by Blender's own glTF exporter.

The extension prepares, in a scene of its own, what that exporter is to write, and drives it
(no glTF writer here): per mesh object a mesh as it renders, its classic colours in a colour
attribute (``gltf_colors``: the OpenGL values, or sRGB-decoded ones for colour-managed
engines; flat as split vertices; two-sided lighting as the faces again, reversed, with the
back colours, every face single-sided), materials laid out as Blender's glTF importer lays
out a KHR_materials_unlit material (Emission of colour attribute x texture behind the Light
Path trick, alpha through a Mix with Transparent: the layout its exporter reads back), the
lights as Blender lights whose colour, power, custom distance and spot size are the
KHR_lights_punctual fits (``lighting/gltf_lights``, exported in the exporter's RAW lighting
mode), and the camera. Each light's OpenGL values go along as its extras, so that the round
trip through Blender's importer gives them back (``gltf_roundtrip``).

The names in the file are the scene's: while the exporter runs, a scene ID of a name the
export needs is renamed aside, and named back after (the refresh is held meanwhile). The
file is written whole or not at all: into a temporary folder beside it, then moved.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass, field

import bpy

import numpy as np
from mathutils import Matrix, Vector

from ..lighting import gltf_lights, mesh_geometry as mg
from ..lighting.state import GOURAUD, PIXEL, SEPARATE_SPECULAR_COLOR, StateError
from ..refresh import refresh_guard
from ..scene import gather
from ..scene.mesh_read import arrays_of
from . import gltf_colors

COLOR = "classic_shading_color"  # the colour attribute written as COLOR_0
LIGHT_EXTRAS = "classic_shading_gl_light"  # a light's OpenGL values, as glTF extras
FORMATS = {".glb": "GLB", ".gltf": "GLTF_SEPARATE"}
SUPPORTED_ENV = ("MODULATE", "REPLACE")  # what glTF's baseColorTexture x COLOR_0 can say


@dataclass
class Report:
    """What an export wrote and what it could not say (``warnings``, one line each)."""

    path: str
    objects: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    lights: list = field(default_factory=list)  # gltf_lights.PunctualLight
    corners: int = 0  # face corners of the meshes written (front faces)
    warnings: list = field(default_factory=list)


def _mode_of(material, mode, report):
    """The mode a classic material is exported in: ``mode`` (GOURAUD, FLAT) or its own, a
    per-pixel one lit per vertex."""
    if mode is not None:
        return mode
    if material.mode == PIXEL:
        report.warnings.append(f"{material.name}: per-pixel lighting has no vertex-colour "
                               "form: lit per vertex (Gouraud) for the glTF")
        return GOURAUD
    return material.mode


def _material_warnings(material, state, linear, report):
    w = report.warnings
    t = material.texture
    if t is not None:
        if t.env_mode not in SUPPORTED_ENV:
            w.append(f"{material.name}: texture environment {t.env_mode} has no glTF form "
                     "(baseColorTexture multiplies): written as MODULATE")
        if not linear:
            w.append(f"{material.name}: glTF engines decode a base colour texture from sRGB "
                     "(OpenGL takes its codes as they are): with OpenGL-value colours the "
                     "texture shows darker; the linear colours suit textures")
        if state.light_model.color_control == SEPARATE_SPECULAR_COLOR:
            w.append(f"{material.name}: separate specular adds the highlight after the "
                     "texture, which glTF cannot: the sum is baked, the texture tints it")
    if state.fog is not None:
        w.append(f"{material.name}: fog ({state.fog.mode}) has no glTF form: left out")
    a = material.alpha_test
    if a is not None and a.func not in ("ALWAYS", "GEQUAL"):
        if material.blend is not None:
            w.append(f"{material.name}: the alpha test {a.func} {a.ref:g} and blending: glTF "
                     "has one alpha mode: BLEND, the test left out")
        elif a.func == "GREATER":
            w.append(f"{material.name}: alpha test GREATER {a.ref:g} as glTF's MASK "
                     f"(alpha >= {a.ref:g}): an alpha of exactly {a.ref:g} is drawn")
        else:
            w.append(f"{material.name}: alpha test {a.func} {a.ref:g} has no glTF form "
                     "(MASK keeps alpha >= cutoff): left out, opaque")
    elif a is not None and a.func == "GEQUAL" and material.blend is not None:
        w.append(f"{material.name}: the alpha test GEQUAL {a.ref:g} and blending: glTF has "
                 "one alpha mode: BLEND, the test left out")


def _alpha_mode(material):
    """("OPAQUE" | "MASK" | "BLEND", cutoff) as glTF can say the material's alpha."""
    if material.blend is not None:
        return "BLEND", None
    a = material.alpha_test
    if a is not None and a.func in ("GEQUAL", "GREATER"):
        return "MASK", min(max(a.ref, 0.0), 1.0)
    return "OPAQUE", None


def _unlit_material(name, material, image, two_sided_geometry, culls):
    """A material laid out as Blender's glTF importer makes a KHR_materials_unlit one."""
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    nodes, links = tree.nodes, tree.links
    out = nodes.new("ShaderNodeOutputMaterial")
    emission = nodes.new("ShaderNodeEmission")
    path = nodes.new("ShaderNodeLightPath")
    clear = nodes.new("ShaderNodeBsdfTransparent")
    trick = nodes.new("ShaderNodeMixShader")
    links.new(trick.inputs[0], path.outputs["Is Camera Ray"])
    links.new(trick.inputs[1], clear.outputs[0])
    links.new(trick.inputs[2], emission.outputs[0])
    env = material.texture.env_mode if material.texture is not None else None
    vertex = None
    if env != "REPLACE" or material.texture.format == "RGB":
        vertex = nodes.new("ShaderNodeVertexColor")
        vertex.layer_name = COLOR
    texture = None
    if image is not None:
        texture = nodes.new("ShaderNodeTexImage")
        texture.image = image
        texture.interpolation = "Closest" if material.texture.filter == "NEAREST" else "Linear"
        texture.extension = "REPEAT" if material.texture.wrap == "REPEAT" else "EXTEND"
        if material.texture.uv_map:
            uv = nodes.new("ShaderNodeUVMap")
            uv.uv_map = material.texture.uv_map
            links.new(texture.inputs["Vector"], uv.outputs["UV"])
    color_socket = emission.inputs["Color"]
    if texture is not None and vertex is not None and env != "REPLACE":
        mix = nodes.new("ShaderNodeMix")
        mix.data_type, mix.blend_type = "RGBA", "MULTIPLY"
        mix.inputs["Factor"].default_value = 1.0
        links.new(color_socket, mix.outputs[2])
        links.new(mix.inputs[6], texture.outputs["Color"])
        links.new(mix.inputs[7], vertex.outputs["Color"])
    elif texture is not None:
        links.new(color_socket, texture.outputs["Color"])
    else:
        links.new(color_socket, vertex.outputs["Color"])
    mode, cutoff = _alpha_mode(material)
    if mode == "OPAQUE":
        links.new(out.inputs["Surface"], trick.outputs[0])
    else:
        alpha_mix = nodes.new("ShaderNodeMixShader")
        links.new(alpha_mix.inputs[1], clear.outputs[0])
        links.new(alpha_mix.inputs[2], trick.outputs[0])
        links.new(out.inputs["Surface"], alpha_mix.outputs[0])
        alpha_socket = alpha_mix.inputs[0]
        if mode == "MASK":  # the importer's clip: 1 - (alpha < cutoff)
            one_minus = nodes.new("ShaderNodeMath")
            one_minus.operation = "SUBTRACT"
            one_minus.inputs[0].default_value = 1.0
            less = nodes.new("ShaderNodeMath")
            less.operation = "LESS_THAN"
            less.inputs[1].default_value = cutoff
            links.new(alpha_socket, one_minus.outputs[0])
            links.new(one_minus.inputs[1], less.outputs[0])
            alpha_socket = less.inputs[0]
        textured_alpha = texture is not None and material.texture.format == "RGBA"
        if textured_alpha and vertex is not None:
            times = nodes.new("ShaderNodeMath")
            times.operation = "MULTIPLY"
            links.new(alpha_socket, times.outputs[0])
            links.new(times.inputs[0], texture.outputs["Alpha"])
            links.new(times.inputs[1], vertex.outputs["Alpha"])
        elif textured_alpha:
            links.new(alpha_socket, texture.outputs["Alpha"])
        else:
            links.new(alpha_socket, vertex.outputs["Alpha"])
    mat.use_backface_culling = two_sided_geometry or culls
    return mat


def _build_mesh(name, mesh, arrays, colors, slot_is_classic, two_side):
    """A mesh of ``arrays`` (the evaluated ``mesh``'s) with ``colors`` in COLOR per corner:
    with ``two_side``, its classic polygons again, reversed, on copies of the vertices,
    carrying the back colours and the opposite normals. UV maps, smooth flags, corner normals
    and slots as evaluated."""
    poly = arrays.poly
    F, C = len(poly.loop_start), len(poly.corner_vert)
    face_slot = np.clip(arrays.poly_material, 0, max(len(slot_is_classic) - 1, 0))
    doubled = np.nonzero(np.asarray(slot_is_classic, bool)[face_slot])[0] if two_side \
        else np.zeros(0, np.int64)
    # the reversed copies: polygon f's corners from its last to its first
    starts, totals = poly.loop_start[doubled], poly.loop_total[doubled]
    rev = np.concatenate([np.arange(s + t - 1, s - 1, -1) for s, t in zip(starts, totals)]) \
        if len(doubled) else np.zeros(0, np.int64)
    corners = np.concatenate([np.arange(C), rev]).astype(np.int64)
    loop_start = np.concatenate([poly.loop_start,
                                 C + np.concatenate([[0], np.cumsum(totals)[:-1]])
                                 if len(doubled) else np.zeros(0, np.int64)])
    out = bpy.data.meshes.new(name)
    V = len(poly.positions)
    # the reversed copies on vertices of their own: two faces on the same vertices are no
    # valid Blender mesh (the exporter would drop one)
    twice = 2 if len(doubled) else 1
    out.vertices.add(V * twice)
    out.vertices.foreach_set("co", np.tile(poly.positions.astype(np.float32), (twice, 1)).ravel())
    out.loops.add(len(corners))
    verts = poly.corner_vert[corners] + np.where(np.arange(len(corners)) >= C, V, 0)
    out.loops.foreach_set("vertex_index", verts.astype(np.int32))
    out.polygons.add(F + len(doubled))
    out.polygons.foreach_set("loop_start", loop_start.astype(np.int32))
    faces = np.concatenate([np.arange(F), doubled]).astype(np.int64)
    out.polygons.foreach_set("material_index", arrays.poly_material[faces].astype(np.int32))
    smooth = np.empty(F, bool)
    mesh.polygons.foreach_get("use_smooth", smooth)
    out.polygons.foreach_set("use_smooth", smooth[faces])
    out.update(calc_edges=True)
    for layer in mesh.uv_layers:
        uv = np.empty(C * 2, np.float32)
        layer.data.foreach_get("uv", uv)
        new = out.uv_layers.new(name=layer.name)
        new.data.foreach_set("uv", uv.reshape(-1, 2)[corners].ravel())
        if layer.active_render:
            new.active_render = True
    color = out.color_attributes.new(COLOR, "FLOAT_COLOR", "CORNER")
    values = colors.front if colors.back is None else \
        np.concatenate([colors.front, colors.back[rev]])
    color.data.foreach_set("color", np.ascontiguousarray(values, np.float32).ravel())
    out.color_attributes.active_color = color
    normals = np.asarray(arrays.corner_normals, np.float64)
    normals = np.concatenate([normals, -normals[rev]])
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.where(length > 0, normals / np.where(length > 0, length, 1.0), 0.0)
    out.normals_split_custom_set(normals.astype(np.float32).tolist())
    return out


def _light_distances(light, points):
    """[near, far] from a positional light to the exported points (world), or the table's."""
    if not len(points):
        return 0.5, 10.0
    d = np.linalg.norm(points - np.asarray(light.position, dtype=np.float64), axis=1)
    return float(d.min()), float(d.max())


def _light_object(fit, light, name):
    """A Blender light whose glTF export (RAW mode) is ``fit``, with ``light``'s OpenGL
    values as custom properties (the glTF extras)."""
    kind = {"directional": "SUN", "point": "POINT", "spot": "SPOT"}[fit.type]
    data = bpy.data.lights.new(name, kind)
    data.color = fit.color
    data.energy = fit.intensity
    if fit.range is not None:
        data.use_custom_distance = True
        data.cutoff_distance = fit.range
    if kind == "SPOT":
        data.spot_size = 2.0 * fit.outer
        data.spot_blend = 1.0 - fit.inner / fit.outer
    data[LIGHT_EXTRAS] = {
        "ambient": list(light.ambient), "diffuse": list(light.diffuse),
        "specular": list(light.specular),
        "attenuation": [light.constant_attenuation, light.linear_attenuation,
                        light.quadratic_attenuation],
        "spot_cutoff": light.spot_cutoff, "spot_exponent": light.spot_exponent}
    obj = bpy.data.objects.new(name, data)
    forward = Vector(light.spot_direction) if kind == "SPOT" else -Vector(light.direction)
    rotation = forward.normalized().to_track_quat("-Z", "Y").to_matrix().to_4x4()
    obj.matrix_world = Matrix.Translation(Vector(light.position)) @ rotation
    return obj


class _Names:
    """Scene IDs renamed aside while the export's own take their names; named back after."""

    def __init__(self):
        self.moved = []  # (ID, its name)

    def free(self, collection, name, made):
        """Make ``name`` free in ``collection`` (``made``: the export's own IDs)."""
        other = collection.get(name)
        if other is not None and other not in made and other.library is None:
            # (a linked ID keeps its name: the export's then gets Blender's ".001")
            other.name = f"classic-export-{len(self.moved)}-{name}"[:60]
            self.moved.append((other, name))

    def restore(self):
        for idblock, name in reversed(self.moved):
            idblock.name = name


def _prepare(scene, view_layer, mode, linear, report, made, names):
    """The export's scene: meshes, unlit materials, lights, camera (all in ``made``)."""
    gathered = gather.gather(scene, view_layer)
    state = gathered.state
    two = state.light_model.two_side
    tmp = bpy.data.scenes.new("classic-export")
    made.append(tmp)
    for key in ("resolution_x", "resolution_y", "resolution_percentage", "pixel_aspect_x",
                "pixel_aspect_y"):
        setattr(tmp.render, key, getattr(scene.render, key))
    depsgraph = bpy.context.evaluated_depsgraph_get() if bpy.context.scene == scene else \
        scene.view_layers[0].depsgraph
    unlit = {}  # classic material name -> its export material
    points = []
    for obj in sorted(scene.objects, key=lambda o: o.name):
        if obj.type != "MESH" or not gather.renders(obj, view_layer):
            continue
        slots = [s.material for s in obj.material_slots]
        classic = [m if m is not None and m.classic_shading.use else None for m in slots]
        if not any(classic):
            report.warnings.append(f"{obj.name}: no classic material: left out")
            continue
        state_mats = [None if m is None else state.material(m.name) for m in classic]
        modes = [None if m is None else _mode_of(m, mode, report) for m in state_mats]
        evaluated = obj.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        try:
            arrays = arrays_of(mesh, obj.name, obj.matrix_world)
            colors = gltf_colors.corner_colors(obj, mesh, arrays, state, state_mats, modes,
                                               linear)
            mesh_name = obj.data.name
            names.free(bpy.data.meshes, mesh_name, made)
            out = _build_mesh(mesh_name, mesh, arrays, colors, [m is not None
                                                                     for m in classic], two)
        finally:
            evaluated.to_mesh_clear()
        made.append(out)
        if colors.clamped:
            report.warnings.append(
                f"{obj.name}: the colour sum (separate specular) is over 1 at "
                f"{colors.clamped} corners: clamped there, so inside their triangles the "
                f"glTF is darker than OpenGL by at most {colors.clamp_excess:.3g}")
        for bmat, smat in zip(slots, state_mats):
            if smat is not None and smat.name not in unlit:
                names.free(bpy.data.materials, smat.name, made)
                image = None if smat.texture is None else bmat.classic_shading.texture.image
                unlit[smat.name] = _unlit_material(smat.name, smat, image, two,
                                                   bmat.use_backface_culling)
                made.append(unlit[smat.name])
                _material_warnings(smat, state, linear, report)
                report.materials.append(smat.name)
            out.materials.append(unlit[smat.name] if smat is not None else bmat)
        name = obj.name
        names.free(bpy.data.objects, name, made)
        new = bpy.data.objects.new(name, out)
        made.append(new)
        tmp.collection.objects.link(new)
        new.matrix_world = obj.matrix_world
        report.objects.append(name)
        report.corners += len(arrays.poly.corner_vert)
        points.append(mg.transform_points(arrays.matrix_world, arrays.poly.positions))
    if not report.objects:
        raise StateError(scene.name, "objects", [], "has no mesh with a classic material "
                                                    "to export")
    points = np.concatenate(points)
    for light in state.lights:
        near, far = _light_distances(light, points) if light.positional else (0.5, 10.0)
        fit = gltf_lights.punctual(light, near, far)
        report.lights.append(fit)
        report.warnings += fit.warnings
        names.free(bpy.data.objects, light.name, made)
        names.free(bpy.data.lights, light.name, made)
        obj = _light_object(fit, light, light.name)
        made += [obj.data, obj]
        tmp.collection.objects.link(obj)
    if state.objects:
        report.warnings.append("light linking (lights that reach only some objects) has no "
                               "glTF form: baked into the colours, every light written")
    if state.light_model.ambient[:3] != (0.0, 0.0, 0.0):
        ambient = gltf_lights.show(state.light_model.ambient[:3])
        report.warnings.append(f"GL_LIGHT_MODEL_AMBIENT {ambient} "
                               "is baked into the colours; glTF lights have no ambient")
    camera = scene.camera
    if camera is not None and camera.type == "CAMERA":
        name = camera.name
        names.free(bpy.data.objects, name, made)
        cam = bpy.data.objects.new(name, camera.data)
        made.append(cam)
        tmp.collection.objects.link(cam)
        cam.matrix_world = camera.matrix_world
        tmp.camera = cam
    return tmp


def _remove(made):
    """Remove the export's IDs: its scene first (so that no depsgraph keeps its objects),
    then the objects, then their data."""
    kinds = ((bpy.types.Scene, bpy.data.scenes), (bpy.types.Object, bpy.data.objects),
             (bpy.types.Mesh, bpy.data.meshes), (bpy.types.Material, bpy.data.materials),
             (bpy.types.Light, bpy.data.lights))
    for kind, collection in kinds:
        for idblock in made:
            if isinstance(idblock, kind):
                collection.remove(idblock)


def run_exporter(scene, path, fmt):
    """Blender's glTF exporter on ``scene`` (the export's own) alone, into ``path``."""
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.export_scene.gltf(
            filepath=path, export_format=fmt, check_existing=False, use_active_scene=True,
            use_selection=False, use_visible=False, use_renderable=False, export_apply=False,
            export_yup=True, export_texcoords=True, export_normals=True,
            export_tangents=False, export_materials="EXPORT", export_vertex_color="MATERIAL",
            export_all_vertex_colors=False, export_active_vertex_color_when_no_material=False,
            export_attributes=False, export_cameras=True, export_lights=True,
            export_import_convert_lighting_mode="RAW", export_extras=True,
            export_animations=False, export_skins=False, export_morph=False,
            will_save_settings=False)


def check_path(path):
    """The export format of ``path`` (``FORMATS``), or StateError naming it."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise StateError(os.path.basename(path) or path, "extension", ext or "(none)",
                         "is not .glb or .gltf")
    return FORMATS[ext]


def export_gltf(scene, path, view_layer=None, mode=None, linear=False) -> Report:
    """Write ``scene``'s classic meshes, colours, lights and camera to ``path`` (.glb, or
    .gltf with its .bin and images beside it) through Blender's glTF exporter. ``mode``:
    "GOURAUD" or "FLAT" for every classic material, None for each its own (per-pixel ones
    lit per vertex). Raises StateError (nothing written, the scene as it was) on bad input."""
    fmt = check_path(path)
    if "gltf" not in dir(bpy.ops.export_scene):
        raise StateError("Blender", "glTF exporter", "io_scene_gltf2",
                         "is not enabled (Edit > Preferences > Add-ons > glTF 2.0 format)")
    path = os.path.abspath(path)
    report = Report(path=path)
    made, names = [], _Names()
    folder = os.path.dirname(path)
    work = tempfile.mkdtemp(prefix=".classic_shading_gltf_", dir=folder)
    try:
        with refresh_guard.suspended():
            try:
                tmp = _prepare(scene, view_layer, mode and mode.upper(), linear, report,
                               made, names)
                target = os.path.join(work, os.path.basename(path))
                run_exporter(tmp, target, fmt)
            finally:
                _remove(made)
                names.restore()
        written = sorted(os.listdir(work))
        if os.path.basename(path) not in written:
            raise StateError(os.path.basename(path), "file", os.path.basename(path),
                             "was not written by Blender's glTF exporter (see its messages)")
        for name in written:  # the file asked for last: it appears whole, after its parts
            if name != os.path.basename(path):
                os.replace(os.path.join(work, name), os.path.join(folder, name))
        os.replace(os.path.join(work, os.path.basename(path)), path)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return report
