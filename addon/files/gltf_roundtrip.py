"""A glTF of the export, read back by Blender's own glTF importer, made classic again by the
conversion (Convert Scene to Classic): what the importer makes of it is recognised here.

- A KHR_materials_unlit material (the importer's Emission behind the Light Path trick, of a
  colour attribute, times a texture, with alpha through a Mix with Transparent) is the
  classic material that draws the same: colour material EMISSION from that colour attribute,
  no ambient, diffuse or specular, the texture as MODULATE (REPLACE where the texture alone
  gives the colour), the alpha's MASK as the alpha test GEQUAL and BLEND as blending.
- A light the export wrote carries its OpenGL values as extras (the importer's custom
  property ``classic_shading_gl_light``): they come back exactly, the spot's cutoff as the
  spot size (the glTF's cone angles are only its fit).
"""

from __future__ import annotations

import math

from ..lighting.state import StateError
from ..scene.principled_extras import user_nodes

LIGHT_EXTRAS = "classic_shading_gl_light"


def _from(socket):
    """The node feeding ``socket`` (through reroutes), or None."""
    while socket is not None and socket.is_linked:
        link = socket.links[0]
        node = link.from_node
        if node.bl_idname != "NodeReroute":
            return node, link.from_socket
        socket = node.inputs[0]
    return None, None


def _mix_shader_inputs(node):
    shaders = [s for s in node.inputs if s.type == "SHADER"]
    return node.inputs[0], shaders[0], shaders[1]


def _unlit_chain(mat):
    """(emission node, alpha socket or None) of an importer-style unlit tree, else None."""
    outputs = [n for n in user_nodes(mat.node_tree, "ShaderNodeOutputMaterial")
               if n.is_active_output] or user_nodes(mat.node_tree, "ShaderNodeOutputMaterial")
    if len(outputs) != 1:
        return None
    node, _ = _from(outputs[0].inputs.get("Surface"))
    alpha = None
    if node is not None and node.bl_idname == "ShaderNodeMixShader":
        fac, first, second = _mix_shader_inputs(node)
        a, _ = _from(first)
        b, b_socket = _from(fac)
        if a is not None and a.bl_idname == "ShaderNodeBsdfTransparent" and \
                not (b is not None and b.bl_idname == "ShaderNodeLightPath"):
            alpha = fac  # a Mix with Transparent: the alpha
            node, _ = _from(second)
    if node is None or node.bl_idname != "ShaderNodeMixShader":
        return None
    fac, _, second = _mix_shader_inputs(node)
    path, path_socket = _from(fac)
    if path is None or path.bl_idname != "ShaderNodeLightPath" or \
            path_socket.identifier != "Is Camera Ray":
        return None
    emission, _ = _from(second)
    if emission is None or emission.bl_idname != "ShaderNodeEmission":
        return None
    return emission, alpha


def _color_sources(socket):
    """(colour attribute name or None, image texture node or None, constant RGBA) of the
    Emission's Color: a Color Attribute or Attribute node, an Image Texture, their Multiply,
    or a value; (False, None, None) for anything else."""
    node, out = _from(socket)
    if node is None:
        return None, None, tuple(socket.default_value)
    if node.bl_idname == "ShaderNodeVertexColor":  # 4.2's importer ("": the active one)
        return node.layer_name or None, None, (1.0, 1.0, 1.0, 1.0)
    if node.bl_idname == "ShaderNodeAttribute" and node.attribute_type == "GEOMETRY" and \
            out.name == "Color":  # 5.x's
        return node.attribute_name, None, (1.0, 1.0, 1.0, 1.0)
    if node.bl_idname == "ShaderNodeTexImage" and out.name == "Color":
        return None, node, (1.0, 1.0, 1.0, 1.0)
    if node.bl_idname == "ShaderNodeMix" and node.data_type == "RGBA" and \
            node.blend_type == "MULTIPLY":
        found = [_color_sources(s) for s in (node.inputs[6], node.inputs[7])]
        attribute = next((f[0] for f in found if f[0] is not None), None)
        texture = next((f[1] for f in found if f[1] is not None), None)
        if attribute is not None or texture is not None:
            return attribute, texture, (1.0, 1.0, 1.0, 1.0)
    return False, None, None  # something else: not the export's layout


def _alpha_settings(alpha):
    """The classic alpha of the unlit tree's alpha socket: off, blend, or the importer's
    clip 1 - (alpha < cutoff) as the test GEQUAL cutoff."""
    off = {"test": False, "blend": False}
    if alpha is None:
        return off, 1.0
    node, _ = _from(alpha)
    if node is None:
        return (off if alpha.default_value >= 1.0 else dict(off, blend=True)), \
            float(alpha.default_value)
    if node.bl_idname == "ShaderNodeMath" and node.operation == "SUBTRACT":
        less, _ = _from(node.inputs[1])
        if less is not None and less.bl_idname == "ShaderNodeMath" and \
                less.operation == "LESS_THAN":
            return {"test": True, "func": "GEQUAL", "ref": float(less.inputs[1].default_value),
                    "blend": False}, 1.0
    return dict(off, blend=True), 1.0


def unlit_values(mat, warnings=None):
    """(classic values, source) of an importer-style unlit ``mat``, else None."""
    if mat.node_tree is None:
        return None
    chain = _unlit_chain(mat)
    if chain is None:
        return None
    emission, alpha = chain
    attribute, texture, constant = _color_sources(emission.inputs["Color"])
    if attribute is False:
        return None
    if attribute is None and _from(emission.inputs["Color"])[0] is not None and \
            _from(emission.inputs["Color"])[0].bl_idname == "ShaderNodeVertexColor":
        attribute = _active_color(mat)
    strength = float(emission.inputs["Strength"].default_value)
    alpha_settings, alpha_value = _alpha_settings(alpha)
    black = (0.0, 0.0, 0.0, alpha_value)
    values = {"emission": tuple(c * strength for c in constant[:3]) + (1.0,),
              "ambient": (0.0, 0.0, 0.0, 1.0), "diffuse": black,
              "specular": (0.0, 0.0, 0.0, 1.0), "shininess": 0.0, "alpha": alpha_settings,
              "color_material": {"use": False}}
    if attribute is not None:
        values["color_material"] = {"use": True, "attribute": attribute, "mode": "EMISSION"}
        if strength != 1.0 and warnings is not None:
            warnings.append(f"{mat.name}: unlit Emission strength {strength:g} left out "
                            "(colour material takes the colour attribute as it is)")
    if texture is not None:
        values["texture"] = {
            "use": True, "image": texture.image, "uv_map": _uv_map(texture),
            "env_mode": "MODULATE" if attribute is not None else "REPLACE",
            "format": "RGBA" if alpha_settings != {"test": False, "blend": False} else "RGB",
            "filter": "NEAREST" if texture.interpolation == "Closest" else "LINEAR",
            "wrap": "REPEAT" if texture.extension == "REPEAT" else "CLAMP_TO_EDGE"}
    else:
        values["texture"] = {"use": False}
    if warnings is not None:
        warnings.append(f"{mat.name}: an unlit (glTF KHR_materials_unlit) material: its "
                        "colour as classic emission"
                        + (f" from the colour attribute {attribute!r}" if attribute else "")
                        + (f", times the image {texture.image.name!r}" if texture else ""))
    return values, emission.name


def _active_color(mat):
    """The active colour attribute of the meshes drawn with ``mat`` (what a Color Attribute
    node without a name reads); the importer's name for COLOR_0, "Color", where they differ."""
    import bpy

    names = {m.color_attributes.active_color_name for m in bpy.data.meshes
             if mat.name in m.materials and m.color_attributes.active_color_name}
    return names.pop() if len(names) == 1 else "Color"


def _uv_map(texture):
    node, _ = _from(texture.inputs.get("Vector"))
    return node.uv_map if node is not None and node.bl_idname == "ShaderNodeUVMap" else ""


def _numbers(owner, key, value, size):
    try:
        items = [float(x) for x in value]
    except (TypeError, ValueError):
        raise StateError(owner, f"{LIGHT_EXTRAS}.{key}", value, "is not a list of numbers") \
            from None
    if len(items) != size or not all(math.isfinite(x) for x in items):
        raise StateError(owner, f"{LIGHT_EXTRAS}.{key}", value,
                         f"is not {size} finite numbers")
    return items


def light_values(data):
    """(classic values, spot size or None) from the OpenGL values the export wrote as
    ``data``'s extras; None where it has none. Bad extras: StateError naming the light."""
    extras = data.get(LIGHT_EXTRAS)
    if extras is None:
        return None
    try:
        extras = extras.to_dict()
    except AttributeError:
        pass
    if not isinstance(extras, dict):
        raise StateError(data.name, LIGHT_EXTRAS, extras, "is not a dictionary")
    get = extras.get
    ambient = _numbers(data.name, "ambient", get("ambient"), 4)
    diffuse = _numbers(data.name, "diffuse", get("diffuse"), 4)
    specular = _numbers(data.name, "specular", get("specular"), 4)
    k = _numbers(data.name, "attenuation", get("attenuation"), 3)
    cutoff, exponent = _numbers(data.name, "spot", [get("spot_cutoff"),
                                                    get("spot_exponent")], 2)
    if min(k) < 0 or exponent < 0 or not (0 <= cutoff <= 90 or cutoff == 180):
        raise StateError(data.name, LIGHT_EXTRAS, extras, "holds values OpenGL refuses "
                         "(negative attenuation or exponent, cutoff outside 0..90 and not 180)")
    values = {"ambient": tuple(ambient), "diffuse": tuple(diffuse),
              "specular": tuple(specular), "constant_attenuation": k[0],
              "linear_attenuation": k[1], "quadratic_attenuation": k[2]}
    spot_size = None
    if data.type == "SPOT":
        values["spot_exponent"] = exponent
        spot_size = math.radians(2.0 * min(cutoff, 90.0))
    return values, spot_size
