"""What a Principled BSDF's Base Color and Alpha are made of, read as OpenGL 2.1 can say it:
a product of constant factors, at most one image (the texture unit, GL_MODULATE) and at most
one colour attribute (glColor under GL_COLOR_MATERIAL).

Why a product: Blender's glTF importer (``io_scene_gltf2/blender/imp/pbrMetallicRoughness.py``
``base_color``, the same in bpy 4.2 and 5.3) writes glTF's base colour, baseColorTexture x
COLOR_0 x baseColorFactor, as a chain of Multiply nodes: a Mix (Color, Multiply, factor 1)
"Color Factor" with the factor in B, "Mix Vertex Color" (texture x COLOR_0), and for the alpha
Math Multiply nodes "Alpha Factor" and "Mix Vertex Alpha"; each node is left out where its
factor is 1 or its term absent. COLOR_0 is a Color Attribute node naming no attribute (the
render one) in 4.2, an Attribute node naming "Color" in 5.3. Any other chain of the same
nodes (in any order, through reroutes) is the same product and is read the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

COLOR, ALPHA = "Color", "Alpha"  # what is read: a colour socket (RGB) or an alpha (a float)


@dataclass(frozen=True)
class Product:
    """factor x image x attribute: ``factor`` the constants' product (RGB for a colour, one
    value for an alpha); ``image`` (Image Texture node, UV map name: "" for the active render
    map) or None; ``attribute`` (node, attribute name: "" for the render colour attribute)
    or None."""

    factor: tuple
    image: tuple | None = None
    attribute: tuple | None = None

    def times(self, other):
        """The product of two products, or None where OpenGL has one term of a kind (two
        images, two colour attributes)."""
        if other is None or (self.image and other.image) or \
                (self.attribute and other.attribute):
            return None
        return Product(tuple(a * b for a, b in zip(self.factor, other.factor)),
                       self.image or other.image, self.attribute or other.attribute)


def uv_lookup(node):
    """The UV map an Image Texture node reads (a UV Map node's; "" for plain UVs or nothing
    linked: the active render map), or None for any other coordinate (a mapping...)."""
    vector = node.inputs.get("Vector")
    if vector is None or not vector.is_linked:
        return ""
    link = vector.links[0]
    src = link.from_node
    if src.bl_idname == "ShaderNodeUVMap":
        return src.uv_map
    if src.bl_idname == "ShaderNodeTexCoord" and link.from_socket.name == "UV":
        return ""
    return None


def _constant(socket, kind):
    value = socket.default_value
    if kind == COLOR:
        return Product(tuple(float(x) for x in tuple(value)[:3]))
    return Product((float(value),))


def _multiplied(node, kind):
    """The two inputs of a Multiply node of ``kind`` (a Mix or legacy MixRGB on colours at
    factor 1, unclamped; a Math on alphas, unclamped), else None."""
    if kind == COLOR and node.bl_idname == "ShaderNodeMix":
        inputs = {s.identifier: s for s in node.inputs}
        fac = inputs["Factor_Float"]
        if node.data_type == "RGBA" and node.blend_type == "MULTIPLY" and \
                not node.clamp_result and not fac.is_linked and float(fac.default_value) == 1.0:
            return inputs["A_Color"], inputs["B_Color"]
    if kind == COLOR and node.bl_idname == "ShaderNodeMixRGB":
        fac = node.inputs["Fac"]
        if node.blend_type == "MULTIPLY" and not node.use_clamp and not fac.is_linked and \
                float(fac.default_value) == 1.0:
            return node.inputs["Color1"], node.inputs["Color2"]
    if kind == ALPHA and node.bl_idname == "ShaderNodeMath" and \
            node.operation == "MULTIPLY" and not node.use_clamp:
        return node.inputs[0], node.inputs[1]
    return None


def product(socket, kind=COLOR, depth=16):
    """``socket``'s value as a ``Product`` (``kind``: COLOR for Base Color, ALPHA for Alpha),
    or None where something else feeds it (another node, a muted one, a mapped image)."""
    if socket is None:
        return None
    if not socket.is_linked:
        return _constant(socket, kind)
    link = socket.links[0]
    node, out = link.from_node, link.from_socket
    if node.mute or depth <= 0:
        return None
    one = Product((1.0, 1.0, 1.0) if kind == COLOR else (1.0,))
    if node.bl_idname == "NodeReroute":
        return product(node.inputs[0], kind, depth - 1)
    if node.bl_idname == "ShaderNodeTexImage" and out.name == kind and node.image is not None:
        uv_map = uv_lookup(node)
        return None if uv_map is None else Product(one.factor, image=(node, uv_map))
    if out.name == kind and (node.bl_idname == "ShaderNodeVertexColor" or (
            node.bl_idname == "ShaderNodeAttribute" and node.attribute_type == "GEOMETRY")):
        name = node.layer_name if node.bl_idname == "ShaderNodeVertexColor" else \
            node.attribute_name
        return Product(one.factor, attribute=(node, name))
    inputs = _multiplied(node, kind)
    if inputs is None:
        return None
    first = product(inputs[0], kind, depth - 1)
    return None if first is None else first.times(product(inputs[1], kind, depth - 1))


def describe(p, kind=COLOR):
    """The product in words, for the conversion's messages."""
    words = []
    if p.image:
        words.append(f"the image {p.image[0].image.name!r}" + ("'s alpha" if kind == ALPHA
                                                                 else ""))
    if p.attribute:
        name = f"the colour attribute {p.attribute[1]!r}" if p.attribute[1] else \
            "the render colour attribute"
        words.append(name + ("'s alpha" if kind == ALPHA else ""))
    if any(f != 1.0 for f in p.factor) or not words:
        words.append(", ".join(f"{f:g}" for f in p.factor) if kind == COLOR
                     and len(set(p.factor)) > 1 else f"{p.factor[0]:g}")
    return " x ".join(w if "," not in w else f"({w})" for w in words)


def _meshes_of(mat):
    import bpy

    found = {}
    for obj in bpy.data.objects:
        if obj.type == "MESH" and any(s.material == mat for s in obj.material_slots):
            found[obj.data.name] = obj.data
    return [found[k] for k in sorted(found)]


def render_attribute(mat, name):
    """(the colour attribute ``name`` is on the meshes drawn with ``mat``, None) -- "" (a
    Color Attribute node naming none) is each mesh's render colour attribute, which must be
    the same one -- or (None, why not) where a mesh lacks it or cannot give a vertex colour."""
    from types import SimpleNamespace

    from .gather import _mesh_attribute_problem

    meshes = _meshes_of(mat)
    if not name:
        names = sorted({m.color_attributes.default_color_name or "" for m in meshes})
        if len(names) != 1 or not names[0]:
            return None, ("names no attribute (the render one), and the meshes drawn with the "
                          "material render " + (", ".join(repr(n) for n in names if n) or
                                                "none") + ": colour material names one")
        name = names[0]
    for mesh in meshes:
        problem = _mesh_attribute_problem(mesh, SimpleNamespace(attribute=name))
        if problem is not None:
            return None, f"{name!r} {problem[1]} on the mesh {mesh.name!r}"
    return name, None
