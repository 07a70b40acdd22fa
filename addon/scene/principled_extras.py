"""What a Principled BSDF holds beyond the classic colours, read for the conversion: its
Alpha, as the alpha test or blending (version 3 of the format), and every input OpenGL 2.1
has no term for, named once with what is kept instead (issue 23: nothing dropped in
silence). ``convert.py`` calls these; the words and the table of inputs are
``lighting/conversion.py``'s.
"""

from __future__ import annotations

from ...node_groups.node_backend import generated
from ..lighting.conversion import LEFT_OUT
from .base_color import ALPHA, Product, describe, product, render_attribute


def user_nodes(tree, idname):
    """The user's nodes of type ``idname`` in ``tree`` (not the extension's own)."""
    return [n for n in tree.nodes if n.bl_idname == idname and not generated(n)]


def source_of(socket, depth=4):
    """What feeds a linked ``socket``, in words: its node, and the first image upstream
    (a normal map's, a channel of a metallic-roughness texture)."""
    node = socket.links[0].from_node
    what = f"{node.bl_label or node.bl_idname} {node.name!r}" if node.name != node.bl_label \
        else node.bl_label
    seen, queue = set(), [(node, 0)]
    while queue:
        n, d = queue.pop(0)
        if n.name in seen:
            continue
        seen.add(n.name)
        image = getattr(n, "image", None) if n.bl_idname == "ShaderNodeTexImage" else None
        if image is not None:
            return f"the image {image.name!r}" if n is node else \
                f"{what}, of the image {image.name!r}"
        if d < depth:
            queue += [(link.from_node, d + 1) for i in n.inputs if i.is_linked for link in i.links]
    return what


def left_out(mat, node, warnings):
    """Name, once each, what OpenGL 2.1 has no term for: the Principled inputs of
    ``conversion.LEFT_OUT`` that do something (linked, or a weight above 0), the material
    output's displacement and volume, and glTF's ambient occlusion map."""
    for name, what, kept in LEFT_OUT:
        socket = node.inputs.get(name)
        if socket is None:
            continue
        if socket.is_linked:
            warnings.append(f"{mat.name}: {node.name}'s {name} is {source_of(socket)}: {what} "
                            f"has no OpenGL 2.1 term; kept instead: {kept}")
        elif socket.type == "VALUE" and float(socket.default_value) > 0.0:
            warnings.append(f"{mat.name}: {node.name}'s {name} {float(socket.default_value):g}: "
                            f"{what} has no OpenGL 2.1 term; kept instead: {kept}")
    tree = mat.node_tree
    for out in user_nodes(tree, "ShaderNodeOutputMaterial"):
        for name, what, kept in (("Displacement", "displacement", "the mesh as it is"),
                                 ("Volume", "a volume (absorption, scattering)",
                                  "the surface alone")):
            socket = out.inputs.get(name)
            if socket is not None and socket.is_linked:
                warnings.append(f"{mat.name}: {out.name}'s {name} is {source_of(socket)}: "
                                f"{what} has no OpenGL 2.1 term; kept instead: {kept}")
    for group in user_nodes(tree, "ShaderNodeGroup"):
        socket = group.inputs.get("Occlusion")
        if group.node_tree is not None and group.node_tree.name.startswith("glTF") and \
                socket is not None and socket.is_linked:
            warnings.append(f"{mat.name}: {group.name}'s Occlusion is {source_of(socket)}: an "
                            "ambient occlusion map has no OpenGL 2.1 term; kept instead: the "
                            "ambient term, unoccluded")


# --- alpha (version 3): the Principled's Alpha as the alpha test or blending ----------------

_CLIPS = {"GREATER_THAN": "GREATER", "LESS_THAN": "LESS"}


def _math(socket, *operations):
    """The Math node of one of ``operations`` feeding ``socket`` (from its Value output)."""
    if socket is None or not socket.is_linked:
        return None
    node = socket.links[0].from_node
    if node.bl_idname == "ShaderNodeMath" and node.operation in operations and \
            not node.use_clamp:
        return node
    return None


def alpha_clip(socket):
    """(func, ref, inner socket, how) where ``socket`` (the Principled's Alpha) is a clip of
    ``inner``: 1 - (x < c) (glTF's alpha mode MASK, as Blender's importer builds it) is
    GEQUAL c; x > c GREATER c; x < c LESS c; round(x) GEQUAL 0.5 (x in [0, 1]). Else None."""
    minus = _math(socket, "SUBTRACT")
    if minus is not None and not minus.inputs[0].is_linked and \
            float(minus.inputs[0].default_value) == 1.0:
        less = _math(minus.inputs[1], "LESS_THAN")
        if less is not None and not less.inputs[1].is_linked:
            return "GEQUAL", float(less.inputs[1].default_value), less.inputs[0], \
                "1 - (alpha < cutoff), glTF's alpha mode MASK"
    node = _math(socket, "GREATER_THAN", "LESS_THAN")
    if node is not None and not node.inputs[1].is_linked:
        how = f"a Math {node.operation.replace('_', ' ').title()}"
        if node.operation == "GREATER_THAN":
            how += ", as Blender 4.2 versions a legacy Blend Mode Alpha Clip"
        return _CLIPS[node.operation], float(node.inputs[1].default_value), node.inputs[0], how
    node = _math(socket, "ROUND")
    if node is not None:
        return "GEQUAL", 0.5, node.inputs[0], "a Math Round"
    return None


def principled_alpha(mat, node, textured, warnings, vertex=None):
    """(diffuse alpha, the classic alpha settings, whether the texture is RGBA) of the
    Principled ``node``'s Alpha: the alpha test where it is clipped (``alpha_clip``: glTF's
    MASK; the Greater Than Blender 4.2 makes of a legacy Blend Mode Alpha Clip, whose
    ``blend_method`` CLIP a 4.2+ material cannot hold any more), blending where it is below 1
    (the Blended or Dithered render method alike: EEVEE dithers what Cycles blends), off
    where it is 1. What is clipped or blended is a product (``base_color.product``) of
    values, the Base Color image's alpha (one texture per draw call: MODULATE's alpha x the
    texel's) and the alpha of ``vertex``, the colour attribute colour material takes from
    the Base Color (the lit alpha is then its, GL_DIFFUSE's). A constant factor goes into
    the diffuse alpha, or under colour material into the alpha test's reference (alpha x f
    >= c is alpha >= c / f); blending has nowhere to put it then, and says so."""
    off = {"test": False, "blend": False}
    socket = node.inputs.get("Alpha")
    if socket is None:
        return 1.0, off, False
    clip = alpha_clip(socket)
    source = product(clip[2] if clip else socket, ALPHA)
    say = (lambda text: warnings.append(f"{mat.name}: {node.name}'s Alpha {text}")) \
        if warnings is not None else (lambda text: None)
    if source is None:
        say(f"is {source_of(socket)}: not a value, the Base Color image's alpha or its colour "
            f"attribute's alpha; its own value {float(socket.default_value):g} is used")
        source, clip = Product((float(socket.default_value),)), None
    if source.image and (textured is None or textured[0].image != source.image[0].image):
        say(f"is the alpha of the image {source.image[0].image.name!r}, which is not the Base "
            "Color's image: a draw call has one texture in OpenGL 2.1; left out (opaque)")
        return 1.0, off, False
    if source.attribute and (vertex is None or
                             render_attribute(mat, source.attribute[1])[0] != vertex):
        say(f"is {describe(Product((1.0,), attribute=source.attribute), ALPHA)}, which is "
            "not a colour material of the diffuse colour taken from the Base Color: OpenGL "
            "2.1's lit alpha is the diffuse colour's; left out (opaque)")
        return 1.0, off, False
    rgba, factor, what = bool(source.image), source.factor[0], describe(source, ALPHA)
    varies = bool(source.image or source.attribute)
    if clip is None and not varies and factor >= 1.0:
        return 1.0, off, False
    notes = []
    if vertex is not None and factor != 1.0:
        notes.append(f"under colour material the lit alpha is the colour attribute {vertex!r}'s"
                     f" (GL_DIFFUSE's): the factor {factor:g} on it is left out")
    elif vertex is not None and not source.attribute:
        notes.append(f"under colour material the lit alpha is the colour attribute {vertex!r}'s"
                     " (GL_DIFFUSE's)")
    elif factor != 1.0:
        notes.append(f"diffuse alpha {factor:g}")
    if clip is not None:
        func, ref, _, how = clip
        if vertex is not None and source.attribute and factor > 0.0:
            ref = ref / factor  # alpha x f >= c where alpha >= c / f
            notes[:] = [f"the factor {factor:g} folded into the reference ({clip[1]:g} / "
                        f"{factor:g})" + (", clamped to 1 as glAlphaFunc does: an alpha of "
                                          "exactly 1 may fall the other way" if ref > 1.0
                                          else "")] if factor != 1.0 else []
        say(f"is {what} clipped ({how}): kept as the alpha test {func} {min(ref, 1.0):g}"
            + (", the texture RGBA (MODULATE: alpha x the texel's)" if rgba else "")
            + "".join(f"; {n}" for n in notes))
        return factor, {"test": True, "func": func, "ref": min(max(ref, 0.0), 1.0),
                        "blend": False}, rgba
    method = getattr(mat, "surface_render_method", "DITHERED")
    say(f"is {what} (render method {method.title()}): kept as blending (glBlendFunc(SRC_ALPHA, "
        "ONE_MINUS_SRC_ALPHA))" + (", the texture RGBA" if rgba else "")
        + "".join(f", {n}" if n.startswith("diffuse") else f"; {n}" for n in notes))
    return factor, dict(off, blend=True), rgba
