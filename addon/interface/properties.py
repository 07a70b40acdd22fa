"""The classic settings stored on lights, materials and the scene.

Defaults are OpenGL's own (GL_LIGHT0 for lights, glMaterial's for materials, glLightModel's
for the scene); where and how a light shines comes from the Blender light itself (its type,
transform and spot size), so the viewport shows what the equation uses.

Every enum item has an explicit number: a file stores an enum as that number, so a file
saved by an older version keeps its meaning as long as the numbers stay (0.1.0 named the
modes 'pixel', 'gouraud', 'flat', numbers 0, 1, 2, now PIXEL, GOURAUD, FLAT). Never renumber
or reuse a number; add new items at new numbers.
"""

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    PointerProperty,
)

from ..refresh import live


def _changed(self, context):
    live.request_rebuild()


def _look_changed(self, context):
    from ..refresh import look

    look.apply(context.scene if context and context.scene else None, self)


def _rgba(name, default, description):
    return FloatVectorProperty(
        name=name, description=description, size=4, subtype="COLOR", default=default,
        soft_min=0.0, soft_max=1.0, update=_changed)


def _attenuation(name, default, description):
    """An attenuation coefficient: any k >= 0 (OpenGL's range), slid up to 10."""
    return FloatProperty(name=name, default=default, min=0.0, soft_max=10.0, update=_changed,
                         description=description)


class ClassicLightSettings(bpy.types.PropertyGroup):
    """glLightfv: the light's ambient, diffuse and specular intensities and attenuation."""

    use: BoolProperty(name="Classic Light", default=True, update=_changed,
                      description="Light classic materials with this light")
    ambient: _rgba("Ambient", (0.0, 0.0, 0.0, 1.0), "GL_AMBIENT: light's ambient intensity I_a")
    diffuse: _rgba("Diffuse", (1.0, 1.0, 1.0, 1.0), "GL_DIFFUSE: light's diffuse intensity I_d")
    specular: _rgba("Specular", (1.0, 1.0, 1.0, 1.0),
                    "GL_SPECULAR: light's specular intensity I_s")
    constant_attenuation: _attenuation(
        "Constant", 1.0, "GL_CONSTANT_ATTENUATION k_c in 1 / (k_c + k_l d + k_q d^2)")
    linear_attenuation: _attenuation("Linear", 0.0, "GL_LINEAR_ATTENUATION k_l")
    quadratic_attenuation: _attenuation("Quadratic", 0.0, "GL_QUADRATIC_ATTENUATION k_q")
    spot_exponent: FloatProperty(
        name="Spot Exponent", default=0.0, min=0.0, soft_max=128.0, update=_changed,
        description="GL_SPOT_EXPONENT: falloff towards the cone's edge (OpenGL accepts 0..128)")


def _enum(name, default, items, description=""):
    """An enum whose items are (id, label, description) in the order of their numbers."""
    return EnumProperty(name=name, default=default, update=_changed, description=description,
                        items=[(i, label, desc, n) for n, (i, label, desc) in enumerate(items)])


class ClassicTextureSettings(bpy.types.PropertyGroup):
    """glTexImage2D + glTexEnvi: an image combined with the lit colour per fragment."""

    use: BoolProperty(name="Texture", default=False, update=_changed,
                      description="GL_TEXTURE_2D: combine an image with the lit colour")
    image: PointerProperty(type=bpy.types.Image, name="Image", update=_changed,
                           description="The texture image (its 8-bit codes / 255, as OpenGL "
                                       "samples a non-sRGB texture)")
    uv_map: bpy.props.StringProperty(name="UV Map", default="", update=_changed,
                                     description="The mesh's UV map (empty: the active render "
                                                 "UV map)")
    env_mode: _enum("Environment", "MODULATE", [
        ("MODULATE", "Modulate", "GL_MODULATE: lit colour times texture"),
        ("REPLACE", "Replace", "GL_REPLACE: the texture's colour"),
        ("DECAL", "Decal", "GL_DECAL: the texture over the lit colour by its alpha"),
        ("ADD", "Add", "GL_ADD: lit colour plus texture"),
        ("BLEND", "Blend", "GL_BLEND: lit colour blended towards the environment colour "
                           "by the texture")], "GL_TEXTURE_ENV_MODE")
    env_color: _rgba("Environment Colour", (0.0, 0.0, 0.0, 0.0),
                     "GL_TEXTURE_ENV_COLOR: the colour GL_BLEND blends towards")
    filter: _enum("Filter", "LINEAR", [
        ("NEAREST", "Nearest", "GL_NEAREST: the closest texel"),
        ("LINEAR", "Linear", "GL_LINEAR: bilinear between the four closest texels")],
        "GL_TEXTURE_MIN_FILTER and GL_TEXTURE_MAG_FILTER (no mipmaps)")
    wrap: _enum("Wrap", "REPEAT", [
        ("REPEAT", "Repeat", "GL_REPEAT"),
        ("CLAMP_TO_EDGE", "Clamp to Edge", "GL_CLAMP_TO_EDGE")],
        "GL_TEXTURE_WRAP_S and GL_TEXTURE_WRAP_T")
    format: _enum("Format", "RGBA", [
        ("RGB", "RGB", "GL_RGB: the texture's alpha is 1"),
        ("RGBA", "RGBA", "GL_RGBA: the image's alpha is used")], "The texture's internal format")


class ClassicColorMaterialSettings(bpy.types.PropertyGroup):
    """glColorMaterial: a colour attribute of the mesh stands for one material colour."""

    use: BoolProperty(name="Colour Material", default=False, update=_changed,
                      description="GL_COLOR_MATERIAL: take a material colour from the mesh's "
                                  "per-vertex colours")
    attribute: bpy.props.StringProperty(
        name="Attribute", default="", update=_changed,
        description="The mesh's colour attribute used as glColor at each vertex")
    mode: _enum("Mode", "AMBIENT_AND_DIFFUSE", [
        ("AMBIENT_AND_DIFFUSE", "Ambient and Diffuse", "GL_AMBIENT_AND_DIFFUSE"),
        ("AMBIENT", "Ambient", "GL_AMBIENT"),
        ("DIFFUSE", "Diffuse", "GL_DIFFUSE"),
        ("SPECULAR", "Specular", "GL_SPECULAR"),
        ("EMISSION", "Emission", "GL_EMISSION")],
        "Which material colour the vertex colour replaces")


class ClassicAlphaSettings(bpy.types.PropertyGroup):
    """glAlphaFunc + GL_ALPHA_TEST and glBlendFunc + GL_BLEND: what the fragment's alpha (the
    diffuse alpha, or the vertex colour's under colour material, then the texture's rule)
    does to it."""

    test: BoolProperty(name="Alpha Test", default=False, update=_changed,
                       description="GL_ALPHA_TEST: draw only the fragments whose alpha passes "
                                   "the function (cut-outs: leaves, fences, hair cards)")
    func: _enum("Function", "ALWAYS", [
        ("NEVER", "Never", "GL_NEVER: no fragment passes"),
        ("LESS", "Less", "GL_LESS: alpha < reference"),
        ("EQUAL", "Equal", "GL_EQUAL: alpha = reference"),
        ("LEQUAL", "Less or Equal", "GL_LEQUAL: alpha <= reference"),
        ("GREATER", "Greater", "GL_GREATER: alpha > reference"),
        ("NOTEQUAL", "Not Equal", "GL_NOTEQUAL: alpha != reference"),
        ("GEQUAL", "Greater or Equal", "GL_GEQUAL: alpha >= reference (glTF's MASK)"),
        ("ALWAYS", "Always", "GL_ALWAYS: every fragment passes")], "glAlphaFunc's function")
    ref: FloatProperty(name="Reference", default=0.0, min=0.0, max=1.0, update=_changed,
                       description="glAlphaFunc's reference value, in [0, 1] as OpenGL clamps "
                                   "it")
    blend: BoolProperty(
        name="Blend", default=False, update=_changed,
        description="GL_BLEND with glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA): the "
                    "fragment composited over what is behind it by its alpha (glass)")


class ClassicMaterialSettings(bpy.types.PropertyGroup):
    """glMaterialfv: the material's reflectances, and how it is shaded."""

    use: BoolProperty(name="Classic Material", default=False, update=_changed,
                      description="Shade this material with the classic lighting equation")
    emission: _rgba("Emission", (0.0, 0.0, 0.0, 1.0), "GL_EMISSION: emitted colour e_m")
    ambient: _rgba("Ambient", (0.2, 0.2, 0.2, 1.0), "GL_AMBIENT: ambient reflectance k_a")
    diffuse: _rgba("Diffuse", (0.8, 0.8, 0.8, 1.0), "GL_DIFFUSE: diffuse reflectance k_d")
    specular: _rgba("Specular", (0.0, 0.0, 0.0, 1.0), "GL_SPECULAR: specular reflectance k_s")
    shininess: FloatProperty(
        name="Shininess", default=0.0, min=0.0, soft_max=128.0, update=_changed,
        description="GL_SHININESS n_shiny: the specular exponent (OpenGL accepts 0..128)")
    specular_model: EnumProperty(
        name="Specular", default="BLINN_PHONG", update=_changed,
        items=[("BLINN_PHONG", "Blinn-Phong (OpenGL)", "(n.h)^n_shiny, as fixed-function OpenGL",
                0),
               ("PHONG", "Phong (course)", "(v.r)^n_shiny, the course's Phong lighting", 1)])
    full_tree: BoolProperty(
        name="Show Every Term", default=False, update=_changed,
        description="Keep every term in the generated tree, even those that add nothing "
                    "(for teaching); the result is the same, the tree larger and slower")
    mode: EnumProperty(
        name="Shading", default="PIXEL", update=_changed,
        items=[("PIXEL", "Per-Pixel (Phong)", "Interpolated normals, lit at every sample", 0),
               ("GOURAUD", "Gouraud", "Lit per vertex, colours interpolated", 1),
               ("FLAT", "Flat", "Lit once per polygon", 2)])
    flat_rule: EnumProperty(
        name="Flat Rule", default="CENTER", update=_changed,
        items=[("CENTER", "Polygon Centre", "Lit at the polygon's centre with its facet normal",
                0),
               ("PROVOKING", "OpenGL Provoking Vertex",
                "The lit colour of the polygon's last vertex, with that vertex's normal, "
                "as glShadeModel(GL_FLAT) does for triangles and quads", 1)])
    vertex_normals: EnumProperty(
        name="Vertex Normals", default="BLENDER", update=_changed,
        items=[("BLENDER", "Blender's", "The mesh's own normals, custom split normals included",
                0),
               ("AVERAGE", "Average", "Plain average of the facet normals around a vertex", 1),
               ("AREA", "Area-Weighted", "Facet normals weighted by the facets' areas", 2),
               ("ANGLE", "Angle-Weighted", "Facet normals weighted by the corner angles", 3)])
    texture: PointerProperty(type=ClassicTextureSettings)
    color_material: PointerProperty(type=ClassicColorMaterialSettings)
    alpha: PointerProperty(type=ClassicAlphaSettings)
    show_gouraud_error: BoolProperty(
        name="Show Gouraud Error", default=False, update=_changed,
        description="Gouraud mode: show |per-pixel - Gouraud| (the largest over R, G, B) as "
                    "a heatmap instead of the colour, live (moving a light moves it); "
                    "compared with per-pixel shading on Blender's normals")
    gouraud_error_scale: FloatProperty(
        name="Error Scale", default=0.1, min=1e-6, soft_max=1.0, update=_changed,
        description="The error shown red, the top of the heatmap's legend, in colour units "
                    "(1 = a channel's whole range, 255 levels of an 8-bit image)")


class ClassicFogSettings(bpy.types.PropertyGroup):
    """glFog: each fragment blended towards the fog colour with its distance from the eye."""

    use: BoolProperty(name="Fog", default=False, update=_changed,
                      description="GL_FOG: blend fragments towards the fog colour with distance")
    mode: _enum("Mode", "EXP", [
        ("LINEAR", "Linear", "GL_LINEAR: f = (end - c) / (end - start)"),
        ("EXP", "Exponential", "GL_EXP: f = exp(-density c)"),
        ("EXP2", "Exponential Squared", "GL_EXP2: f = exp(-(density c)^2)")], "GL_FOG_MODE")
    density: FloatProperty(name="Density", default=1.0, min=0.0, soft_max=10.0, update=_changed,
                           description="GL_FOG_DENSITY (EXP and EXP2)")
    start: FloatProperty(name="Start", default=0.0, update=_changed, unit="LENGTH",
                         description="GL_FOG_START: the distance where linear fog begins")
    end: FloatProperty(name="End", default=1.0, update=_changed, unit="LENGTH",
                       description="GL_FOG_END: the distance where linear fog is complete")
    color: _rgba("Colour", (0.0, 0.0, 0.0, 0.0), "GL_FOG_COLOR")
    distance: _enum("Distance", "EYE_PLANE_ABSOLUTE", [
        ("EYE_PLANE_ABSOLUTE", "Eye Plane", "c = |z_e|, the depth along the view axis "
                                            "(OpenGL's usual)"),
        ("EYE_RADIAL", "Radial", "c = the distance to the eye (NV_fog_distance)")],
        "How the fog's distance c is measured")


class ClassicSceneSettings(bpy.types.PropertyGroup):
    """glLightModel: the scene's ambient light and the lighting model's switches."""

    ambient: _rgba("Ambient", (0.2, 0.2, 0.2, 1.0),
                   "GL_LIGHT_MODEL_AMBIENT: the scene's ambient intensity")
    local_viewer: BoolProperty(
        name="Local Viewer", default=False, update=_changed,
        description="GL_LIGHT_MODEL_LOCAL_VIEWER: the specular term uses the true direction "
                    "to the camera (on), or the camera's axis, an infinite viewer (off)")
    two_side: BoolProperty(
        name="Two-Sided", default=False, update=_changed,
        description="GL_LIGHT_MODEL_TWO_SIDE: back faces are lit with the reversed normal")
    color_control: EnumProperty(
        name="Colour Control", default="SINGLE_COLOR", update=_changed,
        items=[("SINGLE_COLOR", "Single Colour", "GL_SINGLE_COLOR", 0),
               ("SEPARATE_SPECULAR_COLOR", "Separate Specular",
                "GL_SEPARATE_SPECULAR_COLOR: the specular sum is clamped on its own", 1)])
    clamp: BoolProperty(
        name="Clamp", default=True, update=_changed,
        description="Clamp colours to [0, 1] as fixed-function OpenGL does (off: HDR)")
    opengl_look: BoolProperty(
        name="OpenGL Look", default=False, update=_look_changed,
        description="Show and save 8-bit images as a fixed-function OpenGL program writes "
                    "its framebuffer: the lit values as they are (Raw view, no look, no "
                    "exposure, no dither). EXR files stay scene-linear either way")
    saved_view: bpy.props.StringProperty(options={"HIDDEN"},
                                         description="The view settings before the look")
    fog: PointerProperty(type=ClassicFogSettings)
    look_chosen: BoolProperty(
        options={"HIDDEN"}, default=False,
        description="The user switched the OpenGL Look on or off: it is not switched on "
                    "by itself any more (addon/refresh/look.py)")
    gouraud_error_budget: FloatProperty(
        name="Error Budget", default=0.01, min=1e-6, soft_max=0.5,
        description="The largest |per-pixel - Gouraud| a face may have, in colour units "
                    "(1 = a channel's whole range; 0.01 is 2.55 levels of 8 bits): faces "
                    "above it are reported, with the subdivision that brings them under")


classes = (ClassicLightSettings, ClassicTextureSettings, ClassicColorMaterialSettings,
           ClassicAlphaSettings, ClassicMaterialSettings, ClassicFogSettings, ClassicSceneSettings)
OWNERS = ((bpy.types.Light, ClassicLightSettings), (bpy.types.Material, ClassicMaterialSettings),
          (bpy.types.Scene, ClassicSceneSettings))


def register():  # after the classes (addon/__init__.py registers them)
    for owner, cls in OWNERS:
        owner.classic_shading = PointerProperty(type=cls)


def unregister():
    for owner, _ in OWNERS:
        del owner.classic_shading
