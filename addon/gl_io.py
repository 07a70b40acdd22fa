"""Exporting and importing the OpenGL lighting state: Blender's side of it.

Export writes a file whole or not at all (written beside, then renamed). Import checks the
whole file first (``lighting.gl_import.parse``) and only then creates or updates lights and
the classic settings of the materials with the same names.
"""

from __future__ import annotations

import math
import os
import tempfile

import bpy
from mathutils import Vector

from . import gather as gather_mod
from .lighting import gl_export, gl_import, gl_writers
from .lighting.state import StateError

FORMS = ("json", "c", "glsl")
EXTENSIONS = {"json": ".json", "c": ".c", "glsl": ".glsl"}


def generator() -> str:
    from .update import VERSION

    return f"classic_shading {VERSION}, Blender {bpy.app.version_string}"


def export_text(scene, form="json", frame="world", axes="blender", keep_strongest=False,
                view_layer=None):
    """(text, document) of the scene's lighting state; raises StateError on bad values."""
    if form not in FORMS:
        raise StateError("export", "form", form, f"is not one of {', '.join(FORMS)}")
    view_layer = view_layer or (bpy.context.view_layer if bpy.context.scene == scene
                                else scene.view_layers[0])
    view_layer.update()
    g = gather_mod.gather(scene, view_layer)
    doc = gl_export.document(g.state, frame, axes, generator(), g.excluded, g.warnings)
    if form == "c":
        text = gl_writers.to_c(doc, keep_strongest)
    else:
        text = gl_writers.WRITERS[form](doc)
    return text, doc


def write_atomically(path, text):
    """Write ``text`` to ``path`` whole or not at all: a temporary file beside it, renamed."""
    folder = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(folder):
        raise StateError("export", "filepath", path, "is in a folder that does not exist")
    fd, tmp = tempfile.mkstemp(prefix=".classic_shading_", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def export_file(scene, path, **options):
    text, doc = export_text(scene, **options)
    write_atomically(path, text)
    return doc


def read_file(path):
    """The validated document of ``path`` (never more than gl_import.MAX_BYTES read)."""
    try:
        size = os.path.getsize(path)
    except OSError as exc:
        raise StateError("file", "path", path, f"cannot be read: {exc.strerror}") from None
    if size > gl_import.MAX_BYTES:
        raise gl_import.ImportError_("file", "size", f"{size} bytes",
                                     f"is larger than the {gl_import.MAX_BYTES} bytes a "
                                     "lighting file may have")
    with open(path, "rb") as f:
        data = f.read(gl_import.MAX_BYTES + 1)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise gl_import.ImportError_("file", "encoding", path, "is not UTF-8 text") from None
    return gl_import.parse(text)


LIGHT_TYPES = {"DIRECTIONAL": "SUN", "POINT": "POINT", "SPOT": "SPOT"}


def _orient(obj, axis_world, local_axis):
    """Rotate ``obj`` so that its local ``local_axis`` (+Z or -Z) points along ``axis_world``."""
    d = Vector(axis_world).normalized()
    if local_axis == "-Z":
        d = -d
    quat = d.to_track_quat("Z", "Y")
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = quat


def apply_document(scene, doc, replace_lights=False):
    """Create or update lights and classic settings from a validated document; returns a
    list of warnings. Changes nothing when the document is invalid (parse() refused it)."""
    warnings = []
    geometry = {g["name"]: g for g in gl_import.to_world(doc)}
    if replace_lights:
        for obj in [o for o in scene.objects if o.type == "LIGHT"]:
            if obj.name not in geometry:
                bpy.data.objects.remove(obj)
    for e in doc["lights"]:
        obj = bpy.data.objects.get(e["name"])
        if obj is not None and (obj.type != "LIGHT" or obj.library is not None):
            raise StateError(e["name"], "object", obj.type,
                             "exists and is not a local light: rename it or the file's light")
    for e in doc["lights"]:
        obj = bpy.data.objects.get(e["name"])
        kind = LIGHT_TYPES[e["type"]]
        if obj is None:
            data = bpy.data.lights.new(e["name"], kind)
            obj = bpy.data.objects.new(e["name"], data)
            scene.collection.objects.link(obj)
        elif obj.data.type != kind:
            obj.data.type = kind
        if scene not in obj.users_scene:
            scene.collection.objects.link(obj)
        g = geometry[e["name"]]
        obj.parent = None
        obj.scale = (1.0, 1.0, 1.0)
        if e["type"] == "DIRECTIONAL":  # only its direction matters; it stays where it is
            _orient(obj, g["towards"], "+Z")
        else:
            obj.location = Vector(g["location"])
            if e["type"] == "SPOT":
                _orient(obj, g["spot_direction"], "-Z")
        cs = obj.data.classic_shading
        cs.use = True
        cs.ambient, cs.diffuse, cs.specular = e["ambient"], e["diffuse"], e["specular"]
        cs.constant_attenuation = e["constant_attenuation"]
        cs.linear_attenuation = e["linear_attenuation"]
        cs.quadratic_attenuation = e["quadratic_attenuation"]
        if e["type"] == "SPOT":
            size = math.radians(2.0 * e["spot_cutoff"])
            if size < math.radians(1.0):
                warnings.append(f"{e['name']}: cutoff {e['spot_cutoff']:g} is below Blender's "
                                "smallest spot (0.5 degrees); set to 0.5")
            obj.data.spot_size = max(size, math.radians(1.0))
            cs.spot_exponent = e["spot_exponent"]
        if e["fixed_to"] == "camera" and scene.camera is not None:
            # a headlight: parented to the camera, its world transform as the file says
            obj.parent = scene.camera
            obj.matrix_parent_inverse = scene.camera.matrix_world.inverted()
    for e in doc["materials"]:
        mat = bpy.data.materials.get(e["name"])
        if mat is None:
            warnings.append(f"{e['name']}: no material of this name in the file; left out")
            continue
        if mat.library is not None:
            warnings.append(f"{e['name']}: the material is linked (read-only); left out")
            continue
        cs = mat.classic_shading
        cs.use = True
        for k in ("ambient", "diffuse", "specular", "emission"):
            setattr(cs, k, e[k])
        cs.shininess, cs.specular_model, cs.mode = \
            e["shininess"], e["specular_model"], e["mode"].upper()  # "flat" -> FLAT
        if e.get("_mode_from_shade_model") and e["mode"] == "flat":
            cs.flat_rule = "PROVOKING"  # a GL program's FLAT: the provoking vertex
    lm, cs = doc["light_model"], scene.classic_shading
    cs.ambient, cs.local_viewer, cs.two_side = lm["ambient"], lm["local_viewer"], lm["two_side"]
    cs.color_control = lm["color_control"]
    return warnings


def import_file(scene, path, replace_lights=False):
    """Validate ``path`` whole, then apply it; returns the warnings."""
    from . import live, update

    doc = read_file(path)
    with live.suspended():
        warnings = apply_document(scene, doc, replace_lights)
    update.update_materials(scene)
    return warnings
