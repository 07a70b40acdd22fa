"""The material tree's inputs for what a draw call sets besides the lights: the texture's
texel, the colour-material colour, the fog coordinate and the per-object light switches; and
the fragment's coverage (version 3's alpha test and blending), with the material settings
EEVEE needs for it.

``material_builder`` calls these where those values enter the equation; the equation itself
(``equation.finish``, ``equation.shade``) does the arithmetic, as in every backend.

Texels: OpenGL samples an 8-bit texture's codes / 255. Blender decodes a byte image from its
colour space (sRGB by default), and not in the same order: Cycles filters the codes and then
decodes (measured: 0.214 = decode(0.5) midway between codes 51 and 204), EEVEE decodes each
texel and then filters (0.318, the mean of the decoded codes); Cycles also premultiplies a
straight alpha. An inverse transform after sampling would undo Cycles' but not EEVEE's. So
the tree samples a twin of the user's image, made once by the extension and named after it:
the same pixels (a copy of the datablock, the same file), read as Non-Color with
channel-packed alpha -- exactly the codes / 255 in both (tests/renders/test_cycles_fragment.py). The
user's image is never changed; a twin of an image painted in Blender is refreshed when the
tree is rebuilt.
"""

from __future__ import annotations

import re

from ...node_groups.node_backend import NodeValue, socket_by_name
from ..lighting.equation import (
    Fragment,
    Surface,
    alpha_from_vertex,
    fog_coordinate,
    light_reach,
    material_coverage,
    scene_fog,
)

# FACE_COLOR: flat's colour by the flat rule; the alphas: the vertex colour's, stored by the
# modifier or bake
from ..scene.attributes import FACE_ALPHA, FACE_COLOR, GOURAUD_ALPHA

TWIN_OF = "classic_shading_codes_of"  # the twin image's ID property: the user's image's name
CODES_SPACE = "Non-Color"
UNLIT_PREFIX = "classic_shading_unlit_"  # object property: 1 where a light does not reach


def codes_image(image):
    """``image`` as OpenGL samples it (codes / 255): itself when Blender already reads it so
    (Non-Color, channel-packed alpha, or a float image), else the extension's twin."""
    import bpy

    if image.is_float or (image.colorspace_settings.name == CODES_SPACE
                          and image.alpha_mode in ("CHANNEL_PACKED", "NONE")):
        return image
    for twin in bpy.data.images:
        if twin.get(TWIN_OF) == image.name and twin.filepath == image.filepath \
                and tuple(twin.size) == tuple(image.size) and twin.library is None:
            if not (image.source == "FILE" and not image.is_dirty):
                _refresh_pixels(image, twin)  # painted or made in Blender: copy again
            break
    else:
        twin = _copy_pixels(image)
        twin.name = f"{image.name} (Classic: GL codes)"
        twin[TWIN_OF] = image.name
    if twin.colorspace_settings.name != CODES_SPACE:
        twin.colorspace_settings.name = CODES_SPACE
    if twin.alpha_mode != "CHANNEL_PACKED":
        twin.alpha_mode = "CHANNEL_PACKED"
    return twin


def _rgba_of(image):
    import numpy as np

    w, h = image.size
    px = np.empty(w * h * image.channels, np.float32)
    image.pixels.foreach_get(px)
    rgba = np.ones((w * h, 4), np.float32)
    rgba[:, :min(image.channels, 4)] = px.reshape(-1, image.channels)[:, :4]
    if image.channels < 3:
        rgba[:, 1] = rgba[:, 2] = rgba[:, 0]
    return rgba


def _refresh_pixels(image, twin):
    """The twin's pixels made the image's again where they differ (then packed)."""
    import numpy as np

    rgba = _rgba_of(image)
    have = np.empty(rgba.size, np.float32)
    twin.pixels.foreach_get(have)
    if not np.array_equal(have, rgba.ravel()):
        twin.pixels.foreach_set(rgba.ravel())
        twin.pack()


def _copy_pixels(image):
    """A new datablock with ``image``'s pixels: a copy reading the same file (or packed
    data); an image made in Blender and not saved (a copy would regenerate it blank) gets
    its pixels copied into a packed twin, so that a saved file keeps them."""
    import bpy

    if image.source == "FILE" and not image.is_dirty:
        return image.copy()
    w, h = image.size
    twin = bpy.data.images.new(image.name, w, h, alpha=True, float_buffer=False)
    rgba = _rgba_of(image)
    twin.colorspace_settings.name = CODES_SPACE
    twin.pixels.foreach_set(rgba.ravel())
    twin.pack()
    return twin


def texel(B, mat, texture):
    """(C_t, A_t): an Image Texture node on the twin of the material's image, at its UV map,
    Closest or Linear, Repeat or Extend (clamp to edge); a float image's texels clamped to
    [0, 1] as an 8-bit GL texture holds them."""
    image = mat.classic_shading.texture.image
    node = B.node("ShaderNodeTexImage", label=f"texture {image.name}",
                  interpolation="Closest" if texture.filter == "NEAREST" else "Linear",
                  extension="REPEAT" if texture.wrap == "REPEAT" else "EXTEND")
    node.image = codes_image(image)
    B.place(node, 1)
    if texture.uv_map:
        uv = B.node("ShaderNodeUVMap", label=f"UV {texture.uv_map}", uv_map=texture.uv_map)
        B.place(uv)
        B.tree.links.new(socket_by_name(uv.outputs, "UV"), socket_by_name(node.inputs, "Vector"))
    color = NodeValue(socket_by_name(node.outputs, "Color"), "V")
    alpha = NodeValue(socket_by_name(node.outputs, "Alpha"), "S") \
        if texture.format == "RGBA" else 1.0
    if image.is_float:
        color = B.clamp01(color)
        alpha = alpha if alpha == 1.0 else B.clamp01(alpha)
    return color, alpha


def vertex_color(B, attribute):
    """The colour attribute, interpolated by the renderer (per-pixel colour material)."""
    node = B.node("ShaderNodeAttribute", label=f"vertex colour {attribute}",
                  attribute_type="GEOMETRY", attribute_name=attribute)
    B.place(node)
    return NodeValue(socket_by_name(node.outputs, "Color"), "V")


def face_color(B):
    """Flat colour material: the polygon's colour by its flat rule (a face attribute the
    modifier or the bake stores beside the lighting point)."""
    return vertex_color(B, FACE_COLOR)


def fragment(B, state, material, mat):
    """The per-fragment inputs of ``equation.finish`` for ``mat``: its texel (texture on)
    and the fog coordinate at the shaded point (fog on and reaching the scene)."""
    texture = material.texture
    fog = scene_fog(state)
    distance = None
    if fog is not None:
        geo = B.node("ShaderNodeNewGeometry", label="Geometry (fog)")
        B.place(geo)
        P = NodeValue(socket_by_name(geo.outputs, "Position"), "V")
        distance = fog_coordinate(B, P, fog.distance)
    return Fragment(texel=None if texture is None else texel(B, mat, texture),
                    distance=distance)


def _factor(node):
    """An Attribute node's scalar output ("Fac", renamed "Factor" in 5.x)."""
    names = [s.name for s in node.outputs]
    return NodeValue(socket_by_name(node.outputs, "Fac" if "Fac" in names else "Factor"), "S")


def vertex_alpha(B, material):
    """The vertex colour's alpha where it is the lit alpha (colour material of the diffuse
    colour): the colour attribute's, interpolated (per-pixel), or the one the modifier or
    the bake stores (Gouraud: per vertex, clamped; flat: the face's)."""
    if material.mode == "PIXEL":
        node = B.node("ShaderNodeAttribute", label="vertex alpha",
                      attribute_type="GEOMETRY", attribute_name=material.color_material.attribute)
        B.place(node)
        return NodeValue(socket_by_name(node.outputs, "Alpha"), "S")
    name = GOURAUD_ALPHA if material.mode == "GOURAUD" else FACE_ALPHA
    node = B.node("ShaderNodeAttribute", label="vertex alpha", attribute_type="GEOMETRY",
                  attribute_name=name)
    B.place(node)
    return _factor(node)


def coverage(B, material, fragment):
    """How much of the fragment is drawn over what is behind it (``equation.coverage``):
    1.0, no node at all, for a material that uses no alpha."""
    alpha = vertex_alpha(B, material) if material.translucent and \
        alpha_from_vertex(material) else None
    return material_coverage(B, material, Surface(P=None, n=None, v=None, alpha=alpha),
                             fragment)


def set_render_method(mat, material):
    """EEVEE's settings for the material's alpha: the Blended render method for blending
    (sorted per object, a true blend), else Dithered (exact for an alpha test's 0 and 1, and
    the default); transparent shadows where the alpha decides what is drawn, so that a
    cut-out casts its cut shadow on what Blender lights. Cycles needs neither."""
    method = "BLENDED" if material.blend is not None else "DITHERED"
    if getattr(mat, "surface_render_method", method) != method:
        mat.surface_render_method = method
    if material.translucent and not getattr(mat, "use_transparent_shadow", True):
        mat.use_transparent_shadow = True


def unlit_property(light_name: str) -> str:
    """The object property that switches ``light_name`` off for that object."""
    return UNLIT_PREFIX + re.sub(r"[^0-9A-Za-z_]", "_", light_name)


def light_switches(B, state, mat_name, object_names):
    """(lights, switches) for a tree shared by ``object_names``: the lights that reach any
    of them (``equation.light_reach``), and for each light that does not reach them all an
    Attribute node (Object) of 1 - the object's ``unlit_property`` (absent: 0, so a new
    object gets every light, as OpenGL's lights are on until disabled)."""
    lights, switched = light_reach(state, object_names)
    switches = {}
    for name in switched:
        node = B.node("ShaderNodeAttribute", label=f"{name} reaches this object",
                      attribute_type="OBJECT", attribute_name=unlit_property(name))
        B.place(node)
        switches[name] = B.sub(1.0, _factor(node))
    return lights, (switches or None)


def users(mat):
    """Names of the objects drawn with ``mat`` (light linking may light them differently)."""
    import bpy

    return sorted(o.name for o in bpy.data.objects
                  if any(s.material == mat for s in getattr(o, "material_slots", ())))


def set_unlit_properties(state, objects):
    """Write each object's switches: 1.0 for every light that does not reach it; the
    properties of lights that reach it (or no longer exist) are removed."""
    names = {light.name for light in state.lights}
    for obj in objects:
        reach = {light.name for light in state.lights_reaching(obj.name)}
        for light in names - reach:
            key = unlit_property(light)
            if obj.get(key) != 1.0:
                obj[key] = 1.0
        for key in [k for k in obj.keys() if k.startswith(UNLIT_PREFIX)]:
            if not any(unlit_property(n) == key for n in names - reach):
                del obj[key]


def corner_colors(obj, mats) -> bool:
    """Whether a Gouraud material of ``obj`` takes its colour material from a corner
    attribute: its colours then differ per corner, and so must the lit colours."""
    mesh = obj.data
    for mat in mats:
        if mat is None or not mat.classic_shading.use or mat.classic_shading.mode != "GOURAUD":
            continue
        cm = mat.classic_shading.color_material
        attr = mesh.attributes.get(cm.attribute) if cm.use else None
        if attr is not None and attr.domain == "CORNER":
            return True
    return False


def check_vertex_colors(objects, state):
    """Refuse a colour-material attribute holding NaN or an infinity (it would reach the
    lighting of every backend): a StateError naming the object, the attribute and how many
    values, before anything is changed."""
    import numpy as np

    from ..lighting.state import StateError

    wanted = {m.name: m.color_material.attribute for m in state.materials
              if m.color_material is not None}
    if not wanted:
        return
    for obj in objects:
        if obj.type != "MESH":
            continue
        names = {wanted[s.material.name] for s in obj.material_slots
                 if s.material is not None and s.material.name in wanted}
        for name in sorted(names):
            attr = obj.data.attributes.get(name)
            if attr is None or attr.data_type != "FLOAT_COLOR":
                continue  # missing: gather names it; byte colours are always finite
            values = np.empty(len(attr.data) * 4, np.float32)
            attr.data.foreach_get("color", values)
            bad = ~np.isfinite(values)
            if bad.any():
                first = float(values[np.argmax(bad)])
                raise StateError(obj.name, f"colour attribute {name!r}", first,
                                 f"is not finite ({int(bad.sum())} values of "
                                 f"{len(values)} are NaN or infinite)")
