"""The conversion of Blender's material, light and world values to classic settings.

Pure arithmetic on plain numbers (no bpy): ``addon/interface/convert.py`` reads the values from
Blender and writes the results; tests check these formulas by hand.

Materials (a Principled BSDF; a Diffuse BSDF; else the viewport display values), with
``b`` the base colour, ``m`` metallic, ``t`` transmission, ``r`` roughness:

    k_d = b (1 - m)(1 - t)                    Principled's diffuse weight; alpha = Alpha
    k_a = ambient_factor * k_d                (1: a uniform world converted to
                                               GL_LIGHT_MODEL_AMBIENT lights it as Cycles does)
    F0  = ((ior - 1) / (ior + 1))^2 * 2 * specular_ior_level   (0.04 for ior 1.5, level 0.5)
    k_s = (1 - m) F0 tint + m b               (metals reflect their base colour)
          [* (n + 8) / 8 with normalize_specular: the normalised Blinn-Phong lobe, so the
           highlight's peak is about Cycles' under lights converted with CYCLES]
    n   = 2 / a^2 - 2,  a = r^2               (Blinn-Phong exponent of the Beckmann/GGX width
                                               a, Walter et al. 2007), clamped to
                                               [0, max_shininess] (128: OpenGL's limit)
    e_m = emission colour * emission strength

Lights (``c`` the colour, times the blackbody colour where Use Temperature is on; ``P`` the
power or Sun strength, times 2^exposure, times the size where Normalize is off (where
Blender has these settings: not 4.2); ``f`` the factor; I_d and I_s also times the light's
Diffuse and Specular factors):

    COLOR   I = c f,        attenuation (1, 0, 0)     OpenGL's look: unit intensity, no falloff
    ENERGY  I = c P f,      attenuation (1, 0, 0)
    CYCLES  Sun             I = c S f / pi                  a Diffuse BSDF of colour k_d under
            Point, Spot     I = c P f / (4 pi^2), (0, 0, 1)  the light renders k_d I n.l att in
            Area            I = c P f / pi^2,     (0, 0, 1)  Cycles (point and spot of radius 0,
                                                             a small area light: classic area
                                                             lights are cutoff 90, exponent 1)

A light's ambient, spot exponent and cone are left as they are (Blender's spot blend has no
OpenGL counterpart). The world: GL_LIGHT_MODEL_AMBIENT = background colour * strength (a
uniform world through a Diffuse BSDF of colour k_d gives k_d times that, unoccluded).
"""

from __future__ import annotations

import math


def rgb3(value):
    """The first three components as floats (an RGB of an RGBA, a bpy colour, a tuple)."""
    return tuple(float(x) for x in tuple(value)[:3])


def shininess_from_roughness(roughness, max_shininess=128.0):
    """n = 2 / a^2 - 2 with a = roughness^2, clamped to [0, max_shininess]."""
    r = min(max(float(roughness), 0.0), 1.0)
    a2 = r ** 4
    if a2 <= 2.0 / (max_shininess + 2.0):
        return float(max_shininess)
    return min(max(2.0 / a2 - 2.0, 0.0), float(max_shininess))


def dielectric_f0(ior, level=0.5):
    """Principled BSDF's reflectance at normal incidence for a dielectric."""
    ior = float(ior)
    return ((ior - 1.0) / (ior + 1.0)) ** 2 * 2.0 * float(level)


def principled_to_classic(base, metallic=0.0, roughness=0.5, ior=1.5, specular_level=0.5,
                          specular_tint=(1.0, 1.0, 1.0), transmission=0.0,
                          emission=(0.0, 0.0, 0.0), emission_strength=0.0, alpha=1.0,
                          ambient_factor=1.0, max_shininess=128.0, normalize_specular=False):
    """The classic settings (RGBA tuples, shininess) of a Principled BSDF's values."""
    b = rgb3(base)
    m = min(max(float(metallic), 0.0), 1.0)
    t = min(max(float(transmission), 0.0), 1.0)
    f0 = dielectric_f0(ior, specular_level)
    tint = rgb3(specular_tint)
    n = shininess_from_roughness(roughness, max_shininess)
    kd = tuple(x * (1.0 - m) * (1.0 - t) for x in b)
    ks = tuple((1.0 - m) * f0 * tint[i] + m * b[i] for i in range(3))
    if normalize_specular:
        ks = tuple(x * (n + 8.0) / 8.0 for x in ks)
    em = tuple(x * float(emission_strength) for x in rgb3(emission))
    return {"emission": em + (1.0,), "ambient": tuple(ambient_factor * x for x in kd) + (1.0,),
            "diffuse": kd + (float(alpha),), "specular": ks + (1.0,), "shininess": n}


def diffuse_to_classic(color, ambient_factor=1.0):
    kd = rgb3(color)
    return {"emission": (0.0, 0.0, 0.0, 1.0), "ambient": tuple(ambient_factor * x for x in kd)
            + (1.0,), "diffuse": kd + (1.0,), "specular": (0.0, 0.0, 0.0, 1.0), "shininess": 0.0}


CONVENTIONS = ("COLOR", "ENERGY", "CYCLES")


def light_to_classic(kind, color, power, convention="CYCLES", factor=1.0,
                     diffuse_factor=1.0, specular_factor=1.0):
    """Classic intensities and attenuation of a Blender light (``kind``: SUN, POINT, SPOT,
    AREA) of colour ``color`` and power (Sun: strength) ``power``."""
    c = rgb3(color)
    if convention == "COLOR":
        scale, att = float(factor), (1.0, 0.0, 0.0)
    elif convention == "ENERGY":
        scale, att = float(power) * factor, (1.0, 0.0, 0.0)
    elif convention == "CYCLES":
        if kind == "SUN":
            scale, att = float(power) * factor / math.pi, (1.0, 0.0, 0.0)
        elif kind in ("POINT", "SPOT"):
            scale, att = float(power) * factor / (4.0 * math.pi ** 2), (0.0, 0.0, 1.0)
        elif kind == "AREA":
            scale, att = float(power) * factor / math.pi ** 2, (0.0, 0.0, 1.0)
        else:
            raise ValueError(f"unknown light type {kind!r}")
    else:
        raise ValueError(f"unknown convention {convention!r}: one of {', '.join(CONVENTIONS)}")
    return {"diffuse": tuple(x * scale * diffuse_factor for x in c) + (1.0,),
            "specular": tuple(x * scale * specular_factor for x in c) + (1.0,),
            "constant_attenuation": att[0], "linear_attenuation": att[1],
            "quadratic_attenuation": att[2]}


# --- what OpenGL 2.1 has no term for (issue 23: nothing dropped in silence) ---------------------
# A Principled BSDF input the conversion cannot carry into the fixed-function equation, named
# once in the conversion's report with what is kept instead: (socket, what it does, what the
# classic material keeps). Named where the input is linked, or where its value is not the
# one that makes it do nothing (a weight above 0).
LEFT_OUT = (
    ("Normal", "normal perturbation (normal maps, bump)", "the mesh's own normals"),
    ("Coat Weight", "a coat (a second, clear specular layer)", "the base layer alone"),
    ("Coat Normal", "the coat's normal perturbation", "the mesh's own normals"),
    ("Sheen Weight", "sheen (a velvet rim)", "nothing (left out)"),
    ("Subsurface Weight", "subsurface scattering", "the Lambert diffuse term"),
    ("Anisotropic", "anisotropic highlights", "the isotropic Blinn-Phong highlight"),
    ("Thin Film Thickness", "thin-film interference", "nothing (left out)"),
    ("Diffuse Roughness", "rough (Oren-Nayar) diffuse", "the Lambert diffuse term"),
)
# Inputs the conversion reads as one value per material: a texture or any node on them is
# named, and their own (unlinked) value is used, as it is for OpenGL's one glMaterial value.
READ_AS_VALUES = ("Base Color", "Metallic", "Roughness", "IOR", "Specular IOR Level",
                  "Specular Tint", "Transmission Weight", "Emission Color",
                  "Emission Strength")
MAPS = {"Roughness": "a roughness map", "Metallic": "a metallic map",
        "Emission Color": "an emission texture", "Emission Strength": "an emission mask",
        "Specular IOR Level": "a specular map", "Specular Tint": "a specular colour map",
        "IOR": "an IOR map", "Transmission Weight": "a transmission map",
        "Base Color": "a base colour network"}


def transmission_note(t: float) -> str:
    """What a transmission weight t > 0 becomes (``principled_to_classic``: k_d's (1 - t))."""
    return (f"transmission {t:g} (refraction): OpenGL 2.1 has no refraction; kept as the "
            f"diffuse weight (1 - t) = {1.0 - t:g}, the light it lets through left out "
            "(OpenGL's see-through is alpha blending)")
