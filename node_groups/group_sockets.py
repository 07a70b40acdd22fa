"""The sockets of the named node groups, named after the equation's symbols.

Inputs are the term function's own parameter names (n, l, v, k_d, I_d, n_shiny, ...), so the
group in the node editor reads like the equation; this table adds their types, defaults and
descriptions, and names the outputs.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

VECTOR, FLOAT, COLOR = "NodeSocketVector", "NodeSocketFloat", "NodeSocketColor"

SYMBOLS = {
    "P": (VECTOR, (0.0, 0.0, 0.0), "Shaded point, world space"),
    "n": (VECTOR, (0.0, 0.0, 1.0), "Unit surface normal"),
    "l": (VECTOR, (0.0, 0.0, 1.0), "Unit vector from the point towards the light"),
    "v": (VECTOR, (0.0, 0.0, 1.0), "Unit vector from the point towards the viewer"),
    "light_position": (VECTOR, (0.0, 0.0, 1.0), "Light position, world space"),
    "direction": (VECTOR, (0.0, 0.0, 1.0), "Direction towards a directional light (w = 0)"),
    "spot_direction": (VECTOR, (0.0, 0.0, -1.0), "Unit direction the spot shines in"),
    "distance": (FLOAT, 1.0, "Distance from the point to the light"),
    "cos_cutoff": (FLOAT, -1.0, "cos of the spot cutoff (OpenGL's half-angle)"),
    "exponent": (FLOAT, 0.0, "Spot exponent"),
    "k_c": (FLOAT, 1.0, "Constant attenuation"),
    "k_l": (FLOAT, 0.0, "Linear attenuation"),
    "k_q": (FLOAT, 0.0, "Quadratic attenuation"),
    "k_a": (COLOR, (0.2, 0.2, 0.2), "Material ambient reflectance"),
    "I_a": (COLOR, (0.0, 0.0, 0.0), "Light (or scene) ambient intensity"),
    "k_d": (COLOR, (0.8, 0.8, 0.8), "Material diffuse reflectance"),
    "I_d": (COLOR, (1.0, 1.0, 1.0), "Light diffuse intensity"),
    "k_s": (COLOR, (0.0, 0.0, 0.0), "Material specular reflectance"),
    "I_s": (COLOR, (1.0, 1.0, 1.0), "Light specular intensity"),
    "n_shiny": (FLOAT, 1.0, "Shininess: the specular exponent"),
    "att": (FLOAT, 1.0, "Attenuation of the light at the point"),
    "spot": (FLOAT, 1.0, "Spot factor of the light at the point"),
    "C_f": (COLOR, (1.0, 1.0, 1.0), "The fragment's primary (lit) colour"),
    "C_t": (COLOR, (1.0, 1.0, 1.0), "The texture's colour at the fragment"),
    "A_t": (FLOAT, 1.0, "The texture's alpha at the fragment"),
    "C_c": (COLOR, (0.0, 0.0, 0.0), "GL_TEXTURE_ENV_COLOR"),
    "C": (COLOR, (1.0, 1.0, 1.0), "The fragment's colour before fog"),
    "f": (FLOAT, 1.0, "Fog factor: 1 no fog, 0 all fog"),
    "C_fog": (COLOR, (0.0, 0.0, 0.0), "GL_FOG_COLOR"),
    "c": (FLOAT, 0.0, "Fog coordinate: the fragment's eye distance"),
    "fog_start": (FLOAT, 0.0, "GL_FOG_START"),
    "fog_end": (FLOAT, 1.0, "GL_FOG_END"),
    "density": (FLOAT, 1.0, "GL_FOG_DENSITY"),
}

OUTPUTS = {
    "Classic Light Vector": [("l", VECTOR, "Unit vector towards the light"),
                             ("distance", FLOAT, "Distance to the light")],
    "Classic Directional Light": [("l", VECTOR, "Unit vector towards the light")],
    "Classic Attenuation": [("att", FLOAT, "1 / (k_c + k_l d + k_q d^2)")],
    "Classic Spot Factor": [("spot", FLOAT, "max(-l.s, 0)^exponent inside the cone, else 0")],
    "Classic Point Light": [("l", VECTOR, "Unit vector towards the light"),
                            ("att", FLOAT, "Attenuation")],
    "Classic Spot Light": [("l", VECTOR, "Unit vector towards the light"),
                           ("att", FLOAT, "Attenuation"),
                           ("spot", FLOAT, "Spot factor")],
    "Classic Ambient": [("ambient", COLOR, "k_a I_a")],
    "Classic Diffuse": [("diffuse", COLOR, "k_d I_d max(n.l, 0)")],
    "Classic Phong Specular": [("specular", COLOR, "k_s I_s max(v.r, 0)^n_shiny, 0 if n.l <= 0")],
    "Classic Blinn-Phong Specular": [("specular", COLOR,
                                      "k_s I_s max(n.h, 0)^n_shiny, 0 if n.l <= 0")],
    "Classic Sharp Spot Factor": [("spot", FLOAT, "max(-l.s, 0)^exponent inside the cone, "
                                   "else 0; stable for exponents above 128")],
    "Classic Sharp Phong Specular": [("specular", COLOR, "k_s I_s max(v.r, 0)^n_shiny, 0 if "
                                      "n.l <= 0; stable for shininess above 128")],
    "Classic Sharp Blinn-Phong Specular": [("specular", COLOR, "k_s I_s max(n.h, 0)^n_shiny, "
                                            "0 if n.l <= 0; stable for shininess above 128")],
    "Classic Front Facing": [("f", FLOAT, "1 where n.l > 0, else 0")],
    "Classic Shading": [("color", COLOR, "One light's contribution, OpenGL's equation")],
    "Classic Texture Modulate": [("C", COLOR, "GL_MODULATE: C_f C_t")],
    "Classic Texture Decal": [("C", COLOR, "GL_DECAL: C_f (1 - A_t) + C_t A_t")],
    "Classic Texture Blend": [("C", COLOR, "GL_BLEND: C_f (1 - C_t) + C_c C_t")],
    "Classic Texture Add": [("C", COLOR, "GL_ADD: C_f + C_t")],
    "Classic Linear Fog": [("f", FLOAT, "(end - c) / (end - start), clamped to [0, 1]")],
    "Classic Exp Fog": [("f", FLOAT, "exp(-density c)")],
    "Classic Exp2 Fog": [("f", FLOAT, "exp(-(density c)^2)")],
    "Classic Fog": [("color", COLOR, "f C + (1 - f) C_fog")],
}


@dataclass
class Socket:
    name: str
    socket_type: str
    default: object
    description: str


@dataclass
class Interface:
    """A named group's interface: its description and its input and output sockets."""
    description: str
    inputs: list
    outputs: list


def interface(name: str, fn) -> Interface:
    """The interface of the group ``name`` built from the term function ``fn``."""
    params = list(inspect.signature(fn).parameters)[1:]  # skip the backend
    inputs = [Socket(p, *SYMBOLS[p]) for p in params]
    outputs = [Socket(o, t, None, d) for o, t, d in OUTPUTS[name]]
    doc = (inspect.getdoc(fn) or name).split("\n")[0]
    return Interface(description=f"{doc} (Classic Shading)", inputs=inputs, outputs=outputs)
