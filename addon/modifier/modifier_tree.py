"""The Classic Shading modifier's node tree: the equation emitted into Geometry Nodes.

One tree per object (``shading_modifier.py`` decides what it holds and installs it): Group
Input -> one Store Named Attribute per attribute the numpy bake (``bake.py``) defines, under
the same names, so the material trees read them unchanged -> Group Output.

- Gouraud: ``equation.shade`` on the evaluated mesh's positions and normals, in world space
  relative to the camera (as the numpy bake lights them: float32 keeps its digits near the
  viewer), clamped to [0, 1] before interpolation (or kept inside +-CONST_LIMIT, HDR); the
  back colour (two-sided) and the secondary colour (separate specular) beside it.
- Flat: each polygon's lighting point and normal (object space): the polygon's centre and
  facet normal (from its positions, whatever the custom normals), or the provoking vertex
  (the polygon's last corner) and its normal.
- Per-pixel: the normals its tree interpolates (object space), Blender's own corner normals
  exactly (not the renderer's packed shading normal) or a recomputed recipe's.
- The vertex normals: Blender's own, or the course's recipes (average, area, angle) as
  ``mesh_geometry`` defines them, computed in the tree.

Colours and classic settings are constants of the tree; the object's, the lights' and the
camera's transforms are read live (Self Object, Object Info, Active Camera, Transform
Direction; the normal through the inverse transpose) and the spot size through a Sum driver
(it is light data), so the tree follows animation and any modifier before it, and works in a
saved file opened without the extension and with auto-exec off.

Each light's part of a Gouraud colour is a Geometry Nodes group made once per light and kind
of material, every light's part summed in one group that the trees of the same needs share
(``GeometryGroups``), so that a tree is a handful of nodes whatever the number of lights.
Inside a group every node is inline and rewritten to as few and as cheap passes over the mesh
as the equation allows (``geometry_backend.py``): Geometry Nodes inlines groups when it
evaluates, but those rewrites cannot cross a group's boundary (term groups evaluated about
twice as slowly: 0.201 s against 0.099 s, 8 lights, 1M points, bpy 4.2).
"""

from __future__ import annotations

from ...node_groups.geometry_backend import GeometryNodeBackend
from ...node_groups.node_backend import NodeValue, socket_by_name
from ..lighting.equation import (
    BOUND_ROOM,
    CONST_LIMIT,
    Surface,
    _below,
    alpha_from_vertex,
    color_bounds,
    hdr_limit,
    light_part,
    light_sum,
    rgb,
    shade,
)
from ..lighting.state import SEPARATE_SPECULAR_COLOR
from ..lighting.tree_keys import (
    CODE_FINGERPRINT,
    COLOR,
    FLOAT,
    LIVE_LIGHT_KEYS,
    VECTOR,
    fields_of,
    identity,
    inputs_of,
)
from ..scene import attributes
from ..scene.instance_sources import REALIZE_KEY, REALIZED, REALIZED_DOMAIN
from ..trees import light_groups
from ..trees.driven_sources import DrivenSources
from ..trees.fragment_nodes import FACE_COLOR


class GeometrySources(DrivenSources):
    """Live values inside the modifier: transforms from Object Info nodes, positions relative
    to the camera (the origin), the spot size from a driver (it is light data)."""

    def __init__(self, gathered, normals_domain, gouraud_domain=None):
        super().__init__(gathered)
        self.normals_domain = normals_domain
        self.gouraud_domain = gouraud_domain  # where surface() is evaluated (Gouraud's store)

    def _info(self, B, obj, label, key):
        def make():
            node = B.node("GeometryNodeObjectInfo", label=label, transform_space="ORIGINAL")
            if obj is None:  # the modifier's own object, or the active camera
                src = B.node("GeometryNodeSelfObject" if key == "self" else
                             "GeometryNodeInputActiveCamera", label=key)
                B.place(src, 0)
                B.tree.links.new(src.outputs[0], socket_by_name(node.inputs, "Object"))
            else:
                socket_by_name(node.inputs, "Object").default_value = obj
            B.place(node, 1)
            return node
        return self._once(("info", key), make)

    def _location(self, B, node):
        return NodeValue(socket_by_name(node.outputs, "Location"), "V")

    def _matrix(self, node):
        return NodeValue(socket_by_name(node.outputs, "Transform"), "M")

    def transform_direction(self, B, matrix, vector, label=""):
        node = B.node("FunctionNodeTransformDirection", label=label)
        B.wire(node, [(socket_by_name(node.inputs, "Direction"), vector),
                       (socket_by_name(node.inputs, "Transform"), matrix)])
        return NodeValue(socket_by_name(node.outputs, "Direction"), "V")

    def self_info(self, B):
        return self._info(B, None, "object", "self")

    def origin(self, B):
        """Where positions start: the camera, as in the numpy bake (else the object)."""
        if self.gathered.camera_object is None:
            return self._location(B, self.self_info(B))
        return self._location(B, self._info(B, None, "camera", "camera"))

    def position(self, B):
        """P: world space, relative to the origin (the camera)."""
        def make():
            pos = B.node("GeometryNodeInputPosition", label="Position")
            B.place(pos, 0)
            info = self.self_info(B)
            P = NodeValue(socket_by_name(pos.outputs, "Position"), "V")
            # R p + (t - origin), R p as the matrix's columns (``linear``)
            return B.add(self.linear(B, self._matrix(info), P, "position"),
                         B.sub(self._location(B, info), self.origin(B)))
        return self._once(("P",), make)

    def linear(self, B, matrix, field, label):
        """``matrix``'s 3x3 part times a vector field, as x c0 + y c1 + z c2 (the order of
        Blender's own product): the columns are single values, computed once, not per
        point. Per million points on bpy 4.2 this costs about 7 ms (Separate XYZ, three
        Scales, two Adds), a Transform Direction of the field 28 ms, a Transform Point 17."""
        sep = B.node("ShaderNodeSeparateXYZ", label=f"{label} x, y, z")
        B.wire(sep, [(sep.inputs[0], field)])
        total = None
        for i, axis in enumerate("XYZ"):
            column = self.transform_direction(B, matrix, tuple(float(i == k) for k in range(3)),
                                              f"{label} column {axis}")
            term = B.scale(column, NodeValue(sep.outputs[i], "S"))
            total = term if total is None else B.add(total, term)
        return total

    def normal_matrix(self, B):
        def make():
            inv = B.node("FunctionNodeInvertMatrix", label="inverse")
            B.wire(inv, [(socket_by_name(inv.inputs, "Matrix"),
                           self._matrix(self.self_info(B)))])
            tr = B.node("FunctionNodeTransposeMatrix", label="normal matrix")
            B.wire(tr, [(socket_by_name(tr.inputs, "Matrix"),
                          NodeValue(socket_by_name(inv.outputs, "Matrix"), "M"))])
            return NodeValue(socket_by_name(tr.outputs, "Matrix"), "M")
        return self._once(("normal matrix",), make)

    def object_normal(self, B, method):
        """The unit object-space vertex normal by ``method`` (vertex_normal_field)."""
        return self._once(("normal", method),
                          lambda: vertex_normal_field(B, method, self.normals_domain))

    def surface(self, B, method="BLENDER"):
        """P (world, relative to the origin) and the unit world normal n by ``method``,
        evaluated on the Gouraud colours' domain."""
        def make():
            if method == "BLENDER" and self.gouraud_domain == self.normals_domain:
                normal = self._once(("own normal",), lambda: normal_field(
                    B, self.normals_domain, on=self.gouraud_domain))
            else:
                normal = self.object_normal(B, method)
            n = B.normalize(self.linear(B, self.normal_matrix(B), normal, "normal"))
            return self.position(B), n
        return self._once(("surface", method), make)

    def light_position(self, B, light):
        return self._once(("pos", light.name), lambda: B.sub(self._location(
            B, self._info(B, self._obj(light), light.name, light.name)), self.origin(B)))

    def _z(self, B, light):
        info = self._info(B, self._obj(light), light.name, light.name)
        return self._once(("z", light.name), lambda: self.transform_direction(
            B, self._matrix(info), (0.0, 0.0, 1.0), f"{light.name} +Z"))

    def light_direction(self, B, light):
        return self._z(B, light)

    def spot_direction(self, B, light):
        return self._once(("spot", light.name),
                          lambda: B.neg(B.normalize(self._z(B, light))))

    def eye_axis(self, B):
        if self.gathered.camera_object is None:
            return (0.0, 0.0, 1.0)
        info = self._info(B, None, "camera", "camera")
        return self._once(("eye",), lambda: B.normalize(self.transform_direction(
            B, self._matrix(info), (0.0, 0.0, 1.0), "camera axis (infinite viewer)")))


# --- the groups the modifier trees share ----------------------------------------------------

class GeometryGroups(light_groups.SharedGroups):
    """The modifier trees' shared groups (Geometry Nodes): ``Classic <light> (Geometry
    Nodes)``, one light's part of a Gouraud colour (``equation.light_part``) per light and
    kind of material, its live values read inside it (Object Info, the spot size driven once),
    the light's colours and the shininess its constants (a whole exponent is squarings, not
    a Power node), the material's colours its inputs; and ``Classic Lights (Geometry Nodes):
    ...``, every light's part summed (``equation.light_sum``). A light's colours changed
    rebuild its parts in place (the sums and trees keep their group nodes)."""

    TREE_TYPE = "GeometryNodeTree"
    PRUNE_LEVELS = ("gn lights|", "gn light part|", "")
    SWITCHES = False  # no per-object switches: objects lit by other lights get other trees

    def gn_part(self, plan, material, var, n_shiny):
        light = plan.light
        camera = self.gathered.camera_object is not None
        ident = f"gn {identity(light, var)}|{float(n_shiny)!r}|camera={camera}"
        if ident in self.ensured:
            return self.ensured[ident]
        obj = self.gathered.light_objects[light.name]
        key = light_groups.key_hash(self.version, CODE_FINGERPRINT, ident, repr(
            [(k, v) for k, v in fields_of(light, LIVE_LIGHT_KEYS)
             if k not in ("ambient", "diffuse", "specular")]), obj.name)
        ins = [(name, kind) for name, kind in inputs_of(light, var)
               if name in ("P", "n", "v")]
        outs = [(name, FLOAT) for name in part_weights(plan, var)]

        def fill(tree):
            B = GeometryNodeBackend(tree, sources=GeometrySources(self.gathered, "POINT"),
                                    full=var.full, version=self.version)
            gin = tree.nodes.new("NodeGroupInput")
            B.place(gin, 0)
            got = light_groups.group_inputs(tree, gin)
            one = (1.0, 1.0, 1.0)
            part, spec = light_part(
                B, plan, material, var.separate, var.full, got.get("P"), got.get("n"),
                lambda: got["v"], _AXES["ambient"], one, _AXES["diffuse"], one,
                _AXES["specular"], one, float(n_shiny))
            weights = _weights(B, [part, spec])
            light_groups.finish_group(B, tree, [weights[name] for name, _ in outs], gin=gin)

        name = light_groups.group_name(plan, var) + GeometryNodeBackend.GROUP_SUFFIX
        return self.ensure(ident, name, key, ins, outs, fill,
                           f"What light '{light.name}' gives a Gouraud colour at each point, "
                           "per term: att spot, att spot max(n.l, 0), att spot times the "
                           "specular lobe (the colours are the sum's: Classic Shading)")

    def lights(self, plans, material, separate, full, variants, color_in=True, switched=(),
               n_shiny=0.0):
        """``Classic Lights (Geometry Nodes): ...``: as the shader registry's, the shininess a
        constant (whole powers by squaring) and no switches (``SWITCHES``)."""
        assert not switched, "the modifier's trees light linked objects inline"
        camera = self.gathered.camera_object is not None
        idents = [identity(plan.light, var) for plan, var in zip(plans, variants)]
        ident = "gn lights|" + light_groups.key_hash(repr((idents, separate, full, color_in,
                                                           float(n_shiny), camera)))
        if ident in self.ensured:
            return self.ensured[ident]
        for plan, var in zip(plans, variants):  # its parts current, even where it is
            if any(name in ("P", "n") for name, _ in inputs_of(plan.light, var)):
                self.gn_part(plan, material, var, n_shiny)
        # the lights' colours are the sum's constants: a colour changed rebuilds it in place
        key = light_groups.key_hash(self.version, CODE_FINGERPRINT, ident, repr(
            [(rgb(p.light.ambient), rgb(p.light.diffuse), rgb(p.light.specular))
             for p in plans]))
        needed = [name for plan, var in zip(plans, variants)
                  for name, _ in inputs_of(plan.light, var)]
        order = [("P", VECTOR), ("n", VECTOR), ("v", VECTOR), ("color", COLOR),
                 ("k_a", COLOR), ("k_d", COLOR), ("k_s", COLOR)]
        ins = [(name, kind) for name, kind in order
               if name in needed or (name == "color" and color_in)]
        outs = [("color", COLOR)] + ([("specular", COLOR)] if separate else [])

        def fill(tree):
            B = GeometryNodeBackend(tree, sources=WeightSources(self), full=full,
                                    version=self.version)
            gin = tree.nodes.new("NodeGroupInput")
            B.place(gin, 0)
            got = light_groups.group_inputs(tree, gin)
            for name in ("color", "k_a", "k_d", "k_s"):
                if name in got:
                    B.mark_color(got[name])
            unused = (0.0, 0.0, 0.0)
            primary, secondary = light_sum(
                B, plans, material, separate, full, got.get("P"), got.get("n"),
                lambda: got["v"], got.get("color", unused), unused, got.get("k_a", unused),
                got.get("k_d", unused), got.get("k_s", unused), float(n_shiny))
            light_groups.finish_group(B, tree, [primary] + ([secondary] if separate else []),
                                      gin=gin)

        names = ", ".join(plan.light.name for plan in plans)
        return self.ensure(ident, f"Classic Lights (Geometry Nodes): {names}", key, ins, outs,
                           fill, f"Every light's part added to a Gouraud colour ({names}); "
                           "each light framed inside (Classic Shading)",
                           light_groups.SUM_DESCRIPTIONS)


_AXES = {"ambient": (1.0, 0.0, 0.0), "diffuse": (0.0, 1.0, 0.0),
         "specular": (0.0, 0.0, 1.0)}


def part_weights(plan, var) -> list:
    """The outputs of a light's part: the scalar field each of its terms scales its colour
    (k I) by (ambient: att spot; diffuse: att spot max(n.l, 0); specular: att spot times the
    lobe)."""
    return [name for name, on in (("ambient", var.ambient), ("diffuse", var.diffuse),
                                  ("specular", var.lobe is not None)) if on]


def _weights(B, values):
    """The scalar fields of ``light_part``'s result built with the colours k I replaced by
    ``_AXES`` (one axis per term): each term's colour is a multiple of its axis, so its field
    (times that multiple) is the term's weight. A weight that is a constant is a node too
    (a group output)."""
    from ...node_groups.geometry_backend import ColorSum

    out = {}

    def add(axis, field):
        name = [n for n, a in _AXES.items() if a[axis]][0]
        out[name] = field if name not in out else B.add(out[name], field)

    for value in values:
        if value is None or (isinstance(value, tuple) and not any(value)):
            continue
        if not isinstance(value, ColorSum) or value.base is not None:
            raise RuntimeError(f"a light's part is not a sum of its terms: {value!r}")
        for color, field in value.terms + [(value.const, 1.0)]:
            axes = [i for i, c in enumerate(color) if c != 0.0]
            if not axes:
                continue
            if len(axes) != 1 or not isinstance(color, tuple):
                raise RuntimeError(f"a light's term mixes colours: {color!r}")
            add(axes[0], B.mul(field, color[axes[0]]))
    for name, value in out.items():
        if isinstance(value, (int, float)):  # (att spot = 1: the ambient weight)
            out[name] = B.math("ADD", float(value), 0.0)
    return out


class WeightSources(light_groups.PartSources):
    """Inside a ``Classic Lights`` sum: each light's part as its shared group (one node),
    its weights times the colours k I (the light's colours: constants of the sum), kept as
    a ``ColorSum`` so that lights of equal colours add their weights as scalars."""

    def part_node(self, B, plan, material, var, P, n, view, k_a, I_a, k_d, I_d, k_s, I_s,
                  n_shiny):
        from ...node_groups.geometry_backend import ColorSum

        tree = self.groups.gn_part(plan, material, var, n_shiny)
        weights = zip(part_weights(plan, var),
                      light_groups.group_node(B, tree, {"P": P, "n": n}, view))
        colors = {"ambient": (k_a, I_a), "diffuse": (k_d, I_d), "specular": (k_s, I_s)}
        primary, spec = [], []
        for name, w in weights:
            k, I = colors[name]
            (spec if name == "specular" and var.separate else primary).append(
                (B.mul(k, I), w))
        zero = (0.0, 0.0, 0.0)
        return ColorSum(zero, primary), (ColorSum(zero, spec) if spec else None)


class SharedGeometrySources(light_groups.LightSumSources, GeometrySources):
    """The modifier tree's sources where the lights are shared groups: every light's part
    from one ``Classic Lights (Geometry Nodes)`` group node."""

    def __init__(self, gathered, normals_domain, gouraud_domain, groups):
        super().__init__(gathered, normals_domain, gouraud_domain)
        self.groups = groups


_REGISTRY = {}


def registry(gathered, version) -> GeometryGroups:
    """The shared groups of this update (one registry per gathered scene)."""
    if _REGISTRY.get("gathered") is not gathered or _REGISTRY.get("version") != version:
        _REGISTRY.clear()
        _REGISTRY.update(gathered=gathered, version=version,
                         groups=GeometryGroups(gathered, version))
    return _REGISTRY["groups"]


def prune_groups():
    """Remove the modifier's shared groups that no tree uses any more."""
    groups = GeometryGroups(None, "")  # an index of what the file holds now
    current = _REGISTRY.get("groups")
    if current is not None:
        groups.renamed = current.renamed  # names wanted once the old group is gone
    groups.prune()


def corner_normals_in_nodes() -> bool:
    """Whether Geometry Nodes' Normal gives Blender's corner normals (split and custom) on
    the face-corner domain: from 4.5/5.x (its node has a True Normal output beside it); 4.2
    gives the face's normal there, and has no node for the corner normals."""
    import bpy

    tree = bpy.data.node_groups.new("classic shading probe", "GeometryNodeTree")
    try:
        return "True Normal" in tree.nodes.new("GeometryNodeInputNormal").outputs
    finally:
        bpy.data.node_groups.remove(tree)


def normal_field(B, normals_domain, on=None):
    """The mesh's own normals as a field that means the same on every domain: vertex normals
    (a smooth mesh), facet normals (a flat one) or corner normals (split or custom; only
    where ``corner_normals_in_nodes``), the numpy bake's ``corner_normals``. ``on``: the
    one domain it will be evaluated on, where that is known; on its own domain the Normal
    input is those normals already (no Evaluate on Domain: a pass over the mesh less)."""
    nor = B.node("GeometryNodeInputNormal", label="Normal")
    B.place(nor, 0)
    value = NodeValue(socket_by_name(nor.outputs, "Normal"), "V")
    if normals_domain == "CORNER" or on == normals_domain:
        return value
    node = B.node("GeometryNodeFieldOnDomain", label=f"{normals_domain.lower()} normal",
                  data_type="FLOAT_VECTOR", domain=normals_domain)
    B.wire(node, [(socket_by_name(node.inputs, "Value"), value)])
    return NodeValue(socket_by_name(node.outputs, "Value"), "V")


def facet_normal_field(B):
    """Each polygon's facet normal from its positions, on the face domain: what
    ``polygon.normal`` and the reference (``mesh_geometry.face_normals``, Newell's vector)
    give, whatever the custom normals. From 4.5 the Normal input on faces follows custom
    normals (an imported mesh's ``vn``: up to 1.9 off) and its True Normal output is the
    facet's; 4.2 has no True Normal, and its Normal on faces is the facet's."""
    nor = B.node("GeometryNodeInputNormal", label="facet normal")
    B.place(nor, 0)
    name = "True Normal" if "True Normal" in nor.outputs else "Normal"
    return _on(B, "FACE", NodeValue(socket_by_name(nor.outputs, name), "V"))


def interpolable(B, sources, normal):
    """An object-space normal divided by the length the normal matrix gives it: the
    renderer's interpolation of that, taken to world (a linear map) and normalized, is the
    interpolation of the unit world normals, which is what OpenGL's per-vertex normal
    transform gives, under a non-uniform scale too (``mesh_geometry.interpolable_normals``;
    0 stays 0)."""
    world = sources.linear(B, sources.normal_matrix(B), normal, "normal")
    return B.scale(normal, B.div(1.0, B.length(world)))


def _on(B, domain, value, data_type="FLOAT_VECTOR"):
    """``value`` evaluated on ``domain`` (then adapted to where it is used: a corner field on
    points is the mean of the vertex's corners; a point field on corners is the vertex's)."""
    node = B.node("GeometryNodeFieldOnDomain", label=f"on {domain.lower()}",
                  data_type=data_type, domain=domain)
    B.wire(node, [(socket_by_name(node.inputs, "Value"), value)])
    return NodeValue(socket_by_name(node.outputs, "Value"), "S" if data_type == "FLOAT" else "V")


def _vertex_position(B, offset):
    """In a corner context: the position of the vertex ``offset`` corners on in the face."""
    corner = B.node("GeometryNodeOffsetCornerInFace", label=f"corner {offset:+d}")
    socket_by_name(corner.inputs, "Offset").default_value = offset
    vertex = B.node("GeometryNodeVertexOfCorner", label="its vertex")
    B.wire(vertex, [(socket_by_name(vertex.inputs, "Corner Index"),
                      NodeValue(socket_by_name(corner.outputs, "Corner Index"), "S"))])
    pos = B.node("GeometryNodeInputPosition", label="Position")
    sample = B.node("GeometryNodeSampleIndex", label="its position", data_type="FLOAT_VECTOR",
                    domain="POINT")
    B.wire(sample, [(socket_by_name(sample.inputs, "Geometry"), B.sources.geometry),
                     (socket_by_name(sample.inputs, "Value"),
                      NodeValue(socket_by_name(pos.outputs, "Position"), "V")),
                     (socket_by_name(sample.inputs, "Index"),
                      NodeValue(socket_by_name(vertex.outputs, "Vertex Index"), "S"))])
    return NodeValue(socket_by_name(sample.outputs, "Value"), "V")


def _corner_angle(B):
    """The polygon's interior angle at each corner, 0 at a degenerate corner
    (mesh_geometry.corner_angles)."""
    pos = B.node("GeometryNodeInputPosition", label="Position")
    p = NodeValue(socket_by_name(pos.outputs, "Position"), "V")
    a = B.normalize(B.sub(_vertex_position(B, 1), p))
    b = B.normalize(B.sub(_vertex_position(B, -1), p))
    cos = B.minimum(B.maximum(B.dot(a, b), -1.0), 1.0)
    angle = B.math("ARCCOSINE", cos)
    both = B.mul(B.greater(B.length(a), 0.0), B.greater(B.length(b), 0.0))
    return B.mul(angle, both)


def vertex_normal_field(B, method, normals_domain):
    """Object-space unit vertex normals as a field: Blender's own (``normal_field``), or the
    course's recipes exactly as mesh_geometry.vertex_normals defines them: the sum over a
    vertex's corners of its face's unit normal times 1 (AVERAGE; 0 for a degenerate face), the
    face's area (AREA) or the corner's angle (ANGLE), normalized (0 where it sums to 0). The
    sum is the mean of the corner values on the point domain (the same direction)."""
    if method == "BLENDER":
        return normal_field(B, normals_domain)
    facet = facet_normal_field(B)
    if method == "AVERAGE":
        weight = B.greater(B.length(facet), 0.0)
    elif method == "AREA":
        area = B.node("GeometryNodeInputMeshFaceArea", label="face area")
        B.place(area, 0)
        weight = _on(B, "FACE", NodeValue(socket_by_name(area.outputs, "Area"), "S"), "FLOAT")
    elif method == "ANGLE":
        weight = _corner_angle(B)
    else:
        raise ValueError(f"unknown vertex normal method {method!r}")
    summed = _on(B, "POINT", _on(B, "CORNER", B.scale(facet, weight)))
    return B.normalize(summed)


def _stored(B, color, bound, bounds, clamp):
    """A colour as the bake stores it: clamped to [0, 1] (or kept inside +-CONST_LIMIT),
    unless the equation's bounds prove it stays there."""
    if color is None:
        return None
    if clamp:
        # (both sides even where every term is >= 0: the clamp stores a NaN as 0, as the
        # bake does; one vector pass, under 1% of the tree)
        return color if bounds.nonnegative and _below(bound, 1.0) else B.clamp01(color)
    return color if bounds.magnitude <= CONST_LIMIT * (1.0 - BOUND_ROOM) else \
        hdr_limit(B, color)


def named_color(B, name):
    """The mesh's colour attribute ``name`` as a field (linear RGB, on whatever domain it is
    used: a corner attribute on points is the mean of the vertex's corners)."""
    node = B.node("GeometryNodeInputNamedAttribute", label=f"colour {name}",
                  data_type="FLOAT_COLOR")
    socket_by_name(node.inputs, "Name").default_value = name
    B.place(node, 0)
    return NodeValue(socket_by_name(node.outputs, "Attribute"), "V")


def named_alpha(B, name):
    """The alpha of the mesh's colour attribute ``name`` as a field (version 3: the lit
    alpha under colour material of the diffuse colour)."""
    return _alpha_of(B, named_color(B, name), name)


def _alpha_of(B, color, name):
    split = B.node("FunctionNodeSeparateColor", label=f"alpha of {name}")
    B.wire(split, [(socket_by_name(split.inputs, "Color"), color)])
    return NodeValue(socket_by_name(split.outputs, "Alpha"), "S")


def gouraud_fields(B, sources, state, material, lights=None):
    """{attribute name: field} of one Gouraud material, as ``light_points`` computes them:
    lit by ``lights`` (those that reach the object), the colour attribute per vertex under
    colour material."""
    lm = state.light_model
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR
    bounds = color_bounds(state, material)
    P, n = sources.surface(B, material.vertex_normals)
    color = None if material.color_material is None else \
        named_color(B, material.color_material.attribute)

    def v():
        return B.normalize(B.neg(P))  # towards the camera, the origin of P

    out = {}
    sides = [("", n)] + ([("back", B.neg(n))] if lm.two_side else [])
    for side, normal in sides:
        primary, secondary = shade(B, state, material,
                                   Surface(P=P, n=normal, v=v if lm.local_viewer else None,
                                           color=color), lights=lights)
        front_name = attributes.GOURAUD_BACK if side else attributes.GOURAUD
        out[front_name] = _stored(B, primary, bounds.primary, bounds, lm.clamp)
        if separate:
            name = attributes.GOURAUD_BACK_SPECULAR if side else attributes.GOURAUD_SPECULAR
            out[name] = _stored(B, secondary if secondary is not None else (0.0, 0.0, 0.0),
                                bounds.secondary, bounds, lm.clamp)
    if vertex_alpha(material):  # clamped per vertex, as lighting clamps it, then interpolated
        out[attributes.GOURAUD_ALPHA] = B.clamp01(named_alpha(B, material.color_material.attribute))
    return out


def vertex_alpha(material) -> bool:
    """Whether ``material`` (the state's) takes a stored vertex alpha: its alpha matters and
    colour material of the diffuse colour gives it (as ``bake.needs_vertex_alpha``)."""
    return material.translucent and alpha_from_vertex(material)


def _corner_value(B, geometry, field, index, label, data_type="FLOAT_VECTOR"):
    node = B.node("GeometryNodeSampleIndex", label=label, data_type=data_type,
                  domain="CORNER")
    B.wire(node, [(socket_by_name(node.inputs, "Geometry"), geometry),
                   (socket_by_name(node.inputs, "Value"), field),
                   (socket_by_name(node.inputs, "Index"), index)])
    return NodeValue(socket_by_name(node.outputs, "Value"), "S" if data_type == "FLOAT" else "V")


def flat_fields(B, geometry, rule, method, color_attribute=None, alpha=False):
    """{attribute name: field} of flat polygons (object space), evaluated on faces: the
    centre (mean of the vertices) and facet normal, or the last corner's position and normal
    (OpenGL's provoking vertex); under colour material the face's colour by the same rule
    (the mean of its vertices' colours, or the last corner's), and with ``alpha`` its
    alpha."""
    pos = B.node("GeometryNodeInputPosition", label="Position")
    B.place(pos, 0)
    P = NodeValue(socket_by_name(pos.outputs, "Position"), "V")
    center = str(rule).upper() == "CENTER"
    color = None if color_attribute is None else named_color(B, color_attribute)
    if center and color is not None:  # the mean of the corners' linear values (a byte
        # colour is averaged encoded, in sRGB, where it is adapted to faces itself)
        color = _on(B, "CORNER", color, "FLOAT_COLOR")
    face_alpha = (_alpha_of(B, color, color_attribute) if center else
                  named_alpha(B, color_attribute)) if alpha else None
    if center:
        out = {attributes.FACE_POINT: P, attributes.FACE_NORMAL: facet_normal_field(B)}
        if color is not None:
            out[FACE_COLOR] = color  # stored on faces: the mean of the face's values
        if face_alpha is not None:
            out[attributes.FACE_ALPHA] = face_alpha
        return out
    N = B.sources.object_normal(B, method)
    corners = B.node("GeometryNodeCornersOfFace", label="first corner")
    socket_by_name(corners.inputs, "Sort Index").default_value = 0
    last = B.node("GeometryNodeOffsetCornerInFace", label="last corner")
    B.wire(last, [(socket_by_name(last.inputs, "Corner Index"),
                    NodeValue(socket_by_name(corners.outputs, "Corner Index"), "S"))])
    socket_by_name(last.inputs, "Offset").default_value = -1  # cyclic: the last corner
    index = NodeValue(socket_by_name(last.outputs, "Corner Index"), "S")
    out = {attributes.FACE_POINT: _corner_value(B, geometry, P, index, "provoking position"),
           attributes.FACE_NORMAL: _corner_value(B, geometry, N, index, "provoking normal")}
    if color is not None:
        out[FACE_COLOR] = _corner_value(B, geometry, color, index, "provoking colour")
    if face_alpha is not None:
        out[attributes.FACE_ALPHA] = _corner_value(B, geometry, face_alpha, index,
                                                 "provoking alpha", "FLOAT")
    return out


def _select(B, parts, input_type="VECTOR"):
    """One field from [(material or None, field)]: None covers every face; otherwise the
    faces of each material get its field, the rest 0 (as the bake writes)."""
    if len(parts) == 1 and parts[0][0] is None:
        return parts[0][1]
    value = 0.0 if input_type == "FLOAT" else (0.0, 0.0, 0.0)
    for material, field in parts:
        sel = B.node("GeometryNodeMaterialSelection", label=material.name)
        socket_by_name(sel.inputs, "Material").default_value = material
        B.place(sel, 0)
        switch = B.node("GeometryNodeSwitch", label=f"{material.name}?", input_type=input_type)
        B.wire(switch, [(socket_by_name(switch.inputs, "Switch"),
                          NodeValue(socket_by_name(sel.outputs, "Selection"), "S")),
                         (socket_by_name(switch.inputs, "False"), value),
                         (socket_by_name(switch.inputs, "True"), field)])
        value = NodeValue(socket_by_name(switch.outputs, "Output"),
                          "S" if input_type == "FLOAT" else "V")
    return value


def _clear(tree):
    anim = tree.animation_data
    if anim is not None:
        for fcurve in list(anim.drivers):
            anim.drivers.remove(fcurve)
    tree.nodes.clear()
    tree.interface.clear()


def _realized(B, gin, source):
    """The geometry a tree lights: its input, or with ``source`` (``instances.Source``) the
    instances realized first: the object's own ("REALIZE"), or a helper's collection as a
    collection instance draws it ("COLLECTION": Collection Info in original space, the
    collection's offset applied)."""
    geometry = NodeValue(gin.outputs[0], "G")
    if source is None:
        return geometry
    if source.kind == "COLLECTION":
        info = B.node("GeometryNodeCollectionInfo", label=source.collection.name,
                      transform_space="ORIGINAL")
        socket_by_name(info.inputs, "Collection").default_value = source.collection
        B.place(info, 0)
        geometry = NodeValue(info.outputs[0], "G")
    node = B.node("GeometryNodeRealizeInstances", label="each instance its own mesh")
    B.wire(node, [(node.inputs[0], geometry)])
    return NodeValue(node.outputs[0], "G")


def build_tree(tree, obj, gathered, slots, gouraud_domain, normals_domain, version,
               source=None):
    """(Re)build ``tree``: Group Input (or ``source``'s instances, realized) -> Store Named
    Attribute per attribute -> Output."""
    _clear(tree)
    for key in (REALIZE_KEY, REALIZED, REALIZED_DOMAIN):
        if key in tree:
            del tree[key]
    if source is not None:
        tree[REALIZE_KEY] = source.kind
        tree[REALIZED] = [m.name for m in source.materials]
        tree[REALIZED_DOMAIN] = source.normals_domain
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    tree.description = ("Classic Shading: Gouraud colours and flat lighting points, lit by "
                        "OpenGL's fixed-function equation (made by the extension; rebuilt "
                        "when a classic setting changes)")
    sources = SharedGeometrySources(gathered, normals_domain, gouraud_domain,
                                    registry(gathered, version))
    B = GeometryNodeBackend(tree, sources=sources, version=version)
    sources = B.sources
    gin = B.node("NodeGroupInput", label="Group Input")
    B.place(gin, 0)
    geometry = sources.geometry = _realized(B, gin, source)
    state = gathered.state
    known = {m.name for m in state.materials}
    classic = [m for m in slots if m is not None and m.classic_shading.use and m.name in known]
    distinct = {m.name: m for m in classic}
    gouraud = [m for m in distinct.values() if m.classic_shading.mode == "GOURAUD"]
    flat = [m for m in distinct.values() if m.classic_shading.mode == "FLAT"]
    whole = len(distinct) == 1 and all(m is not None and m.name in distinct for m in slots)

    fields = {}  # name -> [(material or None, field)]
    lights = state.lights_reaching(obj.name)  # light linking: OpenGL's glEnable per draw
    for mat in gouraud:
        for name, field in gouraud_fields(B, sources, state, state.material(mat.name),
                                          lights).items():
            fields.setdefault(name, []).append((None if whole else mat, field))
    stores = [(name, "FLOAT" if name == attributes.GOURAUD_ALPHA else "FLOAT_COLOR",
               gouraud_domain, parts) for name, parts in fields.items()]
    flat_parts = {}
    for mat in flat:
        material = state.material(mat.name)
        cm = material.color_material
        for name, field in flat_fields(B, geometry, mat.classic_shading.flat_rule,
                                       mat.classic_shading.vertex_normals,
                                       None if cm is None else cm.attribute,
                                       alpha=vertex_alpha(material)).items():
            flat_parts.setdefault(name, []).append((None if whole else mat, field))
    kinds = {FACE_COLOR: "FLOAT_COLOR", attributes.FACE_ALPHA: "FLOAT"}
    stores += [(name, kinds.get(name, "FLOAT_VECTOR"), "FACE", parts)
               for name, parts in flat_parts.items()]
    pixel = [m for m in distinct.values() if attributes.pixel_normals(m) is not None]
    methods = {attributes.pixel_normals(m) for m in pixel}
    if methods == {"BLENDER"}:  # Blender's own normals, on their own domain (the smallest
        # that holds them: a smooth mesh's per vertex), the same field for every material
        stores.append((attributes.NORMAL, "FLOAT_VECTOR", normals_domain, [(None, interpolable(
            B, sources, normal_field(B, normals_domain, on=normals_domain)))]))
    elif pixel:  # the corner normals each per-pixel tree interpolates, by its method
        stores.append((attributes.NORMAL, "FLOAT_VECTOR", "CORNER", [
            (None if whole else m,
             interpolable(B, sources, sources.object_normal(B, attributes.pixel_normals(m))))
            for m in pixel]))

    for name, data_type, domain, parts in stores:
        value = _select(B, parts, "FLOAT" if data_type == "FLOAT" else "VECTOR")
        node = B.node("GeometryNodeStoreNamedAttribute", label=f"store {name}",
                      data_type=data_type, domain=domain)
        socket_by_name(node.inputs, "Name").default_value = name
        B.wire(node, [(socket_by_name(node.inputs, "Geometry"), geometry),
                       (socket_by_name(node.inputs, "Value"), value)])
        geometry = NodeValue(socket_by_name(node.outputs, "Geometry"), "G")
    gout = B.node("NodeGroupOutput", label="Group Output")
    B.wire(gout, [(gout.inputs[0], geometry)])
    B.layout()
    return len(B.made)
