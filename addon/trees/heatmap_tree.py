"""The Gouraud error heatmap: |per-pixel - Gouraud| shown on the mesh, live in the node tree.

A Gouraud material with *Show Gouraud Error* gets, in place of its colour, the largest of
|per-pixel - Gouraud| over R, G and B (the per-pixel colour made by material_builder's own
``pixel_color``, the Gouraud colour the Classic Shading modifier writes, both as rendered)
divided by the material's *Error Scale* and mapped through a colour ramp: 0 black, then
blue, green, yellow, red at the scale and above. The units are the colour's own (1 = the
full range of a channel, 255 levels of an 8-bit image). Everything is plain nodes (no
driver is added beyond those of the per-pixel tree): moving a light moves the error, and a
saved file shows it without the extension, in Cycles and EEVEE.
"""

from __future__ import annotations

from ...node_groups.node_backend import NodeValue, socket_by_name

RAMP_NODE = "Gouraud error ramp"  # the node's label; its name is Classic:<label>
# (position, RGBA): the legend's stops, linear between them (at 1: the scale, and above)
RAMP = ((0.0, (0.0, 0.0, 0.0, 1.0)), (0.25, (0.0, 0.0, 1.0, 1.0)),
        (0.5, (0.0, 1.0, 0.0, 1.0)), (0.75, (1.0, 1.0, 0.0, 1.0)), (1.0, (1.0, 0.0, 0.0, 1.0)))


def shows(mat) -> bool:
    """Whether ``mat``'s tree is the heatmap: a classic Gouraud material with the toggle."""
    cs = mat.classic_shading
    return bool(cs.use and cs.mode == "GOURAUD" and cs.show_gouraud_error)


def key_of(mat) -> str:
    """What the heatmap adds to the tree's signature ('' without it: keys stay as they were)."""
    if not shows(mat):
        return ""
    return f" heatmap={float(mat.classic_shading.gouraud_error_scale)!r}"


def error_value(B, gouraud, pixel):
    """max(|pixel - gouraud|) over R, G, B: a scalar socket."""
    d = B.vector_math("ABSOLUTE", B.sub(pixel, gouraud))
    sep = B.node("ShaderNodeSeparateXYZ", label="error per channel")
    B.wire(sep, [(socket_by_name(sep.inputs, "Vector"), d)])
    x, y, z = (NodeValue(socket_by_name(sep.outputs, a), "S") for a in "XYZ")
    return B.maximum(B.maximum(x, y), z)


def ramp(B, value, scale):
    """``value / scale`` through the legend's colour ramp (a Color Ramp node, linear)."""
    node = B.node("ShaderNodeValToRGB", label=RAMP_NODE)
    r = node.color_ramp
    r.interpolation = "LINEAR"
    r.color_mode = "RGB"
    while len(r.elements) > 1:
        r.elements.remove(r.elements[-1])
    r.elements[0].position, r.elements[0].color = RAMP[0]
    for position, color in RAMP[1:]:
        r.elements.new(position).color = color
    # the factor is the ramp's one input ("Fac" in 4.x, "Factor" in 5.x)
    B.wire(node, [(node.inputs[0], B.mul(value, 1.0 / float(scale)))])
    return NodeValue(socket_by_name(node.outputs, "Color"), "V")


def heatmap(B, gouraud, pixel, scale):
    """The heatmap's colour for the Gouraud colour ``gouraud`` and the per-pixel ``pixel``."""
    return ramp(B, error_value(B, gouraud, pixel), scale)


def ramp_node(mat):
    """The material's ramp node (for the legend in the panel), or None."""
    tree = mat.node_tree
    if tree is None:
        return None
    for node in tree.nodes:
        if node.bl_idname == "ShaderNodeValToRGB" and node.label == RAMP_NODE:
            return node
    return None
