"""Applying a version-2 lighting document to Blender: its textures (loaded from the PNGs,
or an equal image reused), colour material, fog and light links. gl_io.apply_document calls
these after it has checked the whole file.
"""

from __future__ import annotations

import os

import bpy

from ..lighting import png_codes
from ..lighting.state import StateError
from ..scene import gather as gather_mod

LINKS_TAG = "classic_shading_links"  # on the receiver collections the importer makes


def image_name(path, stem=""):
    """The Blender image a texture PNG becomes: its file name less ".png" and less the
    lighting file's "STEM." prefix, so that exporting again names the same PNG."""
    base = os.path.basename(path.replace("\\", "/"))
    if base.lower().endswith(".png"):
        base = base[:-4]
    if stem and base.startswith(stem + ".") and len(base) > len(stem) + 1:
        base = base[len(stem) + 1:]
    return base


def _codes_of_image(image):
    return png_codes.codes_of(gather_mod.texels_of(image))


def texture_images(doc, stem):
    """Image path -> the Blender image of each texture the document's (local) materials
    use: an image of that name with the same codes is reused, else the PNG is loaded (as
    Non-Color data: its codes / 255 are the texels). On any failure the images loaded here
    are removed again and StateError names the file."""
    wanted = {}
    for e in doc["materials"]:
        mat = bpy.data.materials.get(e["name"])
        t = e.get("texture")
        if t is not None and mat is not None and mat.library is None:
            wanted[t["image"]] = e["name"]
    out, loaded = {}, []
    try:
        for path, material in wanted.items():
            codes = doc["_textures"][path]
            name = image_name(path, stem)
            image = bpy.data.images.get(name)
            if image is not None and image.size[0] * image.size[1] and \
                    tuple(image.size) == (codes.shape[1], codes.shape[0]) and \
                    (_codes_of_image(image) == codes).all():
                out[path] = image
                continue
            image = bpy.data.images.load(doc["_texture_files"][path], check_existing=False)
            loaded.append(image)
            image.name = name
            image.colorspace_settings.name = "Non-Color"
            if tuple(image.size) != (codes.shape[1], codes.shape[0]) or \
                    not (_codes_of_image(image) == codes).all():
                raise StateError(material, "texture.image", path,
                                 "reads differently in Blender than as an 8-bit PNG")
            out[path] = image
    except BaseException as exc:
        for image in loaded:
            bpy.data.images.remove(image)
        if isinstance(exc, RuntimeError):  # Blender could not load it
            raise StateError(material, "texture.image", path, f"cannot be loaded: {exc}") \
                from None
        raise
    return out


def apply_links(scene, doc, warnings):
    """The file's per-object lights as light linking: each of its lights gets a receiver
    collection of the objects it does not reach, set to EXCLUDE (none: no collection, the
    light reaches everything). A collection the importer made before is removed."""
    entries = doc.get("objects") or []
    for entry in entries:
        if bpy.data.objects.get(entry["name"]) is None:
            warnings.append(f"{entry['name']}: no object of this name in the scene; which "
                            "lights reach it is left out")
    for e in doc["lights"]:
        obj = bpy.data.objects.get(e["name"])
        links = obj.light_linking
        old = links.receiver_collection
        excluded = [bpy.data.objects[x["name"]] for x in entries
                    if e["name"] not in x["lights"] and bpy.data.objects.get(x["name"])]
        if old is not None and old.get(LINKS_TAG):
            links.receiver_collection = None
            if old.users == 0:
                bpy.data.collections.remove(old)
        elif old is not None:
            warnings.append(f"{e['name']}: its receiver collection {old.name!r} is replaced "
                            "by the file's light links")
            links.receiver_collection = None
        if not excluded:
            continue
        coll = bpy.data.collections.new(f"{e['name']} light links")
        coll[LINKS_TAG] = True
        for target in excluded:
            coll.objects.link(target)
        for link in coll.collection_objects:
            link.light_linking.link_state = "EXCLUDE"
        links.receiver_collection = coll


def apply_material_texturing(mat, e, images):
    """A material entry's texture, colour material and alpha test and blend."""
    t, cm = e.get("texture"), e.get("color_material")
    tex = mat.classic_shading.texture
    tex.use = t is not None
    if t is not None:
        tex.image = images[t["image"]]
        tex.uv_map, tex.env_mode, tex.env_color = t["uv_map"], t["env_mode"], t["env_color"]
        tex.filter, tex.wrap, tex.format = t["filter"], t["wrap"], t["format"]
    c = mat.classic_shading.color_material
    c.use = cm is not None
    if cm is not None:
        c.attribute, c.mode = cm["attribute"], cm["mode"]
    test, alpha = e.get("alpha_test"), mat.classic_shading.alpha
    alpha.test, alpha.blend = test is not None, e.get("blend") is not None
    if test is not None:  # a reference outside [0, 1] is clamped, as glAlphaFunc does
        alpha.func, alpha.ref = test["func"], min(max(test["ref"], 0.0), 1.0)


def apply_fog(scene, doc):
    fog, f = doc.get("fog"), scene.classic_shading.fog
    f.use = fog is not None
    if fog is not None:
        f.mode, f.density, f.start, f.end = fog["mode"], fog["density"], fog["start"], fog["end"]
        f.color, f.distance = fog["color"], fog["distance"]
