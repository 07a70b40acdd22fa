"""Generating a classic material's node tree from the equation, through the node backend.

The scene's live values reach the tree through drivers of the built-in Sum kind, with
Transform and Single Property variables: no Python expression, so a saved file follows a
moving light with the extension absent and auto-exec off. Classic colours and coefficients
are constants in the tree; changing them regenerates it (``live.request_rebuild``).
Only nodes named ``Classic:...`` are the extension's: regenerating keeps the user's nodes.
"""

from __future__ import annotations

from dataclasses import replace

from ...node_groups.node_backend import (
    PREFIX,
    NodeBackend,
    NodeValue,
    generated,
    socket_by_id,
    socket_by_name,
)
from ..lighting.equation import Surface, finish, lit_color
from ..lighting.state import SEPARATE_SPECULAR_COLOR
from ..lighting.tree_keys import FLOAT, VECTOR
from ..scene import attributes
from . import fragment_nodes, heatmap_tree, light_groups


def remove_generated(tree):
    """Remove the extension's nodes and their drivers; the user's nodes stay. A tree of only
    the extension's nodes is cleared at once (each removal re-checks the whole tree)."""
    nodes = tree.nodes
    ours = [node for node in nodes if generated(node)]
    anim = tree.animation_data
    if anim is not None:
        paths = tuple(f'nodes["{node.name}"]' for node in ours) + (f'nodes["{PREFIX}',)
        for fcurve in list(anim.drivers):
            if fcurve.data_path.startswith(paths):
                anim.drivers.remove(fcurve)
    if len(ours) == len(nodes):
        nodes.clear()
        return
    for node in ours:
        nodes.remove(node)


GOURAUD_LABEL = "Gouraud colours: the Classic Shading modifier (see this note)"
GOURAUD_NOTE = (
    "Gouraud shading: the colours are lit per vertex by the 'Classic Shading' Geometry Nodes "
    "modifier, last in each object's stack, into the colour attribute "
    "'classic_shading_gouraud'; this tree only interpolates them.\n"
    "The modifier reads the object, the lights and the camera live: animation, modifiers "
    "before it (Subdivision, armatures, shape keys) and a farm without the extension or with "
    "auto-run off follow by themselves. A change of a classic setting (colours, shininess, "
    "modes) needs the extension, which rebuilds the modifier.\n"
    "On Blender 4.2, split or custom normals are baked by the extension into the mesh "
    "instead: without it those stay as last baked.\n")
NOTE_TEXT = "Classic Shading - Gouraud.txt"


def _note_text():
    import bpy

    text = bpy.data.texts.get(NOTE_TEXT)
    if text is None:
        text = bpy.data.texts.new(NOTE_TEXT)
    if text.as_string() != GOURAUD_NOTE:
        text.from_string(GOURAUD_NOTE)
    return text


def _attribute(B, name, output="Vector", label=""):
    node = B.node("ShaderNodeAttribute", label=label or name, attribute_type="GEOMETRY",
                  attribute_name=name)
    B.place(node)
    return NodeValue(socket_by_name(node.outputs, output), "V")


def _to_world(B, value, kind, label):
    node = B.node("ShaderNodeVectorTransform", label=label, vector_type=kind,
                  convert_from="OBJECT", convert_to="WORLD")
    B.wire(node, [(socket_by_name(node.inputs, "Vector"), value)])
    return NodeValue(socket_by_name(node.outputs, "Vector"), "V")


def _backfacing(B):
    geo = B.node("ShaderNodeNewGeometry", label="Geometry")
    B.place(geo)
    return NodeValue(socket_by_name(geo.outputs, "Backfacing"), "S")


def _attribute_normal_surface(B, two_side):
    """Per-pixel: the normals OpenGL would interpolate, stored per vertex or corner (object
    space, ``attributes.NORMAL``: Blender's own corner normals exactly, custom ones included, or a
    recomputed recipe's; the modifier or the numpy bake writes them), interpolated, to world,
    normalized; not the renderer's shading normal (packed: 16-bit in Cycles 5.x, 10-bit in
    EEVEE; on some imported meshes not the corner normal at all). Where nothing is stored
    (a curve, a text, a linked object) the renderer's normal, turned to the front."""
    geo = B.node("ShaderNodeNewGeometry", label="Geometry")
    B.place(geo)
    backfacing = NodeValue(socket_by_name(geo.outputs, "Backfacing"), "S")
    raw = _attribute(B, attributes.NORMAL, label="vertex normal")
    have = B.greater(B.length(raw), 1e-6)  # 0 or 1: the sum below picks one exactly
    lack = B.mul_add(have, -1.0, 1.0)
    # (a zero vector never reaches the transform: Cycles normalizes a NORMAL's, into NaN)
    stored = B.normalize(_to_world(B, B.add(raw, B.scale((0.0, 0.0, 1.0), lack)), "NORMAL",
                                   "normal to world"))
    # (Blender turns its normal to the viewer on back faces: turned back, as stored ones are)
    renderer = B.scale(NodeValue(socket_by_name(geo.outputs, "Normal"), "V"),
                       B.mul_add(backfacing, -2.0, 1.0))
    n = B.add(B.scale(stored, have), B.scale(renderer, lack))
    return Surface(P=NodeValue(socket_by_name(geo.outputs, "Position"), "V"), n=n,
                   v=NodeValue(socket_by_name(geo.outputs, "Incoming"), "V"),
                   backfacing=backfacing if two_side else None)


SURFACE_OUTPUTS = [("P", VECTOR), ("n", VECTOR), ("v", VECTOR), ("backfacing", FLOAT)]
SURFACE_DESCRIPTIONS = {
    "P": "Shaded point, world space",
    "n": "Unit normal OpenGL interpolates (the stored corner normal, to world, front face)",
    "v": "Unit vector from the point towards the viewer (the ray's)",
    "backfacing": "1 where the viewer sees the back face",
}


def _pixel_surface(B, groups, two_side):
    """Per-pixel's surface (``_attribute_normal_surface``) from ``Classic Surface``, a group
    every material shares: one node of a material's tree, not a dozen, made once."""
    def make(inner):
        made = _attribute_normal_surface(inner, True)
        return [made.P, made.n, made.v, made.backfacing]

    tree = groups.made_of(
        "surface|per-pixel", "Classic Surface", SURFACE_OUTPUTS, make,
        "What a per-pixel material reads of the shaded point: its position, the normal "
        "OpenGL would interpolate, the direction to the viewer (Classic Shading)",
        SURFACE_DESCRIPTIONS)
    node = B.node("ShaderNodeGroup", label="Classic Surface")
    node.node_tree = tree
    B.place(node, 0)
    out = {o.name: NodeValue(o, "S" if o.name == "backfacing" else "V") for o in node.outputs}
    return Surface(P=out["P"], n=out["n"], v=out["v"],
                   backfacing=out["backfacing"] if two_side else None)


def _flat_surface(B, sources, two_side, local_viewer):
    """Flat: the polygon's lighting point and normal (face attributes), lit live."""
    P = _to_world(B, _attribute(B, attributes.FACE_POINT, label="face point"), "POINT",
                  "face point to world")
    n = B.normalize(_to_world(B, _attribute(B, attributes.FACE_NORMAL, label="face normal"),
                              "NORMAL", "face normal to world"))
    def v():  # made only if a term uses it
        if local_viewer and sources.gathered.camera_object is not None:
            return B.normalize(B.sub(sources.camera_position(B), P))
        return (0.0, 0.0, 1.0)
    return Surface(P=P, n=n, v=v, backfacing=_backfacing(B) if two_side else None)


def _gouraud_color(B, state, material=None, fragment=None):
    """Gouraud: the baked colours, interpolated by the renderer; back colours on back faces
    under two-sided lighting; then per fragment the texture, the separate specular colour
    (the colour sum) and fog (``equation.finish``)."""
    lm = state.light_model
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR
    front = _attribute(B, attributes.GOURAUD, "Color", "Gouraud colour")
    spec = _attribute(B, attributes.GOURAUD_SPECULAR, "Color", "Gouraud specular") \
        if separate else None
    if lm.two_side:
        bf = _backfacing(B)
        back = _attribute(B, attributes.GOURAUD_BACK, "Color", "Gouraud back colour")
        front = B.add(front, B.scale(B.sub(back, front), bf))
        if separate:
            bspec = _attribute(B, attributes.GOURAUD_BACK_SPECULAR, "Color",
                               "Gouraud back specular")
            spec = B.add(spec, B.scale(B.sub(bspec, spec), bf))
    if material is not None and (material.texture is not None or fragment.distance is not None):
        return finish(B, front, spec, lm.clamp, texture=material.texture, fragment=fragment,
                      fog=state.fog, clamped=True)
    if spec is None:
        return front
    color = B.add(front, spec)
    return B.clamp01(color) if lm.clamp else color


def _color_material(B, material, surface):
    """glColorMaterial: the colour attribute interpolated per pixel, or flat's face colour."""
    if material.color_material is None:
        return
    if material.mode == "FLAT":
        surface.color = fragment_nodes.face_color(B)
    else:
        surface.color = fragment_nodes.vertex_color(B, material.color_material.attribute)


def pixel_color(B, sources, state, material, mat, full=False, fragment=None):
    """The colour lit in the tree (per-pixel and flat): the material's surface (colour
    material included), lit by the lights that reach ``mat``'s objects, then finished per
    fragment (texture, colour sum, fog: ``fragment``)."""
    two_side = state.light_model.two_side
    if material.mode == "FLAT":
        surface = _flat_surface(B, sources, two_side, state.light_model.local_viewer)
    else:
        surface = _pixel_surface(B, sources.groups, two_side)
    _color_material(B, material, surface)
    lights, switches = fragment_nodes.light_switches(
        B, state, mat.name, fragment_nodes.users(mat) if state.objects else [])
    return lit_color(B, state, material, surface, full=full, fragment=fragment,
                     lights=lights, switches=switches)


def _over_what_is_behind(B, emission, covered):
    """Emission mixed with a Transparent BSDF by ``covered`` (0 where the alpha test fails,
    the alpha where blended): the renderer sees what is behind through the rest, as
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA) composites it."""
    clear = B.node("ShaderNodeBsdfTransparent", label="Classic Behind")
    socket_by_name(clear.inputs, "Color").default_value = (1.0, 1.0, 1.0, 1.0)
    mix = B.node("ShaderNodeMixShader", label="Classic Alpha")
    B.wire(mix, [(socket_by_id(mix.inputs, "Fac"), covered),  # (named Factor in 5.x)
                 (socket_by_id(mix.inputs, "Shader"),
                  NodeValue(socket_by_name(clear.outputs, "BSDF"), "V")),
                 (socket_by_id(mix.inputs, "Shader_001"), emission)])
    return NodeValue(socket_by_name(mix.outputs, "Shader"), "V")


def build_material_tree(mat, gathered, version, full=False, groups=None):
    """(Re)generate ``mat``'s classic tree for the gathered state; returns the node count.

    Each light's share and the camera come from node groups the materials share
    (``light_groups.py``; ``groups``: the registry of this update, made when None)."""
    if mat.node_tree is None:
        mat.use_nodes = True
    tree = mat.node_tree
    remove_generated(tree)
    state = gathered.state
    material = state.material(mat.name)
    groups = groups or light_groups.SharedGroups(gathered, version)
    sources = light_groups.MaterialSources(groups)
    # (the user's nodes kept beside, told apart by ``GENERATED``; not renamed: see NAMED)
    B = NodeBackend(tree, sources=sources, full=full, version=version, named=False)
    if material.mode == "GOURAUD" and heatmap_tree.shows(mat):
        # |per-pixel - Gouraud| of the lighting alone (addon/trees/heatmap_tree.py): no texture, fog
        pixel = replace(material, mode="PIXEL", vertex_normals="BLENDER", texture=None)
        color = heatmap_tree.heatmap(B, _gouraud_color(B, state),
                                     pixel_color(B, sources, state, pixel, mat, full),
                                     mat.classic_shading.gouraud_error_scale)
    elif material.mode == "GOURAUD":
        fragment = fragment_nodes.fragment(B, state, material, mat)
        color = _gouraud_color(B, state, material, fragment)
    else:
        fragment = fragment_nodes.fragment(B, state, material, mat)
        color = pixel_color(B, sources, state, material, mat, full, fragment)
    covered = 1.0  # the heatmap shows the lighting alone
    if not (material.mode == "GOURAUD" and heatmap_tree.shows(mat)):
        covered = fragment_nodes.coverage(B, material, fragment)
    fragment_nodes.set_render_method(mat, material)
    if material.mode == "GOURAUD":
        note = B.node("NodeFrame", label=GOURAUD_LABEL)
        note.label_size = 12
        note.text = _note_text()
        note.shrink = False
        note.width, note.height = 420.0, 160.0

    emission = B.node("ShaderNodeEmission", label="Classic Emission")
    B.wire(emission, [(socket_by_name(emission.inputs, "Color"), color)])
    strength = socket_by_name(emission.inputs, "Strength")
    if strength.default_value != 1.0:  # (Blender's default: a set is a tree update)
        strength.default_value = 1.0
    surface = NodeValue(socket_by_name(emission.outputs, "Emission"), "V")
    if covered != 1.0:  # alpha: the fragment over what is behind it, by its coverage
        surface = _over_what_is_behind(B, surface, covered)
    output = B.node("ShaderNodeOutputMaterial", label="Classic Output", target="ALL")
    B.wire(output, [(socket_by_name(output.inputs, "Surface"), surface)])
    for node in tree.nodes:
        if node.bl_idname == "ShaderNodeOutputMaterial" and node != output:
            node.is_active_output = False
    output.is_active_output = True
    B.layout(x0=-200.0 * B.columns(), y0=300.0)
    return len(B.made)
