"""Exporting and importing the OpenGL lighting state: Blender's side of it.

Export writes its files whole or not at all (written beside, then renamed): the lighting
file and, for version 2, each texture as a PNG beside it (the image's 8-bit codes exactly).
Import checks the whole file first (``lighting.gl_import.parse``, then every PNG it names)
and only then creates or updates lights, the classic settings of the materials with the
same names (texture, colour material), the scene's fog and the lights' light linking.
"""

from __future__ import annotations

import math
import os
import tempfile

import bpy

from mathutils import Vector

from ..lighting import gl_export, gl_import, gl_writers, png_codes
from ..lighting.state import StateError
from ..scene import gather as gather_mod
from .gl_apply import apply_fog, apply_links, apply_material_texturing, texture_images

MAX_PNG_BYTES = 256 * 1024 * 1024  # a 8192 x 8192 RGBA texture is 256 MiB uncompressed

FORMS = ("json", "c", "glsl")  # and gl_program_io's: the program form and the page
EXTENSIONS = {"json": ".json", "c": ".c", "glsl": ".glsl"}


def generator() -> str:
    from ..refresh.update import VERSION

    return f"classic_shading {VERSION}, Blender {bpy.app.version_string}"


def _image_files(state, stem):
    """Texture image name -> its PNG's path relative to the lighting file ("STEM.NAME.png"
    beside it), unique per image."""
    names = sorted({m.texture.image for m in state.materials if m.texture is not None})
    out, taken = {}, set()
    for name in names:
        base = gl_export.texture_file_name(name)
        path = f"{stem}.{base}" if stem else base
        i = 1
        while path.lower() in taken:
            i += 1
            root = base[:-4]
            path = f"{stem}.{root}_{i}.png" if stem else f"{root}_{i}.png"
        taken.add(path.lower())
        out[name] = path
    return out


def _texture_codes(state, images, warnings):
    """PNG path -> the (h, w, 4) uint8 codes of each texture image (bottom row first)."""
    codes = {}
    for name, path in images.items():
        image = bpy.data.images.get(name)
        if image is None:
            raise StateError("export", "texture image", name, "is not an image of this file")
        if image.is_float:
            warnings.append(f"{name}: a float image; written as 8-bit codes (round(255 x), "
                            "clipped to 0..1), as an 8-bit GL texture holds it")
        try:
            codes[path] = png_codes.codes_of(gather_mod.texels_of(image))
        except png_codes.PNGError as exc:
            raise StateError(f"texture image {name!r}", "pixels", image.filepath or name,
                             str(exc)) from None
    return codes


def export_bundle(scene, form="json", frame="world", axes="blender", keep_strongest=False,
                  view_layer=None, stem=""):
    """(text, document, textures) of the scene's lighting state, textures being PNG path
    (relative to the file, named after ``stem``) -> codes; raises StateError on bad
    values."""
    if form not in FORMS:
        raise StateError("export", "form", form, f"is not one of {', '.join(FORMS)}"
                         + (" (the program form and the page: gl_program_io)"
                            if form in ("glsl-program", "html") else ""))
    view_layer = view_layer or (bpy.context.view_layer if bpy.context.scene == scene
                                else scene.view_layers[0])
    view_layer.update()
    g = gather_mod.gather(scene, view_layer)
    images = _image_files(g.state, stem)
    warnings = list(g.warnings)
    textures = _texture_codes(g.state, images, warnings)
    doc = gl_export.document(g.state, frame, axes, generator(), g.excluded, warnings, images)
    if form == "c":
        text = gl_writers.to_c(doc, keep_strongest, textures)
    else:
        text = gl_writers.WRITERS[form](doc)
    return text, doc, textures


def export_text(scene, form="json", frame="world", axes="blender", keep_strongest=False,
                view_layer=None):
    """(text, document) of the scene's lighting state; raises StateError on bad values."""
    text, doc, _ = export_bundle(scene, form, frame, axes, keep_strongest, view_layer)
    return text, doc


def write_atomically(path, text, extra=None):
    """Write ``text`` to ``path`` whole or not at all: a temporary file beside it, renamed.
    ``extra``: {path: bytes} written the same way first (the textures), so that a lighting
    file never names a PNG that is not there; on any failure none is left half-written."""
    files = dict(extra or {})
    files[path] = text.encode("utf-8")
    for target in files:
        folder = os.path.dirname(os.path.abspath(target)) or "."
        if not os.path.isdir(folder):
            raise StateError("export", "filepath", target, "is in a folder that does not exist")
    temps = []
    try:
        for target, data in files.items():
            folder = os.path.dirname(os.path.abspath(target)) or "."
            fd, tmp = tempfile.mkstemp(prefix=".classic_shading_", suffix=".tmp", dir=folder)
            temps.append((tmp, target))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
        for tmp, target in temps:  # the lighting file last
            os.replace(tmp, target)
    except BaseException:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.remove(tmp)
        raise


def export_file(scene, path, **options):
    stem = os.path.splitext(os.path.basename(path))[0]
    text, doc, textures = export_bundle(scene, stem=stem, **options)
    folder = os.path.dirname(os.path.abspath(path))
    pngs = {os.path.join(folder, rel): png_codes.encode(codes) for rel, codes in textures.items()}
    write_atomically(path, text, pngs)
    return doc


def read_file(path):
    """The validated document of ``path`` (never more than gl_import.MAX_BYTES read)."""
    if os.path.isdir(path):
        raise StateError("file", "path", path, "is a directory, not a lighting file")
    try:
        size = os.path.getsize(path)
        if size > gl_import.MAX_BYTES:
            raise gl_import.GLFileError("file", "size", f"{size} bytes",
                                         f"is larger than the {gl_import.MAX_BYTES} bytes a "
                                         "lighting file may have")
        with open(path, "rb") as f:
            data = f.read(gl_import.MAX_BYTES + 1)
    except OSError as exc:
        raise StateError("file", "path", path, f"cannot be read: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise gl_import.GLFileError("file", "encoding", path, "is not UTF-8 text") from None
    doc = gl_import.parse(text)
    read_textures(doc, os.path.dirname(os.path.abspath(path)))
    return doc


def read_textures(doc, folder):
    """Read and check every PNG a document's materials name (relative to ``folder``):
    ``doc["_textures"]`` maps each image path to its codes, ``doc["_texture_files"]`` to
    the file. Raises GLFileError naming the material, the path and what is wrong."""
    doc["_textures"], doc["_texture_files"] = {}, {}
    for i, e in enumerate(doc["materials"]):
        t = e.get("texture")
        if t is None or t["image"] in doc["_textures"]:
            continue
        key = f"materials[{i}] ({e['name']}).texture.image"
        file = os.path.join(folder, t["image"])
        try:
            if os.path.getsize(file) > MAX_PNG_BYTES:
                raise gl_import.GLFileError("file", key, t["image"],
                                             f"is larger than {MAX_PNG_BYTES} bytes")
            with open(file, "rb") as f:
                data = f.read(MAX_PNG_BYTES + 1)
        except OSError as exc:
            raise gl_import.GLFileError("file", key, t["image"],
                                         f"cannot be read: {exc.strerror}") from None
        try:
            doc["_textures"][t["image"]] = png_codes.decode(data)
        except png_codes.PNGError as exc:
            raise gl_import.GLFileError("file", key, t["image"], str(exc)) from None
        doc["_texture_files"][t["image"]] = file


BLENDER_TYPE = {"DIRECTIONAL": "SUN", "POINT": "POINT", "SPOT": "SPOT"}


def _orient(obj, axis_world, local_axis):
    """Rotate ``obj`` so that its local ``local_axis`` (+Z or -Z) points along ``axis_world``."""
    d = Vector(axis_world).normalized()
    if local_axis == "-Z":
        d = -d
    quat = d.to_track_quat("Z", "Y")
    obj.rotation_mode = "QUATERNION"
    obj.rotation_quaternion = quat


def apply_document(scene, doc, replace_lights=False, stem=""):
    """Create or update lights and classic settings from a validated document; returns a
    list of warnings. Changes nothing when the document is invalid (parse() refused it).
    ``stem``: the lighting file's name less its extension (its textures' names)."""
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
    if "_textures" not in doc:  # a document parsed without its folder (gl_import.parse)
        textured = [e["name"] for e in doc["materials"] if e.get("texture") is not None]
        if textured:
            raise StateError(textured[0], "texture", None, "was not read: read the file with "
                             "gl_io.read_file, which reads the PNGs beside it")
        doc = dict(doc, _textures={}, _texture_files={})
    images = texture_images(doc, stem)  # before anything changes: it may refuse
    for e in doc["lights"]:
        obj = bpy.data.objects.get(e["name"])
        kind = BLENDER_TYPE[e["type"]]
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
        apply_material_texturing(mat, e, images)
    lm, cs = doc["light_model"], scene.classic_shading
    cs.ambient, cs.local_viewer, cs.two_side = lm["ambient"], lm["local_viewer"], lm["two_side"]
    cs.color_control = lm["color_control"]
    apply_fog(scene, doc)
    apply_links(scene, doc, warnings)
    return warnings


def import_file(scene, path, replace_lights=False):
    """Validate ``path`` whole, then apply it; returns the warnings."""
    from ..refresh import refresh_guard, update

    doc = read_file(path)
    stem = os.path.splitext(os.path.basename(path))[0]
    with refresh_guard.suspended():
        warnings = apply_document(scene, doc, replace_lights, stem)
    update.update_materials(scene)
    return warnings
