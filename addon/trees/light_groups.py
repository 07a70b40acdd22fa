"""The node groups that classic materials share, so that a scene's cost grows with its lights
plus its materials, not with their product.

- ``Classic Light <name>``: a light's live values (world position, +Z axis, the spot's
  direction and cos cutoff), driven once per light (Sum drivers of Transform and Single
  Property variables, on nodes inside the group: a saved file follows a moving light with the
  extension absent and auto-exec off).
- ``Classic Camera``: the camera's position and axis, driven once.
- ``Classic <type> "<name>": <terms>``: one light's share of a material's colour,
  ``equation.light_part`` built once per light and kind of material (which terms it needs,
  which specular lobe, whether "show every term"): its inputs are the material's colours and
  shininess and the shaded point, the light's colours and attenuation are its constants.
- ``Classic Lights: <names>``: every light's part added to a material's colour, one frame
  and group node of its part per light; a material's tree holds one node of it. Of more than
  ``CHUNK`` (8) lights, a chain of such sums of 8 lights each.

Blender's node editing costs grow with a tree's size (every socket value or link written
re-checks the whole tree, and every group nested in it), so small trees are what makes
updating fast: nodes are placed in one ``foreach_set``, and the groups' nodes keep Blender's
names (``NodeBackend.named``). Each group
records what it was built from (``BUILD_KEY``); it is rebuilt only when that changes, in
place, so materials that use it keep their links. Groups nothing uses any more are removed.
"""

from __future__ import annotations

import functools
import hashlib

from ...node_groups.node_backend import (
    NodeBackend,
    NodeValue,
    _interface_sockets,
    light_label,
    socket_by_id,
)
from ..lighting.equation import factors, light_part, rgb
from ..lighting.state import DIRECTIONAL
from ..lighting.tree_keys import (
    CODE_FINGERPRINT,
    COLOR,
    FLOAT,
    LIVE_LIGHT_KEYS,
    VECTOR,
    fields_of,
    identity,
    inputs_of,
    light_variants,
    outputs_of,
    trace,
    variant,
)
from .driven_sources import DrivenSources

OWNER_KEY = "classic_shading_shared"  # what the group is for (its identity)
BUILD_KEY = "classic_shading_build"  # a fingerprint of what it was built from

DESCRIPTIONS = {
    "P": "Shaded point, world space",
    "n": "Unit surface normal (front face)",
    "v": "Unit vector from the point towards the viewer",
    "k_a": "Material ambient reflectance",
    "k_d": "Material diffuse reflectance",
    "k_s": "Material specular reflectance",
    "n_shiny": "Shininess: the specular exponent",
    "color": "att spot (ambient + diffuse + specular) of this light",
    "specular": "att spot specular of this light (separate specular colour)",
    "light_position": "The light's world position (driven)",
    "direction": "Towards a directional light: its world +Z axis (driven)",
    "spot_direction": "Unit direction the spot shines in: its world -Z axis (driven)",
    "cos_cutoff": "cos of the spot cutoff, half Blender's Spot Size (driven)",
    "camera_position": "The camera's world position (driven)",
}
SUM_DESCRIPTIONS = dict(
    DESCRIPTIONS, color="The material's colour: in, so far (emission + scene ambient); out, "
    "with every light's part added", specular="The separate specular colour: in, the lights' "
    "before (a sum after another); out, with every light's added")


def _light_fields(light) -> str:
    return repr(fields_of(light, LIVE_LIGHT_KEYS))


@functools.lru_cache(maxsize=4096)
def key_hash(*parts) -> str:
    """A build key (or identity) from its parts."""
    return hashlib.sha1("\n".join(parts).encode()).hexdigest()


def group_name(plan, var) -> str:
    lobe = var.lobe
    name = f"Classic {light_label(plan)}"
    if lobe and lobe != "gate" and lobe != "BLINN_PHONG":
        name += f" [{lobe.replace('_', '-').lower()}]"
    if var.full:
        name += " [every term]"
    return name


# --- the registry: the groups of one update -------------------------------------------------

class SharedGroups:
    """The shared groups of one update (or refresh): each ensured once, by identity.
    ``TREE_TYPE``: the kind of tree they are (the modifier's registry makes Geometry Nodes
    groups, ``modifier_tree.GeometryGroups``); ``PRUNE_LEVELS``: users before what they use."""

    TREE_TYPE = "ShaderNodeTree"
    PRUNE_LEVELS = ("lights|", "light part|", "")
    SWITCHES = True  # ``lights`` takes per-object switches of lights (light linking)

    def __init__(self, gathered, version):
        import bpy

        self.gathered = gathered
        self.version = version
        self.index = {}
        for tree in bpy.data.node_groups:
            owner = tree.get(OWNER_KEY)
            if owner and tree.bl_idname == self.TREE_TYPE and tree.library is None:
                self.index.setdefault(owner, tree)
        self.ensured = {}
        self.fields = {}  # light name -> its fields that are constants of its groups
        self.renamed = {}  # identity -> the name it wanted (given it once the name is free)

    def ensure(self, ident, name, build_key, inputs, outputs, fill, description,
               descriptions=DESCRIPTIONS):
        """The group of identity ``ident``: this update's, the file's if it was built from
        ``build_key``, else (re)built in place by ``fill(tree)`` with the given sockets."""
        import bpy

        tree = self.ensured.get(ident)
        if tree is not None:
            return tree
        tree = self.index.get(ident)
        if tree is None or tree.get(BUILD_KEY) != build_key:
            if tree is None:
                tree = bpy.data.node_groups.new(name, self.TREE_TYPE)
                if tree.name != name:  # taken, perhaps by a group about to be pruned
                    self.renamed[ident] = name
                tree[OWNER_KEY] = ident
                self.index[ident] = tree
            else:  # in place: the materials that use it keep their group nodes and links
                if tree.animation_data is not None:
                    tree.animation_data_clear()
                tree.nodes.clear()
            _interface(tree, inputs, outputs, description, descriptions)
            fill(tree)
            tree[BUILD_KEY] = build_key
        self.ensured[ident] = tree
        return tree

    def source(self, light):
        """``Classic Light <name>``: the light's live values, driven once."""
        obj = self.gathered.light_objects[light.name]
        outs = source_outputs(light)
        ident = f"light|{light.name}|{[o for o, _ in outs]!r}"
        if ident in self.ensured:
            return self.ensured[ident]
        key = key_hash(self.version, CODE_FINGERPRINT, ident, obj.name, light.type,
                       light.source_type)

        def fill(tree):
            B = NodeBackend(tree, sources=DrivenSources(self.gathered), version=self.version)
            values = {"light_position": lambda: B.light_position(light),
                      "direction": lambda: B.light_direction(light),
                      "spot_direction": lambda: B.spot_direction(light),
                      "cos_cutoff": lambda: B.spot_cos_cutoff(light)}
            finish_group(B, tree, [values[o]() for o, _ in outs])

        return self.ensure(ident, f"Classic Light {light.name}", key, [], outs, fill,
                           f"The live values of light '{light.name}', driven (Classic "
                           "Shading)")

    def camera(self):
        """``Classic Camera``: the camera's position and unit axis, driven once."""
        cam = self.gathered.camera_object
        ident = "camera"
        key = key_hash(self.version, CODE_FINGERPRINT, ident, cam.name)

        def fill(tree):
            B = NodeBackend(tree, sources=DrivenSources(self.gathered), version=self.version)
            finish_group(B, tree, [B.sources.camera_position(B), B.sources.eye_axis(B)])

        return self.ensure(ident, "Classic Camera", key, [],
                           [("camera_position", VECTOR), ("v", VECTOR)], fill,
                           "The camera's position and axis (the infinite viewer's v), "
                           "driven (Classic Shading)")

    def part(self, plan, material, var, I_a, I_d, I_s):
        """The light's share of a material (``equation.light_part``) as a group."""
        light = plan.light
        ident = identity(light, var)
        if ident in self.ensured:
            return self.ensured[ident]
        self.source(light)  # current too, whatever the part
        fields = self.fields.get(light.name)
        if fields is None:
            fields = self.fields[light.name] = _light_fields(light)
        key = key_hash(self.version, CODE_FINGERPRINT, ident, fields)
        ins, outs = inputs_of(light, var), outputs_of(var)

        def fill(tree):
            B = NodeBackend(tree, sources=LightSources(self, light), full=var.full,
                            version=self.version, named=False)
            gin = tree.nodes.new("NodeGroupInput")
            B.place(gin, 0)
            got = group_inputs(tree, gin)
            unused = (0.0, 0.0, 0.0)
            part, spec = light_part(
                B, plan, material, var.separate, var.full, got.get("P"), got.get("n"),
                lambda: got["v"], got.get("k_a", unused), I_a, got.get("k_d", unused), I_d,
                got.get("k_s", unused), I_s, got.get("n_shiny", 0.0))
            finish_group(B, tree, [part] + ([spec] if len(outs) > 1 else []), gin=gin)

        return self.ensure(ident, group_name(plan, var), key, ins, outs, fill,
                           f"What light '{light.name}' gives a material: att spot (ambient "
                           "+ diffuse + specular), the material's colours as inputs "
                           "(Classic Shading)")

    def lights(self, plans, material, separate, full, variants, color_in=True, switched=(),
               n_shiny=None, specular_in=False):
        """``Classic Lights: ...``: every light's part added to a material's colour
        (``equation.light_sum``), shared by the materials that need the same of each light.
        ``switched``: the lights whose part is multiplied by a per-object switch (light
        linking), each an input ``switch <light>``. The shininess is an input (``n_shiny``:
        for registries that make it a constant). ``specular_in``: the separate specular sum
        so far is an input too (a chunk after the first, below).

        More than ``CHUNK`` lights: a chain of sums of ``CHUNK`` lights each (groups of their
        own, the same adds in the same order), so that no tree grows with the scene's lights
        (Blender's cost of each node, link or value made grows with the tree's size)."""
        idents = [identity(plan.light, var) for plan, var in zip(plans, variants)]
        ident = "lights|" + key_hash(repr((idents, separate, full, color_in, tuple(switched))
                                          + (("specular in",) if specular_in else ())))
        if ident in self.ensured:
            return self.ensured[ident]
        if len(plans) > CHUNK:
            return self._chained(ident, plans, material, separate, full, variants, color_in,
                                 switched, n_shiny, specular_in)
        for plan, var in zip(plans, variants):  # its parts current, even where it is
            light = plan.light
            self.part(plan, material, var, rgb(light.ambient), rgb(light.diffuse),
                      rgb(light.specular))
        key = key_hash(self.version, CODE_FINGERPRINT, ident)
        needed = [name for plan, var in zip(plans, variants)
                  for name, _ in inputs_of(plan.light, var)]
        ins, outs = _sum_sockets(needed, color_in, switched, separate, specular_in)

        def fill(tree):
            from ..lighting.equation import light_sum

            B = NodeBackend(tree, sources=PartSources(self), full=full, version=self.version,
                            named=False)
            gin = tree.nodes.new("NodeGroupInput")
            B.place(gin, 0)
            got = group_inputs(tree, gin)
            unused = (0.0, 0.0, 0.0)
            primary, secondary = light_sum(
                B, plans, material, separate, full, got.get("P"), got.get("n"),
                lambda: got["v"], got.get("color", unused), got.get("specular", unused),
                got.get("k_a", unused), got.get("k_d", unused), got.get("k_s", unused),
                got.get("n_shiny", 0.0),
                {name: got[switch_socket(name)] for name in switched})
            finish_group(B, tree, [primary] + ([secondary] if separate else []), gin=gin)

        names = ", ".join(plan.light.name for plan in plans)
        return self.ensure(ident, f"Classic Lights: {names}", key, ins, outs, fill,
                           f"Every light's part added to a material's colour ({names}); "
                           "each light framed inside (Classic Shading)", SUM_DESCRIPTIONS)

    def _chained(self, ident, plans, material, separate, full, variants, color_in, switched,
                 n_shiny, specular_in):
        """``lights`` of more than ``CHUNK`` lights: their sums of ``CHUNK`` each, one after
        the other, the colour (and separate specular) so far handed on."""
        chunks = []
        for at in range(0, len(plans), CHUNK):
            part = plans[at:at + CHUNK]
            names = {plan.light.name for plan in part}
            chunks.append(self.lights(
                part, material, separate, full, variants[at:at + CHUNK],
                color_in or at > 0, [name for name in switched if name in names], n_shiny,
                specular_in or (separate and at > 0)))
        key = key_hash(self.version, CODE_FINGERPRINT, ident,
                       repr([t.get(OWNER_KEY) for t in chunks]))
        needed = [name for plan, var in zip(plans, variants)
                  for name, _ in inputs_of(plan.light, var)]
        ins, outs = _sum_sockets(needed, color_in, switched, separate, specular_in)

        def fill(tree):
            B = NodeBackend(tree, full=full, version=self.version, named=False)
            gin = tree.nodes.new("NodeGroupInput")
            B.place(gin, 0)
            given = dict(group_inputs(tree, gin))
            for chunk in chunks:
                made = group_node(B, chunk, given, lambda: given["v"])
                given["color"] = made[0]
                if separate:
                    given["specular"] = made[1]
            finish_group(B, tree, [given["color"]] + ([given["specular"]] if separate else []),
                         gin=gin)

        names = ", ".join(plan.light.name for plan in plans)
        return self.ensure(ident, f"Classic Lights: {names}", key, ins, outs, fill,
                           f"Every light's part added to a material's colour ({names}), "
                           f"{CHUNK} lights a group (Classic Shading)", SUM_DESCRIPTIONS)

    def made_of(self, ident, name, outputs, make, description, descriptions=DESCRIPTIONS):
        """A group of no inputs whose ``outputs`` ([(name, kind)]) are the values ``make(B)``
        builds: what every material reads alike (``Classic Surface``), made once for all."""
        key = key_hash(self.version, CODE_FINGERPRINT, ident)

        def fill(tree):
            B = NodeBackend(tree, version=self.version, named=False)
            finish_group(B, tree, make(B))

        return self.ensure(ident, name, key, [], outputs, fill, description, descriptions)

    def prune(self):
        """Remove the shared groups that nothing uses (users first: sums use parts, parts
        use the lights' live values)."""
        import bpy

        for level in self.PRUNE_LEVELS:
            removed = True
            while removed:  # (a sum of sums: the chunks' last user goes first)
                removed = False
                for ident, tree in list(self.index.items()):
                    if level and not ident.startswith(level):
                        continue
                    if tree.users == 0 and not tree.use_fake_user and \
                            ident not in self.ensured:
                        del self.index[ident]
                        bpy.data.node_groups.remove(tree)
                        removed = True
        for ident, name in self.renamed.items():
            tree = self.index.get(ident)
            if tree is not None and name not in bpy.data.node_groups:
                tree.name = name
        self.renamed.clear()


CHUNK = 8  # lights a sum group adds at most (OpenGL's least GL_MAX_LIGHTS): see ``lights``


def _sum_sockets(needed, color_in, switched, separate, specular_in) -> tuple:
    """(inputs, outputs) of a sum group: of the material's values only what its lights'
    parts read (``needed``), the colour (and separate specular) so far, the switches."""
    order = [("P", VECTOR), ("n", VECTOR), ("v", VECTOR), ("color", COLOR), ("k_a", COLOR),
             ("k_d", COLOR), ("k_s", COLOR), ("n_shiny", FLOAT)]
    ins = [(name, kind) for name, kind in order
           if name in needed or (name == "color" and color_in)]
    ins += [("specular", COLOR)] if specular_in else []
    ins += [(switch_socket(name), FLOAT) for name in switched]
    outs = [("color", COLOR)] + ([("specular", COLOR)] if separate else [])
    return ins, outs


def switch_socket(light_name) -> str:
    """The shared sum's input that switches ``light_name``'s part per object."""
    return f"switch {light_name}"


def _description(name, descriptions) -> str:
    if name.startswith("switch "):
        return (f"1 where light '{name[len('switch '):]}' reaches the object, 0 where light "
                "linking excludes it (per object)")
    return descriptions.get(name, name)


def source_outputs(light) -> list:
    if light.type == DIRECTIONAL:
        return [("direction", VECTOR)]
    outs = [("light_position", VECTOR)]
    if light.has_cone:
        outs.append(("spot_direction", VECTOR))
        if light.source_type != "AREA":  # an area light's cutoff is 90: a constant
            outs.append(("cos_cutoff", FLOAT))
    return outs


def _interface(tree, inputs, outputs, description, descriptions=DESCRIPTIONS):
    want = [(n, t, "INPUT") for n, t in inputs] + [(n, t, "OUTPUT") for n, t in outputs]
    have = [(i.name, i.socket_type, i.in_out) for i in tree.interface.items_tree
            if i.item_type == "SOCKET"]
    tree.description = description
    # the same sockets (Blender lists outputs first): kept, and with them every link to them
    if sorted(have, key=lambda s: s[2]) == sorted(want, key=lambda s: s[2]):
        return
    tree.interface.clear()
    for name, kind, in_out in want:
        item = tree.interface.new_socket(name, in_out=in_out, socket_type=kind)
        item.description = _description(name, descriptions)


def group_inputs(tree, gin):
    """{name: the Group Input's socket} of a group being filled."""
    return {item.name: NodeValue(socket_by_id(gin.outputs, item.identifier),
                                 "S" if item.socket_type == FLOAT else "V")
            for item in _interface_sockets(tree, "INPUT")}


def finish_group(B, tree, values, gin=None):
    """Wire ``values`` to the group's outputs and lay the group out left to right."""
    gout = tree.nodes.new("NodeGroupOutput")
    for item, value in zip(_interface_sockets(tree, "OUTPUT"), values):
        B.feed(socket_by_id(gout.inputs, item.identifier), value)
    also = {gout: (220.0 + B.columns() * 220.0, 0.0)}
    if gin is not None:
        also[gin] = (0.0, 0.0)
    B.layout(x0=220.0 if gin is not None else 0.0, also=also)


class LightSources:
    """Inside a light's part: its live values from its ``Classic Light`` group (one node)."""

    def __init__(self, groups, light):
        self.groups, self.light = groups, light
        self.values = None

    def _value(self, B, name):
        if self.values is None:
            tree = self.groups.source(self.light)
            node = B.node("ShaderNodeGroup", label=f"Classic Light {self.light.name}")
            node.node_tree = tree
            B.place(node, 0)
            self.values = {item.name: NodeValue(socket_by_id(node.outputs, item.identifier),
                                                "S" if item.socket_type == FLOAT else "V")
                           for item in _interface_sockets(tree, "OUTPUT")}
        return self.values[name]

    def light_position(self, B, light):
        return self._value(B, "light_position")

    def light_direction(self, B, light):
        return self._value(B, "direction")

    def spot_direction(self, B, light):
        return self._value(B, "spot_direction")

    def spot_cos_cutoff(self, B, light):
        if light.source_type == "AREA":
            return 0.0  # cutoff 90: a half-space
        return self._value(B, "cos_cutoff")


class PartSources:
    """Where a light's part is built: as its shared group (one group node), unless nothing
    in it varies over the surface. ``part_node`` makes that node (Geometry Nodes:
    ``modifier_tree.WeightSources``)."""

    def __init__(self, groups):
        self.groups = groups
        self.gathered = groups.gathered

    def shared_light_part(self, B, fn, plan, material, separate, full, P, n, view, k_a, I_a,
                          k_d, I_d, k_s, I_s, n_shiny):
        if not full and isinstance(k_a, tuple):
            k_a, I_a = factors(k_a, I_a)  # a float32 input: never an infinity
        var = variant(plan, material, separate, full, I_a, I_d, I_s)
        if not any(name in ("P", "n") for name, _ in inputs_of(plan.light, var)):
            # nothing varies over the surface (a sun's ambient): constants, folded here
            return fn(B, plan, material, separate, full, P, n, view, k_a, I_a, k_d, I_d, k_s,
                      I_s, n_shiny)
        return self.part_node(B, plan, material, var, P, n, view, k_a, I_a, k_d, I_d, k_s,
                              I_s, n_shiny)

    def part_node(self, B, plan, material, var, P, n, view, k_a, I_a, k_d, I_d, k_s, I_s,
                  n_shiny):
        tree = self.groups.part(plan, material, var, I_a, I_d, I_s)
        given = {"P": P, "n": n, "k_a": k_a, "k_d": k_d, "k_s": k_s, "n_shiny": n_shiny}
        outs = group_node(B, tree, given, view)
        return outs[0], (outs[1] if len(outs) > 1 else None)


def group_node(B, tree, given, view):
    """A group node of ``tree`` (in ``B``'s kind of tree) fed from ``given`` (and ``view()``
    for v); its outputs."""
    node = B.node(B.GROUP_NODE, label=tree.name)
    node.node_tree = tree
    pairs = []
    for item in _interface_sockets(tree, "INPUT"):
        value = view() if item.name == "v" else given[item.name]
        pairs.append((socket_by_id(node.inputs, item.identifier), value))
    B.wire(node, pairs)
    return [NodeValue(socket_by_id(node.outputs, item.identifier),
                      "S" if item.socket_type == FLOAT else "V")
            for item in _interface_sockets(tree, "OUTPUT")]


class LightSumSources:
    """Every light's part added to a colour as one group node (``groups.lights``), shared
    by the trees that need the same of each light; inline where a colour product folds, or
    where lights are switched per object and the groups take no switches (``SWITCHES``)."""

    def shared_light_sum(self, B, fn, plans, material, separate, full, P, n, view, primary,
                         secondary, k_a, k_d, k_s, n_shiny, switches=None):
        args = (plans, material, separate, full, P, n, view, primary, secondary, k_a, k_d, k_s,
                n_shiny, switches)
        variants = light_variants(plans, material, separate, full, k_a, k_d, k_s)
        if variants is None:
            return fn(B, *args)  # a product folded: this material's own parts, each shared
        if not plans or secondary != (0.0, 0.0, 0.0) or (switches and
                                                         not self.groups.SWITCHES):
            return fn(B, *args)
        # the colour so far is an input only if it can be other than 0 (as a constant 0 the
        # equation adds nothing for it)
        zero = isinstance(primary, tuple) and all(c == 0.0 for c in primary)
        switched = [plan.light.name for plan in plans
                    if switches and plan.light.name in switches]
        tree = self.groups.lights(plans, material, separate, full, variants, not zero,
                                  switched, n_shiny)
        given = {"P": P, "n": n, "color": primary, "k_a": k_a, "k_d": k_d, "k_s": k_s,
                 "n_shiny": n_shiny}
        given.update({switch_socket(name): switches[name] for name in switched})
        outs = group_node(B, tree, given, view)
        return outs[0], (outs[1] if separate else secondary)


class MaterialSources(LightSumSources, PartSources):
    """A material tree's sources: the camera from ``Classic Camera`` (one node), every
    light's part from a ``Classic Lights`` group (one node) shared by the materials that need
    the same of each light."""

    def __init__(self, groups):
        super().__init__(groups)
        self.camera_values = None

    def _camera(self, B, name):
        if self.camera_values is None:
            node = B.node("ShaderNodeGroup", label="Classic Camera")
            node.node_tree = self.groups.camera()
            B.place(node, 0)
            self.camera_values = {o.name: NodeValue(o, "V") for o in node.outputs}
        return self.camera_values[name]

    def camera_position(self, B):
        return self._camera(B, "camera_position")

    def eye_axis(self, B):
        if self.gathered.camera_object is None:
            return (0.0, 0.0, 1.0)
        return self._camera(B, "v")


def sync(gathered, materials, version, groups=None, built=()):
    """Bring every shared group that ``materials`` (classic bpy materials; Gouraud ones use
    none) use up to date, and remove those nothing uses. Returns the registry (``built``
    lists what was rebuilt). ``built``: materials whose trees ``groups`` has just built (their
    groups are current already)."""
    from ..lighting.tree_keys import structure_key
    from . import fragment_nodes

    groups = groups or SharedGroups(gathered, version)
    state = gathered.state
    # nothing changed since the last sync (a light moved: drivers carry it): nothing to do
    stamp = (structure_key(state), tuple((m.name, m.classic_shading.full_tree)
                                         for m in materials),
             tuple(sorted((i, t.get(BUILD_KEY, "")) for i, t in groups.index.items())))
    if _last_sync.get("stamp") == stamp and not groups.ensured:
        return groups
    done = {mat.name for mat in built}
    for mat in materials:
        if mat.name in done:
            continue
        m = state.material(mat.name)
        if m.mode == "GOURAUD":
            continue
        users = fragment_nodes.users(mat) if state.objects else ()
        trace(state, m, mat.classic_shading.full_tree, on_part=groups.part, users=users)
    groups.prune()
    _last_sync["stamp"] = (stamp[0], stamp[1], tuple(sorted(
        (i, t.get(BUILD_KEY, "")) for i, t in groups.index.items())))
    return groups


_last_sync = {}
