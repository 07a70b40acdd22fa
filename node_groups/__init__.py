"""Blender's node trees from the equation (bpy): the node backend (node_backend.py, shader
nodes; geometry_backend.py, Geometry Nodes), the named node groups users see in the shader
editor (this module's TERMS, their sockets in group_sockets.py).

Every group is built from the equation's own term functions (``addon/lighting/equation.py``),
so a group can never disagree with the numpy backend about the model.
"""

from ..addon.lighting import equation

# The groups a user can add by hand (Add > Group), with the term each is built from.
TERMS = {
    "Classic Ambient": equation.ambient_term,
    "Classic Diffuse": equation.diffuse_term,
    "Classic Phong Specular": equation.phong_specular,
    "Classic Blinn-Phong Specular": equation.blinn_phong_specular,
    "Classic Front Facing": equation.front_facing_gate,
    "Classic Directional Light": equation.directional_light,
    "Classic Point Light": equation.point_light,
    "Classic Spot Light": equation.spot_light,
    "Classic Light Vector": equation.light_vector,
    "Classic Attenuation": equation.attenuation,
    "Classic Spot Factor": equation.spot_factor,
    "Classic Sharp Blinn-Phong Specular": equation.sharp_blinn_phong_specular,
    "Classic Sharp Phong Specular": equation.sharp_phong_specular,
    "Classic Sharp Spot Factor": equation.sharp_spot_factor,
    "Classic Shading": equation.light_contribution,
    "Classic Texture Modulate": equation.texture_modulate,
    "Classic Texture Decal": equation.texture_decal,
    "Classic Texture Blend": equation.texture_blend,
    "Classic Texture Add": equation.texture_add,
    "Classic Linear Fog": equation.fog_linear,
    "Classic Exp Fog": equation.fog_exp,
    "Classic Exp2 Fog": equation.fog_exp2,
    "Classic Fog": equation.fog_blend,
}


def ensure_all(version):
    """Make every named group (for wiring by hand); returns them by name."""
    from .node_backend import ensure_group

    return {name: ensure_group(name, fn, version) for name, fn in TERMS.items()}
