"""The node backend emitting into a Geometry Nodes tree.

Geometry Nodes has the shader trees' Math and Vector Math nodes (same ``bl_idname``, same
operations, float32), so the equation's operations are emitted exactly as for a material;
only the named term groups differ in kind: ``GeometryNodeTree`` groups instanced by
``GeometryNodeGroup`` nodes, built from the same term functions of ``equation.py``. No term
group is made: every term's nodes go straight into the tree (the rewrites below cannot cross
a group's boundary: see ``addon/modifier/modifier_tree.py``).

A Geometry Nodes tree is evaluated over every point, one node at a time, so each node costs
a pass over the mesh (a vector node three times a scalar one). Two rewrites of the emitted
operations, each exact up to float32 rounding, keep the passes few and cheap (the numpy bake's
``block_backend.py`` does the same):

- the same operation on the same operands is one node (n.l feeds the diffuse term and the
  specular gate);
- a whole exponent (shininess 30) is repeated squaring, not a Power node;
- a colour term, a constant colour times a scalar field (every term of the equation), stays a
  ``ColorSum`` until a vector is needed: attenuation scales its fields (scalar nodes, not
  vector ones), fields of equal colours (the same light colours, lights alike) are added as
  scalars, and each distinct colour costs one vector Multiply Add at the end.
"""

from __future__ import annotations

from .node_backend import NodeBackend, NodeValue, socket_by_id


class ColorSum:
    """``const + base + sum_k colour_k * field_k``: a constant RGB 3-tuple, (colour, scalar
    NodeValue) terms, and ``base`` a vector NodeValue or None."""

    kind = "V"
    __slots__ = ("const", "terms", "base")

    def __init__(self, const, terms, base=None):
        self.const, self.terms, self.base = const, terms, base


def _tadd(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _is_field(x) -> bool:
    return isinstance(x, NodeValue) and x.kind == "S"


def _key(x):
    if isinstance(x, NodeValue):
        return ("node", x.socket.node.name, x.socket.identifier)
    return ("const", x)


class GeometryNodeBackend(NodeBackend):
    TREE_TYPE = "GeometryNodeTree"
    GROUP_NODE = "GeometryNodeGroup"
    GROUP_SUFFIX = " (Geometry Nodes)"
    NAMED = False  # the tree is all ours (it is cleared whole): a name set is a tree update

    def __init__(self, tree, sources=None, full=False, version=""):
        super().__init__(tree, sources=sources, full=full, version=version)
        self._memo = {}  # (node type, operation, operands) -> the NodeValue made for them
        self.colors = set()  # _key of values that may stand as a ColourSum's colour

    def mark_color(self, value):
        """``value`` (a group's colour input: a material's colour) may be a ColourSum's colour
        like a constant one: its products with fields are deferred and summed as scalars.
        Exact for any value (the sum is the same); it saves passes where it is one value."""
        self.colors.add(_key(value))
        return value

    def _color(self, x) -> bool:
        return isinstance(x, tuple) or (isinstance(x, NodeValue) and x.kind == "V"
                                        and _key(x) in self.colors)

    def group(self, name, fn, *args):
        return fn(self, *args)  # inline: see the module's docstring

    # --- one node per distinct operation ----------------------------------------------------
    def _vmath(self, op, a, b=None, s=None, out="Vector"):
        a, b, s = (self.materialize(x) for x in (a, b, s))
        key = ("V", op, _key(a), _key(b), _key(s), out)
        if key not in self._memo:
            self._memo[key] = value = super()._vmath(op, a, b, s, out)
            if out == "Vector" and op in ("MULTIPLY", "ADD", "SUBTRACT", "SCALE") and all(
                    x is None or isinstance(x, (int, float)) or self._color(x)
                    for x in (a, b, s)) and (self._color(a) or self._color(b)) and not (
                    isinstance(a, tuple) and (b is None or isinstance(b, tuple))):
                self.colors.add(_key(value))  # a product of colours (k_d I_d): one too
        return self._memo[key]

    def _math(self, op, a, b=None, clamp=False, c=None):
        key = ("S", op, _key(a), _key(b), clamp, _key(c))
        if key not in self._memo:
            self._memo[key] = super()._math(op, a, b, clamp, c)
        return self._memo[key]

    def _wire(self, node, pairs):
        super()._wire(node, [(sock, self.materialize(v)) for sock, v in pairs])

    def feed(self, sock, value):
        super().feed(sock, self.materialize(value))

    def _normalize(self, a):
        """a / |a| as one reciprocal and a Scale (0 at 0: Divide is safe), as the bake's
        ``BlockOps._normalize``; Normalize itself costs 1.6x as much (bpy 4.2)."""
        return self._scale(a, self._math("DIVIDE", 1.0, self._length(a)))

    def _power(self, a, b):
        """x ** n for a whole constant n in 2..128 (OpenGL's shininess and spot exponents) by
        repeated squaring: at most 13 Multiplies, each about a fiftieth of a Power node's
        cost (bpy 4.2: 0.12 ms against 6 ms per million points); the bases are max(., 0)
        <= 1 (no overflow), and the squarings' rounding stays below the exponent's own
        magnification of the base's (tests: the stability suite). Other exponents: Power."""
        if not (isinstance(b, (int, float)) and float(b).is_integer() and 2 <= b <= 128):
            return super()._power(a, b)
        n, result, square = int(b), None, a
        while n:
            if n & 1:
                result = square if result is None else self._math("MULTIPLY", result, square)
            n >>= 1
            if n:
                square = self._math("MULTIPLY", square, square)
        return result

    # --- colour terms kept as sums of constant colours times fields -------------------------
    def materialize(self, x):
        """A ``ColorSum`` as nodes (a vector NodeValue, or a constant); anything else as it
        is. Fields of one colour are summed first; then one Multiply Add per colour."""
        if not isinstance(x, ColorSum):
            return x
        by_color = {}
        for color, field in x.terms:
            by_color.setdefault(_key(color), (color, []))[1].append(field)
        acc = x.base
        if any(x.const):
            acc = x.const if acc is None else self._vmath("ADD", acc, x.const)
        for color, fields in by_color.values():
            total = fields[0]
            for f in fields[1:]:
                total = self._math("ADD", total, f)
            if acc is None:
                acc = self._vmath("SCALE", color, s=total)
                continue
            node = self.node("ShaderNodeVectorMath", operation="MULTIPLY_ADD")
            node.label = "colour x field +"
            self._wire(node, [(socket_by_id(node.inputs, "Vector"), color),
                              (socket_by_id(node.inputs, "Vector_001"), total),
                              (socket_by_id(node.inputs, "Vector_002"), acc)])
            acc = NodeValue(socket_by_id(node.outputs, "Vector"), "V")
        return (0.0, 0.0, 0.0) if acc is None else acc

    def _add(self, a, b):
        ca, cb = isinstance(a, ColorSum), isinstance(b, ColorSum)
        if not (ca or cb):
            return super()._add(a, b)
        if not ca:
            a, b = b, a
        if isinstance(b, ColorSum):
            base = a.base if b.base is None else (
                b.base if a.base is None else self._vmath("ADD", a.base, b.base))
            return ColorSum(_tadd(a.const, b.const), a.terms + b.terms, base)
        if isinstance(b, tuple):
            return ColorSum(_tadd(a.const, b), a.terms, a.base)
        if isinstance(b, NodeValue) and b.kind == "V":
            base = b if a.base is None else self._vmath("ADD", a.base, b)
            return ColorSum(a.const, a.terms, base)
        return super()._add(self.materialize(a), b)

    def _scale(self, v, s):
        if self._color(v) and _is_field(s):
            return ColorSum((0.0, 0.0, 0.0), [(v, s)])
        if isinstance(v, ColorSum):
            if isinstance(s, (float, int)):
                base = None if v.base is None else super()._scale(v.base, s)
                return ColorSum(tuple(c * s for c in v.const),
                                 [(tuple(c * s for c in k), f) if isinstance(k, tuple) else
                                  (k, self._math("MULTIPLY", f, s)) for k, f in v.terms], base)
            if _is_field(s):
                terms = [(k, self._math("MULTIPLY", f, s)) for k, f in v.terms]
                if any(v.const):
                    terms.append((v.const, s))
                base = v.base
                if base is not None and self._color(base):
                    terms.append((base, s))  # (k_a I_a of a group's input): a term too
                    base = None
                base = None if base is None else super()._scale(base, s)
                return ColorSum((0.0, 0.0, 0.0), terms, base)
            v = self.materialize(v)
        return super()._scale(v, s)
