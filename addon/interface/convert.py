"""Classic settings from Blender's own materials, lights and world: reading them and writing
the results, with the conversion operators. The formulas themselves (what each classic
value is made of) are pure and live in ``addon/lighting/conversion.py``.
"""

from __future__ import annotations

import math

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ..files import gltf_roundtrip
from ..lighting.conversion import (
    MAPS,
    READ_AS_VALUES,
    diffuse_to_classic,
    light_to_classic,
    principled_to_classic,
    rgb3,
    transmission_note,
)
from ..refresh import live, refresh_guard
from ..scene.base_color import describe, product, render_attribute
from ..scene.principled_extras import left_out, principled_alpha, source_of, user_nodes
from .op_scope import run_reported

# --- reading Blender ---------------------------------------------------------------------

def _uses_nodes(idblock):
    if bpy.app.version >= (5, 0, 0):
        return idblock.node_tree is not None
    return bool(idblock.use_nodes) and idblock.node_tree is not None




def surface_shader(mat):
    """The user's shader feeding the material's (non-classic) output, else the only
    Principled or Diffuse BSDF of the tree; None when there is none."""
    if not _uses_nodes(mat):
        return None
    tree = mat.node_tree
    outputs = sorted(user_nodes(tree, "ShaderNodeOutputMaterial"),
                     key=lambda n: (not n.is_active_output, n.target not in ("ALL", "CYCLES"),
                                    n.name))
    for out in outputs:
        surface = out.inputs.get("Surface")
        if surface is not None and surface.is_linked:
            node = surface.links[0].from_node
            if node.bl_idname in ("ShaderNodeBsdfPrincipled", "ShaderNodeBsdfDiffuse"):
                return node
    for idname in ("ShaderNodeBsdfPrincipled", "ShaderNodeBsdfDiffuse"):
        found = user_nodes(tree, idname)
        if len(found) == 1:
            return found[0]
    return None


def texture_settings(node, uv_map, fmt="RGB"):
    """The classic texture of an Image Texture node on Base Color: OpenGL's MODULATE of the
    image's RGB (Base Color takes no alpha), or its RGBA where the Principled's Alpha is the
    same image's alpha (``principled_alpha``); the node's filter and wrap."""
    return {"use": True, "image": node.image, "uv_map": uv_map, "env_mode": "MODULATE",
            "format": fmt, "filter": "NEAREST" if node.interpolation == "Closest" else "LINEAR",
            "wrap": "REPEAT" if node.extension == "REPEAT" else "CLAMP_TO_EDGE"}


def _value(socket):
    value = socket.default_value
    try:
        return tuple(value)
    except TypeError:
        return float(value)


def _input(node, name, mat, warnings, default=None):
    socket = node.inputs.get(name)
    if socket is None:
        return default
    value = _value(socket)
    if socket.is_linked and name == "Emission Color":
        # an emission texture: its socket's own value is no colour of it (white, in a glTF)
        if warnings is not None:
            warnings.append(f"{mat.name}: {node.name}'s Emission Color is linked "
                            f"({source_of(socket)}: an emission texture; OpenGL 2.1's "
                            "GL_EMISSION is one colour per material): left out (black)")
        return (0.0, 0.0, 0.0, 1.0)
    if socket.is_linked and warnings is not None:
        note = f"{MAPS.get(name, 'a node network')} (OpenGL 2.1 has one value per material)"
        if name == "Transmission Weight" and value > 0.0:
            note += "; " + transmission_note(value)
        warnings.append(f"{mat.name}: {node.name}'s {name} is linked; its own value is used "
                        f"({source_of(socket)}: {note})")
    elif name == "Transmission Weight" and value > 0.0 and warnings is not None:
        warnings.append(f"{mat.name}: {node.name}'s {transmission_note(value)}")
    return value


def _factor_words(factor):
    return "white" if factor == (1.0, 1.0, 1.0) else \
        "(" + ", ".join(f"{x:g}" for x in factor) + ")"


def _texture(mat, node, base, values, rgba, warnings):
    """The classic texture of the Base Color's image, with what MODULATE cannot say named."""
    image_node, uv_map = base.image
    texture = texture_settings(image_node, uv_map, "RGBA" if rgba else "RGB")
    if warnings is None:
        return texture
    warnings.append(
        f"{mat.name}: {node.name}'s Base Color is {describe(base)} ({image_node.name}): the "
        f"image kept as the classic texture, MODULATE, UV map {uv_map or '(active render)'}, "
        f"{texture['filter']}, {texture['wrap']}; diffuse and ambient are "
        f"{_factor_words(base.factor)} times the conversion's factors"
        + _textured_specular(values))
    if image_node.extension in ("CLIP", "MIRROR"):
        warnings.append(f"{mat.name}: {image_node.name}'s extension {image_node.extension} "
                        "has no OpenGL 2.1 wrap here; CLAMP_TO_EDGE is used")
    return texture


def _textured_specular(values):
    """What MODULATE does to the specular that the Principled does not: OpenGL textures the
    primary colour, which holds the specular under GL_SINGLE_COLOR and not under
    GL_SEPARATE_SPECULAR_COLOR; the Principled tints only a metal's share by the image."""
    if max(values["specular"][:3]) <= 0.0:
        return ""
    return ("; the specular is textured too under GL_SINGLE_COLOR (the Principled tints "
            "only a metal's by the image), none of it under GL_SEPARATE_SPECULAR_COLOR")


def _vertex_color(mat, node, base, warnings):
    """The colour attribute a Base Color multiplied by one (glTF's COLOR_0) names, as colour
    material can name it; None where there is none, or (said) where it cannot be named."""
    if base is None or base.attribute is None:
        return None
    name, problem = render_attribute(mat, base.attribute[1])
    if problem is not None and warnings is not None:
        warnings.append(f"{mat.name}: {node.name}'s Base Color is {describe(base)}: its "
                        f"{base.attribute[0].name} {problem}; left out (no colour material, "
                        "the rest of the product used)")
    return name


def _color_material(mat, node, base, vertex, values, metallic, warnings):
    """glColorMaterial for a Base Color multiplied by the colour attribute ``vertex``, or
    None where the colour has no weight: the Principled shades the colour times the weights
    the conversion computed from the other factors (k_d, k_a = ambient factor x k_d, and for
    a metal k_s), where colour material puts glColor itself in the material's colour(s).
    AMBIENT_AND_DIFFUSE (a world lights the colour too), DIFFUSE where k_a is 0, SPECULAR for
    a metal (metallic 1: no diffuse, k_s = the base colour); the weights that are not 1, and
    a part metal's share of the specular, are named: OpenGL 2.1 has no factor on glColor."""
    k_d, k_a, k_s = (tuple(values[k][:3]) for k in ("diffuse", "ambient", "specular"))
    if metallic >= 1.0:
        mode, weights = "SPECULAR", [("the specular weight", k_s)]
    elif max(k_d) > 0.0:
        mode = "DIFFUSE" if max(k_a) == 0.0 else "AMBIENT_AND_DIFFUSE"
        weights = [("the diffuse weight", k_d)] + \
            ([("the ambient weight", k_a)] if mode == "AMBIENT_AND_DIFFUSE" else [])
    else:
        mode, weights = None, []
    lost = [f"{what} {_factor_words(w)} on it" for what, w in weights if w != (1.0, 1.0, 1.0)]
    if 0.0 < metallic < 1.0:
        lost.append(f"its share of the specular (metallic {metallic:g} x the colour; "
                    f"GL_SPECULAR keeps {metallic:g} x {_factor_words(base.factor)})")
    if warnings is not None and (mode or lost):
        kept = f"the colour attribute {vertex!r} kept as colour material {mode} " \
            "(glColorMaterial)" if mode else "no colour material (the colour has no diffuse " \
            "weight)"
        warnings.append(
            f"{mat.name}: {node.name}'s Base Color is {describe(base)}: {kept}"
            + (f"; left out, as colour material puts glColor itself in the material's colour "
               f"(OpenGL 2.1 has no factor on it): {'; '.join(lost)}" if lost else ""))
    return {"use": True, "attribute": vertex, "mode": mode} if mode else None


def material_classic_values(mat, ambient_factor=1.0, max_shininess=128.0,
                            normalize_specular=False, warnings=None):
    """(classic values, what they came from) for ``mat``."""
    unlit = gltf_roundtrip.unlit_values(mat, warnings) if _uses_nodes(mat) else None
    if unlit is not None:  # a glTF's unlit material (the classic glTF export read back)
        return unlit
    node = surface_shader(mat)
    off = {"test": False, "blend": False}  # alpha, unless a Principled's Alpha says more
    if node is not None and node.bl_idname == "ShaderNodeBsdfDiffuse":
        return dict(diffuse_to_classic(_input(node, "Color", mat, warnings), ambient_factor),
                    alpha=off), node.name
    if node is not None:
        base = product(node.inputs.get("Base Color"))  # None: not a product OpenGL can say
        textured = base.image if base is not None else None
        vertex = _vertex_color(mat, node, base, warnings)

        def get(name, default=None):
            if base is not None and name == "Base Color":
                return base.factor + (1.0,)  # the image (MODULATE) and glColor do the rest
            return _input(node, name, mat, warnings, default)

        values = principled_to_classic(
            *(get(name, default) for name, default in zip(READ_AS_VALUES, (
                None, 0.0, 0.5, 1.5, 0.5, (1.0, 1.0, 1.0), 0.0, (0.0, 0.0, 0.0), 0.0))),
            1.0, ambient_factor=ambient_factor, max_shininess=max_shininess,
            normalize_specular=normalize_specular)
        color_material = None if vertex is None else _color_material(
            mat, node, base, vertex, values, _input(node, "Metallic", mat, None, 0.0), warnings)
        lit_alpha_from = color_material["attribute"] if color_material is not None and \
            color_material["mode"] in ("AMBIENT_AND_DIFFUSE", "DIFFUSE") else None
        alpha, values["alpha"], rgba = principled_alpha(mat, node, textured, warnings,
                                                        lit_alpha_from)
        values["diffuse"] = values["diffuse"][:3] + (float(alpha),)
        if warnings is not None:
            left_out(mat, node, warnings)
        if textured is not None:
            values["texture"] = _texture(mat, node, base, values, rgba, warnings)
        if color_material is not None:
            values["color_material"] = color_material
        return values, node.name
    if warnings is not None and _uses_nodes(mat):
        warnings.append(f"{mat.name}: no Principled or Diffuse BSDF found; its viewport "
                        "display colour, metallic and roughness are used")
    values = principled_to_classic(
        mat.diffuse_color, mat.metallic, mat.roughness, 1.5, mat.specular_intensity,
        mat.specular_color, alpha=mat.diffuse_color[3], ambient_factor=ambient_factor,
        max_shininess=max_shininess, normalize_specular=normalize_specular)
    values["alpha"] = dict(off, blend=mat.diffuse_color[3] < 1.0)  # see-through: blended
    return values, "viewport display"


def _size_factor(data):
    """Where lights have Normalize (not 4.2): with it off, the power is per unit size, as
    measured in Cycles (bpy 5.3): times the area (Area), the sphere's area 4 pi r^2 (Point,
    Spot; 4 for radius 0), the solid angle of the sun's disc (Sun; 1 for angle 0)."""
    if getattr(data, "normalize", True):
        return 1.0
    if data.type == "AREA":
        x, y = float(data.size), float(data.size_y)
        return {"SQUARE": x * x, "RECTANGLE": x * y, "DISK": math.pi * x * x / 4.0,
                "ELLIPSE": math.pi * x * y / 4.0}[data.shape]
    if data.type == "SUN":
        angle = float(data.angle)
        return 2.0 * math.pi * (1.0 - math.cos(angle / 2.0)) if angle > 0.0 else 1.0
    r = float(data.shadow_soft_size)
    return 4.0 * math.pi * r * r if r > 0.0 else 4.0


def light_color_power(data):
    """The light's effective colour and power as Cycles uses them."""
    color = rgb3(data.color)
    if getattr(data, "use_temperature", False):
        color = tuple(a * b for a, b in zip(color, rgb3(data.temperature_color)))
    power = float(data.energy) * 2.0 ** float(getattr(data, "exposure", 0.0))
    return color, power * _size_factor(data)


def light_classic_values(data, convention="CYCLES", factor=1.0, warnings=None):
    exact = gltf_roundtrip.light_values(data)
    if exact is not None:  # the OpenGL values a classic glTF export wrote as extras
        return exact[0]
    color, power = light_color_power(data)
    if warnings is not None and convention == "CYCLES":
        if data.type in ("POINT", "SPOT") and data.shadow_soft_size > 0.0:
            warnings.append(f"{data.name}: radius {data.shadow_soft_size:g}: matched as a "
                            "point light (exact for radius 0)")
    return light_to_classic(data.type, color, power, convention, factor,
                            float(data.diffuse_factor), float(data.specular_factor))


def world_ambient(world, warnings=None):
    """GL_LIGHT_MODEL_AMBIENT for a uniform world: its background colour times strength."""
    if world is None:
        return (0.0, 0.0, 0.0, 1.0)
    if _uses_nodes(world):
        outs = [n for n in world.node_tree.nodes if n.bl_idname == "ShaderNodeOutputWorld"]
        outs.sort(key=lambda n: not n.is_active_output)
        for out in outs:
            surface = out.inputs.get("Surface")
            if surface is None or not surface.is_linked:
                continue
            bg = surface.links[0].from_node
            if bg.bl_idname != "ShaderNodeBackground" or bg.inputs["Color"].is_linked \
                    or bg.inputs["Strength"].is_linked:
                if warnings is not None:
                    warnings.append(f"{world.name}: not a uniform Background; the scene's "
                                    "ambient is left as it is")
                return None
            s = float(bg.inputs["Strength"].default_value)
            return tuple(x * s for x in rgb3(bg.inputs["Color"].default_value)) + (1.0,)
        return (0.0, 0.0, 0.0, 1.0)
    return rgb3(world.color) + (1.0,)


# --- writing the classic settings --------------------------------------------------------

def _set(settings, values):
    for key, value in values.items():
        if isinstance(value, dict):  # a group of settings (the texture)
            _set(getattr(settings, key), value)
        else:
            setattr(settings, key, value)


def convert_materials(mats, ambient_factor=1.0, max_shininess=128.0, normalize_specular=False,
                      warnings=None):
    """Set the classic values of ``mats`` from their Blender shading; returns {name: source}."""
    planned = [(mat, *material_classic_values(mat, ambient_factor, max_shininess,
                                              normalize_specular, warnings)) for mat in mats]
    with refresh_guard.suspended():
        for mat, values, _ in planned:
            _set(mat.classic_shading, values)
    return {mat.name: source for mat, _, source in planned}


def convert_lights(lights, convention="CYCLES", factor=1.0, warnings=None):
    """Set the classic values of the light data ``lights``; returns their names."""
    planned = [(data, light_classic_values(data, convention, factor, warnings),
                gltf_roundtrip.light_values(data)) for data in lights]
    with refresh_guard.suspended():
        for data, values, exact in planned:
            _set(data.classic_shading, values)
            if exact is not None and exact[1] is not None:
                data.spot_size = exact[1]  # OpenGL's cutoff (the glTF's cone was its fit)
    return [data.name for data, *_ in planned]


# --- operators ---------------------------------------------------------------------------

SCOPES = [("SELECTED", "Selected", "The selected objects'"),
          ("ALL", "All", "Everything the scene renders"),
          ("ACTIVE", "Active", "The active material or light only")]


class _MaterialOptions:
    ambient_factor: FloatProperty(
        name="Ambient Factor", default=1.0, min=0.0, soft_max=1.0,
        description="GL_AMBIENT k_a = factor x GL_DIFFUSE k_d (default 1: the world's "
                    "ambient lights it as in Cycles; OpenGL's defaults, 0.2 and 0.8, have 0.25)")
    max_shininess: FloatProperty(
        name="Max Shininess", default=128.0, min=1.0, soft_max=1024.0,
        description="Upper limit of GL_SHININESS n = 2/a^2 - 2, a = roughness^2 (default "
                    "128, the most OpenGL accepts)")
    normalize_specular: BoolProperty(
        name="Normalised Highlight", default=False,
        description="GL_SPECULAR k_s x (n + 8)/8: the energy of a normalised Blinn-Phong "
                    "lobe (highlights about as bright as Cycles' under lights converted to "
                    "match it; default off: k_s as converted)")
    make_classic: BoolProperty(
        name="Make Classic", default=True,
        description="Switch Classic Material on and build the trees (default on)")


class _LightOptions:
    convention: EnumProperty(
        name="Intensity", default="CYCLES",
        items=[("CYCLES", "Match Cycles", "I = S/pi (Sun), P/(4 pi^2) with quadratic "
                                          "attenuation (Point, Spot), P/pi^2 (Area): a Diffuse "
                                          "BSDF renders as in Cycles"),
               ("COLOR", "Colour Only", "I = the light's colour, no attenuation (OpenGL's look)"),
               ("ENERGY", "Colour x Power", "I = colour x power (strength), no attenuation")])
    factor: FloatProperty(name="Factor", default=1.0, min=0.0, soft_max=10.0,
                          description="Multiplies the intensities GL_DIFFUSE and "
                                      "GL_SPECULAR (default 1)")


def _context_material(context):
    mat = getattr(context, "material", None)
    obj = getattr(context, "object", None)
    if mat is None and obj is not None:
        mat = obj.active_material
    return mat


def _target_materials(context, scope):
    from ..refresh import update

    if scope == "ACTIVE":
        mat = _context_material(context)
        return [mat] if mat is not None else []
    return update.scene_materials(context.scene, context.view_layer,
                                  selected_only=scope == "SELECTED", context=context)


def _target_lights(context, scope):
    if scope == "ACTIVE":
        light = getattr(context, "light", None)
        obj = getattr(context, "object", None)
        if light is None and obj is not None and obj.type == "LIGHT":
            light = obj.data
        return [light] if light is not None else []
    objects = context.selected_objects if scope == "SELECTED" else context.scene.objects
    return _lights_of(objects, context.view_layer)


def _lights_of(objects, view_layer):
    from ..scene.gather import renders

    found = {}
    for obj in objects:
        if obj.type == "LIGHT" and obj.data is not None and renders(obj, view_layer):
            found[obj.data.name] = obj.data
    return [found[k] for k in sorted(found)]


def convert_scene(scene, view_layer, warnings, world=True, convention="CYCLES", factor=1.0,
                  ambient_factor=1.0, max_shininess=128.0, normalize_specular=False,
                  make_classic=True):
    """Convert Scene to Classic's work, for the operator and the headless scripts: every
    rendered (local) light and material and the world; what was approximated or left out
    goes to ``warnings``. Returns (lights, materials) converted."""
    from ..refresh import update
    from ..scene import gather

    lights = [d for d in _lights_of(scene.objects, view_layer) if d.library is None]
    mats = [m for m in update.scene_materials(scene, view_layer) if m.library is None]
    gather.gather(scene, view_layer, materials=[])  # the scene's lights are valid first
    ambient = world_ambient(scene.world, warnings) if world else None
    convert_lights(lights, convention, factor, warnings)
    with refresh_guard.suspended():
        if ambient is not None:
            scene.classic_shading.ambient = ambient
        if convention == "CYCLES":
            scene.classic_shading.clamp = False
    convert_materials(mats, ambient_factor, max_shininess, normalize_specular, warnings)
    if make_classic and mats:
        update.update_materials(scene, mats, view_layer, warnings)
    else:
        live.request_rebuild()
    return lights, mats


def _finish_materials(op, context, mats, warnings):
    """Build the classic trees of ``mats`` (make_classic), else let the refresh run."""
    from ..refresh import update

    if op.make_classic and mats:
        update.update_materials(context.scene, mats, context.view_layer, warnings)
    else:
        live.request_rebuild()


def _validate_scene(context, mats):
    from ..scene import gather

    gather.gather(context.scene, context.view_layer, materials=mats)


class _ScopedConversion:
    """What the two scoped conversions share: the poll and the run of ``_convert`` over the
    local (not linked) data that ``targets(context, scope)`` finds, with its reports."""

    bl_options = {"REGISTER", "UNDO"}
    noun = ""

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        targets = [t for t in self.targets(context, self.scope) if t.library is None]
        if not targets:
            self.report({"WARNING"}, f"Classic Shading: no {self.noun}s to convert")
            return {"CANCELLED"}
        return run_reported(
            self, lambda warnings, _refused: self._convert(context, targets, warnings),
            lambda done: f"Classic Shading: converted {len(done)} {self.noun}(s)")


class CLASSIC_SHADING_OT_convert_materials(_ScopedConversion, _MaterialOptions,
                                           bpy.types.Operator):
    """Set the classic values of materials from their Principled BSDF (or Diffuse BSDF, or
    viewport display values) and make them classic"""

    bl_idname = "classic_shading.convert_materials"
    bl_label = "Convert Materials to Classic"

    scope: EnumProperty(name="Materials", default="SELECTED", items=SCOPES)

    noun = "material"
    targets = staticmethod(_target_materials)

    def _convert(self, context, mats, warnings):
        _validate_scene(context, [])
        done = convert_materials(mats, self.ambient_factor, self.max_shininess,
                                 self.normalize_specular, warnings)
        _finish_materials(self, context, mats, warnings)
        return done


class CLASSIC_SHADING_OT_convert_lights(_ScopedConversion, _LightOptions, bpy.types.Operator):
    """Set the classic intensities and attenuation of lights from their colour and power"""

    bl_idname = "classic_shading.convert_lights"
    bl_label = "Convert Lights to Classic"

    scope: EnumProperty(name="Lights", default="SELECTED", items=SCOPES)

    noun = "light"
    targets = staticmethod(_target_lights)

    def _convert(self, context, lights, warnings):
        done = convert_lights(lights, self.convention, self.factor, warnings)
        live.request_rebuild()
        return done


class CLASSIC_SHADING_OT_convert_scene(_LightOptions, _MaterialOptions, bpy.types.Operator):
    """Convert every light, the world (to the scene's ambient) and every material of the
    scene to classic settings; matching Cycles also turns clamping off (Cycles does not clamp)"""

    bl_idname = "classic_shading.convert_scene"
    bl_label = "Convert Scene to Classic"
    bl_options = {"REGISTER", "UNDO"}

    world: BoolProperty(name="World to Ambient", default=True,
                        description="GL_LIGHT_MODEL_AMBIENT = the world's colour x strength "
                                    "(default on; off: the scene's ambient is kept)")

    @classmethod
    def poll(cls, context):
        return context.scene is not None

    def execute(self, context):
        counts = []

        def work(warnings, _refused):
            lights, mats = convert_scene(
                context.scene, context.view_layer, warnings, self.world, self.convention,
                self.factor, self.ambient_factor, self.max_shininess, self.normalize_specular,
                self.make_classic)
            counts[:] = [len(lights), len(mats)]
            return lights + mats

        return run_reported(self, work, lambda _done: f"Classic Shading: converted "
                                                      f"{counts[0]} light(s), "
                                                      f"{counts[1]} material(s)")


classes = (CLASSIC_SHADING_OT_convert_materials, CLASSIC_SHADING_OT_convert_lights,
           CLASSIC_SHADING_OT_convert_scene)
