"""The node backend: the equation's operations emitted as shader nodes.

A value is a ``NodeValue`` (an output socket and whether it carries a vector or a scalar) or
a constant; constants are folded by ``FoldingBackend`` or written into input sockets, so no
node is made for them. ``group`` turns a term of the equation into a named ``ShaderNodeTree``
group (built once, from the same function) and instances it. Only native nodes are used, so a
saved file renders without the extension.
"""

from __future__ import annotations

from ..addon.lighting.backend import FoldingBackend, is_const, limited
from ..addon.lighting.tree_keys import CODE_FINGERPRINT
from . import group_sockets

PREFIX = "Classic:"  # the names of the nodes of a group's live values (drivers name them)
GENERATED = "classic_shading_node"  # a custom property on every node the extension makes


def generated(node) -> bool:
    """Whether ``node`` is one the extension made (regenerating replaces it; the user's
    nodes in the same tree are kept): it carries ``GENERATED``, or is named ``Classic:...``
    (every generated node of a file saved by version 0.2.0 or earlier)."""
    return node.get(GENERATED) is not None or node.name.startswith(PREFIX)


class NodeValue:
    __slots__ = ("socket", "kind")

    def __init__(self, socket, kind):
        self.socket, self.kind = socket, kind  # kind: "V" vector/colour, "S" scalar

    def __repr__(self):
        return f"NodeValue({self.socket.node.name}.{self.socket.identifier}, {self.kind})"


def kind_of(x) -> str:
    kind = getattr(x, "kind", None)  # a NodeValue, or a backend's symbolic value
    if kind is not None:
        return kind
    return "V" if isinstance(x, tuple) else "S"


def socket_by_id(sockets, identifier):
    for s in sockets:
        if s.identifier == identifier:
            return s
    raise KeyError(identifier)


def socket_by_name(sockets, name):
    for s in sockets:
        if s.name == name and s.enabled:
            return s
    for s in sockets:
        if s.name == name:
            return s
    raise KeyError(name)


class NodeBackend(FoldingBackend):
    """Builds nodes into ``tree``. ``sources`` answers light_position() and the like.

    ``TREE_TYPE`` and ``GROUP_NODE`` say which kind of tree it emits into (a subclass emits
    into Geometry Nodes, ``geometry_backend.py``); Math and Vector Math exist in both."""

    TREE_TYPE = "ShaderNodeTree"
    GROUP_NODE = "ShaderNodeGroup"
    GROUP_SUFFIX = ""  # added to a group's datablock name (both kinds live in node_groups)
    NAMED = True  # nodes named "Classic:..." (besides ``GENERATED``, which every node has)

    def __init__(self, tree, sources=None, full=False, version="", named=None):
        self.tree = tree
        # ``named`` False: Blender's own node names (a rename walks every datablock of the
        # file to fix animation paths: a cost that grew with the scene, for each node)
        self.named = self.NAMED if named is None else named
        self.sources = sources
        self.full = full
        self.version = version
        self.made = []  # nodes in creation order, for the layout
        self.depth = {}
        self.frames = []  # (frame node, the nodes made inside it)
        self._frame = None

    # --- making nodes -----------------------------------------------------------------------
    def node(self, bl_idname, label="", inputs=(), **props):
        node = self.tree.nodes.new(bl_idname)
        node[GENERATED] = 1  # (a custom property: no update of the tree)
        if self.named:
            node.name = f"{PREFIX}{label or bl_idname}"
        if label:
            node.label = label
        for key, value in props.items():
            setattr(node, key, value)
        self._wire(node, inputs)
        self.made.append(node)
        if self._frame is not None:
            self._frame[1].append(node)
        return node

    def feed(self, sock, value):
        if isinstance(value, NodeValue):
            self.tree.links.new(value.socket, sock)
        elif isinstance(value, tuple):
            value = limited(value)  # a float32 socket: never an infinity
            size = len(sock.default_value)
            sock.default_value = (tuple(value) + (1.0,))[:size] if size == 4 else value
        else:
            sock.default_value = limited(value)

    def _operation(self, idname, op, inputs, **props):
        """A (Vector) Math node of ``op``, labelled for the reader, with ``inputs`` (socket
        id, value) wired in; a None value leaves its socket unused."""
        node = self.node(idname, operation=op, **props)
        node.label = MATH_LABELS.get(op, "")
        self._wire(node, [(socket_by_id(node.inputs, key), value) for key, value in inputs
                          if value is not None])
        return node

    def _vmath(self, op, a, b=None, s=None, out="Vector"):
        node = self._operation("ShaderNodeVectorMath", op,
                               (("Vector", a), ("Vector_001", b), ("Scale", s)))
        return NodeValue(socket_by_id(node.outputs, out), "V" if out == "Vector" else "S")

    def _math(self, op, a, b=None, clamp=False, c=None):
        # (a property set re-runs the tree's update: only what differs from the default)
        node = self._operation("ShaderNodeMath", op,
                               (("Value", a), ("Value_001", b), ("Value_002", c)),
                               **({"use_clamp": True} if clamp else {}))
        return NodeValue(socket_by_id(node.outputs, "Value"), "S")

    def _wire(self, node, pairs):
        """Feed each (socket, value) of ``pairs``; the node's depth: one past its deepest
        input's."""
        depth = 0
        for sock, value in pairs:
            self.feed(sock, value)
            if isinstance(value, NodeValue):
                depth = max(depth, self.depth.get(value.socket.node.name, 0) + 1)
        self.depth[node.name] = depth

    # --- the public face for the tree builders (material_builder, fragment_nodes, ...) -----
    # (the _ methods above are the backend's own, which subclasses override)
    def math(self, op, a, b=None, clamp=False, c=None):
        """A Math node of ``op`` (one the equation's operations lack: COSINE, ARCCOSINE)."""
        return self._math(op, a, b, clamp, c)

    def vector_math(self, op, a, b=None, s=None, out="Vector"):
        """A Vector Math node of ``op`` (ABSOLUTE ...)."""
        return self._vmath(op, a, b, s, out)

    def wire(self, node, pairs):
        """Feed ``pairs`` of (input socket, value) of ``node`` (made by ``node()``); the node
        is laid out after the nodes that feed it."""
        self._wire(node, pairs)

    def place(self, node, column=0):
        """Lay ``node`` out in ``column`` (0: a source such as Geometry, fed by nothing)."""
        self.depth[node.name] = column

    def columns(self):
        """How many layout columns the nodes made so far take."""
        return max(self.depth.values(), default=0) + 1

    def _binary(self, vop, sop, a, b):
        if kind_of(a) == "V" or kind_of(b) == "V":
            return self._vmath(vop, a, b)
        return self._math(sop, a, b)

    # --- frames: one per light, labelled with its type and the terms it contributes --------
    def begin_light(self, plan):
        self.end_light()
        frame = self.tree.nodes.new("NodeFrame")
        frame[GENERATED] = 1
        if self.named:
            frame.name = f"{PREFIX}{plan.light.name} frame"
        frame.label = light_label(plan)
        frame.label_size = 14
        self._frame = (frame, [])

    def end_light(self):
        if self._frame is not None:
            self.frames.append(self._frame)
            self._frame = None

    # --- the operations ---------------------------------------------------------------------
    def _add(self, a, b):
        return self._binary("ADD", "ADD", a, b)

    def _sub(self, a, b):
        return self._binary("SUBTRACT", "SUBTRACT", a, b)

    def _mul(self, a, b):
        return self._binary("MULTIPLY", "MULTIPLY", a, b)

    def _scale(self, v, s):
        if kind_of(v) == "S":  # a scalar times a scalar
            return self._math("MULTIPLY", v, s)
        return self._vmath("SCALE", v, s=s)

    def _div(self, a, b):
        return self._math("DIVIDE", a, b)

    def _neg(self, a):
        if kind_of(a) == "V":
            return self._vmath("SCALE", a, s=-1.0)
        return self._math("MULTIPLY", a, -1.0)

    def _maximum(self, a, b):
        return self._binary("MAXIMUM", "MAXIMUM", a, b)

    def _minimum(self, a, b):
        return self._binary("MINIMUM", "MINIMUM", a, b)

    def _power(self, a, b):
        return self._math("POWER", a, b)

    def _greater(self, a, b):
        return self._math("GREATER_THAN", a, b)

    def _mul_add(self, a, b, c):
        return self._math("MULTIPLY_ADD", a, b, c=c)

    def _exp(self, a):
        return self._math("EXPONENT", a)

    def _cross(self, a, b):
        return self._vmath("CROSS_PRODUCT", a, b)

    def _not_less(self, a, b):
        return self._math("SUBTRACT", 1.0, self._math("LESS_THAN", a, b))

    def _dot(self, a, b):
        return self._vmath("DOT_PRODUCT", a, b, out="Value")

    def _length(self, a):
        return self._vmath("LENGTH", a, out="Value")

    def _normalize(self, a):
        return self._vmath("NORMALIZE", a)

    def _clamp01(self, a):
        if kind_of(a) == "S":
            return self._math("ADD", a, 0.0, clamp=True)
        return self._vmath("MINIMUM", self._vmath("MAXIMUM", a, (0.0, 0.0, 0.0)), (1.0, 1.0, 1.0))

    # --- sources: live values of the scene --------------------------------------------------
    def light_position(self, light):
        return self.sources.light_position(self, light)

    def light_direction(self, light):
        return self.sources.light_direction(self, light)

    def spot_direction(self, light):
        return self.sources.spot_direction(self, light)

    def spot_cos_cutoff(self, light):
        return self.sources.spot_cos_cutoff(self, light)

    def eye_axis(self):
        return self.sources.eye_axis(self)

    def light_sum(self, fn, *args):
        """Every light's part: one node group shared between materials of the same needs
        where the sources can (``addon/trees/light_groups.py``), else built here."""
        shared = getattr(self.sources, "shared_light_sum", None)
        if shared is None:
            return fn(self, *args)
        return shared(self, fn, *args)

    def light_part(self, fn, *args):
        """One light's share of a material: shared between materials as a node group where
        the sources can (``addon/trees/light_groups.py``), else built here."""
        shared = getattr(self.sources, "shared_light_part", None)
        if shared is None:
            return fn(self, *args)
        return shared(self, fn, *args)

    def camera_position(self):
        return self.sources.camera_position(self)

    # --- named terms as node groups ---------------------------------------------------------
    def group(self, name, fn, *args):
        if not self.full and all(is_const(a) for a in args):
            return fn(self, *args)  # folds to a constant: no node at all
        tree = ensure_group(name, fn, self.version, backend=type(self))
        node = self.node(self.GROUP_NODE, label=name)
        node.node_tree = tree
        pairs = []
        for item, value in zip(_interface_sockets(tree, "INPUT"), args):
            pairs.append((socket_by_id(node.inputs, item.identifier), value))
        self._wire(node, pairs)
        values = tuple(
            NodeValue(socket_by_id(node.outputs, item.identifier),
                      "S" if item.socket_type == "NodeSocketFloat" else "V")
            for item in _interface_sockets(tree, "OUTPUT"))
        return values[0] if len(values) == 1 else values

    # --- layout -----------------------------------------------------------------------------
    def layout(self, x0=0.0, y0=0.0, dx=220.0, dy=-170.0, also=None):
        """Left to right by dependency depth, one column per depth; each light's nodes in a
        band of rows of their own, inside their frame. ``also``: {node: location} for nodes
        placed by hand (a group's input and output).

        The locations are written in one ``foreach_set`` over the tree: a location set one
        node at a time re-runs the tree's update each time (``place_all``)."""
        self.end_light()
        framed = {n.name: i for i, (_, nodes) in enumerate(self.frames) for n in nodes}
        bands = [[n for n in self.made if framed.get(n.name) is None]] + \
            [nodes for _, nodes in self.frames]
        where = {}
        top = y0
        for band in bands:
            rows = {}
            for node in band:
                d = self.depth.get(node.name, 0)
                row = rows.get(d, 0)
                rows[d] = row + 1
                where[node.name] = (x0 + d * dx, top + row * dy)
            top += (max(rows.values(), default=0) + 1) * dy
        for frame, nodes in self.frames:
            for node in nodes:  # (framed while every one of them is at the origin, as the
                node.parent = frame  # frame is: where it is inside the frame is where it is)
        where.update({node.name: tuple(loc) for node, loc in (also or {}).items()})
        place_all(self.tree, where)


def place_all(tree, where):
    """Move the nodes named in ``where`` ({name: (x, y)}) there, all in one ``foreach_set``
    (no update of the tree: a location changes nothing it computes)."""
    nodes = tree.nodes
    flat = [0.0] * (2 * len(nodes))
    nodes.foreach_get("location", flat)
    for i, name in enumerate(nodes.keys()):
        loc = where.get(name)
        if loc is not None:
            flat[2 * i], flat[2 * i + 1] = loc
    nodes.foreach_set("location", flat)


MATH_LABELS = {
    "DOT_PRODUCT": "dot", "NORMALIZE": "normalize", "LENGTH": "length", "SCALE": "scale",
    "ADD": "+", "SUBTRACT": "-", "MULTIPLY": "x", "DIVIDE": "/", "POWER": "pow",
    "MAXIMUM": "max", "MINIMUM": "min", "GREATER_THAN": "> (f)", "LESS_THAN": "<",
    "COSINE": "cos", "MULTIPLY_ADD": "x +", "EXPONENT": "exp", "CROSS_PRODUCT": "cross",
}


def light_label(plan) -> str:
    """What a light contributes, in the equation's words: 'Spot "Key": att spot (ambient +
    diffuse + Blinn-Phong specular)'."""
    light = plan.light
    kind = {"DIRECTIONAL": "Directional", "POINT": "Point", "SPOT": "Spot"}[light.type]
    if light.source_type == "AREA":
        kind = "Area (as spot)"
    terms = [t for t, on in (("ambient", any(plan.ambient)), ("diffuse", plan.diffuse),
                             ("specular", plan.specular)) if on]
    factors = [f for f, on in (("att", plan.attenuated), ("spot", plan.cone)) if on]
    body = " + ".join(terms) or "nothing"
    return f'{kind} "{light.name}": {" ".join(factors) + " " if factors else ""}({body})'


VERSION_KEY = "classic_shading_version"


GROUP_KEY = "classic_shading_group"


def _interface_sockets(tree, in_out):
    return [i for i in tree.interface.items_tree if i.item_type == "SOCKET" and i.in_out == in_out]


def find_group(name, tree_type="ShaderNodeTree"):
    """The extension's own group for ``name`` (a user's group of the same name is not ours)."""
    import bpy

    for tree in bpy.data.node_groups:
        if tree.get(GROUP_KEY) == name and tree.bl_idname == tree_type and \
                not getattr(tree, "library", None):
            return tree
    return None


def ensure_group(name, fn, version="", backend=None):
    """The node group for term ``fn``, built from the equation if missing or outdated, in
    ``backend``'s kind of tree (a shader group by default)."""
    import bpy

    backend = backend or NodeBackend
    base, version = version, f"{version}+{CODE_FINGERPRINT}"  # other code: rebuilt
    tree = find_group(name, backend.TREE_TYPE)
    if tree is not None and tree.get(VERSION_KEY) == version:
        return tree
    if tree is None:
        tree = bpy.data.node_groups.new(name + backend.GROUP_SUFFIX, backend.TREE_TYPE)
    else:
        tree.nodes.clear()
        tree.interface.clear()
    sig = group_sockets.interface(name, fn)
    tree.description = sig.description
    for sock in sig.inputs:
        item = tree.interface.new_socket(sock.name, in_out="INPUT", socket_type=sock.socket_type)
        item.description = sock.description
        default = sock.default
        if sock.socket_type == "NodeSocketColor" and len(default) == 3:
            default = tuple(default) + (1.0,)
        item.default_value = default
    for sock in sig.outputs:
        item = tree.interface.new_socket(sock.name, in_out="OUTPUT", socket_type=sock.socket_type)
        item.description = sock.description

    inner = backend(tree, version=base)  # nested groups: the same kind and base version
    gin = tree.nodes.new("NodeGroupInput")
    gout = tree.nodes.new("NodeGroupOutput")
    inner.depth[gin.name] = 0
    args = [NodeValue(socket_by_id(gin.outputs, item.identifier),
                      "S" if sock.socket_type == "NodeSocketFloat" else "V")
            for item, sock in zip(_interface_sockets(tree, "INPUT"), sig.inputs)]
    result = fn(inner, *args)
    if len(sig.outputs) == 1:
        result = (result,)
    for item, value in zip(_interface_sockets(tree, "OUTPUT"), result):
        inner.feed(socket_by_id(gout.inputs, item.identifier), value)
    inner.layout(x0=220.0, also={gin: (0.0, 0.0), gout: (
        220.0 + (max(inner.depth.values(), default=0) + 1) * 220.0, 0.0)})
    tree[VERSION_KEY] = version
    tree[GROUP_KEY] = name
    return tree
