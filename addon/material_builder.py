"""Generating a classic material's node tree from the equation, through the node backend.

The scene's live values reach the tree through drivers of the built-in Sum kind, with
Transform and Single Property variables: no Python expression, so a saved file follows a
moving light with the extension absent and auto-exec off. Classic colours and coefficients
are constants in the tree; changing them regenerates it (``live.request_rebuild``).
Only nodes named ``Classic:...`` are the extension's: regenerating keeps the user's nodes.
"""

from __future__ import annotations

from ..node_groups.node_backend import PREFIX, NodeBackend, NodeValue, socket_by_name
from .lighting.equation import Surface, finish, shade

SIGNATURE_KEY = "classic_shading_signature"


class DrivenSources:
    """Light and camera values of the material tree, driven by the scene's objects."""

    def __init__(self, gathered):
        self.gathered = gathered
        self.cache = {}

    def _once(self, key, make):
        if key not in self.cache:
            self.cache[key] = make()
        return self.cache[key]

    def _transform_vector(self, B, obj, channel, label):
        node = B.node("ShaderNodeCombineXYZ", label=label)
        for axis in "XYZ":
            fcurve = socket_by_name(node.inputs, axis).driver_add("default_value")
            driver = fcurve.driver
            driver.type = "SUM"
            var = driver.variables.new()
            var.name = f"{channel.lower()}_{axis.lower()}"
            var.type = "TRANSFORMS"
            target = var.targets[0]
            target.id = obj
            target.transform_type = f"{channel}_{axis}"
            target.transform_space = "WORLD_SPACE"
            if channel == "ROT":
                target.rotation_mode = "XYZ"
        return NodeValue(socket_by_name(node.outputs, "Vector"), "V")

    def _rotated_axis(self, B, obj, axis, label):
        euler = self._transform_vector(B, obj, "ROT", f"{label} rotation")
        node = B.node("ShaderNodeVectorRotate", label=label, rotation_type="EULER_XYZ")
        B.feed(socket_by_name(node.inputs, "Vector"), axis)
        B.feed(socket_by_name(node.inputs, "Rotation"), euler)
        B.depth[node.name] = B.depth.get(euler.socket.node.name, 0) + 1
        return NodeValue(socket_by_name(node.outputs, "Vector"), "V")

    def _obj(self, light):
        return self.gathered.light_objects[light.name]

    def light_position(self, B, light):
        return self._once(("pos", light.name), lambda: self._transform_vector(
            B, self._obj(light), "LOC", f"{light.name} position"))

    def light_direction(self, B, light):
        return self._once(("dir", light.name), lambda: self._rotated_axis(
            B, self._obj(light), (0.0, 0.0, 1.0), f"{light.name} direction to light"))

    def spot_direction(self, B, light):
        return self._once(("spot", light.name), lambda: self._rotated_axis(
            B, self._obj(light), (0.0, 0.0, -1.0), f"{light.name} spot direction"))

    def spot_cos_cutoff(self, B, light):
        if light.source_type == "AREA":
            return 0.0  # cutoff 90: a half-space
        def make():
            obj = self._obj(light)
            node = B.node("ShaderNodeMath", label=f"{light.name} spot size",
                          operation="MULTIPLY")
            fcurve = node.inputs[0].driver_add("default_value")
            driver = fcurve.driver
            driver.type = "SUM"
            var = driver.variables.new()
            var.name = "spot_size"
            var.type = "SINGLE_PROP"
            var.targets[0].id_type = "LIGHT"
            var.targets[0].id = obj.data
            var.targets[0].data_path = "spot_size"
            node.inputs[1].default_value = 0.5
            B.depth[node.name] = 0
            half = NodeValue(node.outputs[0], "S")
            return B._math("COSINE", half)
        return self._once(("cos", light.name), make)

    def eye_axis(self, B):
        cam = self.gathered.camera_object
        if cam is None:
            return (0.0, 0.0, 1.0)
        return self._once(("eye",), lambda: self._rotated_axis(
            B, cam, (0.0, 0.0, 1.0), "camera axis (infinite viewer)"))


def remove_generated(tree):
    """Remove the extension's nodes and their drivers; the user's nodes stay."""
    anim = tree.animation_data
    if anim is not None:
        for fcurve in list(anim.drivers):
            if f'nodes["{PREFIX}' in fcurve.data_path:
                anim.drivers.remove(fcurve)
    for node in list(tree.nodes):
        if node.name.startswith(PREFIX):
            tree.nodes.remove(node)


def _geometry_surface(B, two_side):
    geo = B.node("ShaderNodeNewGeometry", label="Geometry")
    B.depth[geo.name] = 0
    P = NodeValue(socket_by_name(geo.outputs, "Position"), "V")
    N = NodeValue(socket_by_name(geo.outputs, "Normal"), "V")
    v = NodeValue(socket_by_name(geo.outputs, "Incoming"), "V")
    if two_side:
        # Blender already turns the normal towards the viewer on back faces: OpenGL's
        # two-sided lighting. The equation must not flip it again.
        return Surface(P=P, n=N, v=v, backfacing=None)
    backfacing = NodeValue(socket_by_name(geo.outputs, "Backfacing"), "S")
    front = B.scale(N, B.sub(1.0, B.mul(2.0, backfacing)))
    return Surface(P=P, n=front, v=v, backfacing=None)


def build_material_tree(mat, gathered, version, full=False):
    """(Re)generate ``mat``'s classic tree for the gathered state; returns the node count."""
    if mat.node_tree is None:
        mat.use_nodes = True
    tree = mat.node_tree
    remove_generated(tree)
    state = gathered.state
    material = state.material(mat.name)
    B = NodeBackend(tree, sources=DrivenSources(gathered), full=full, version=version)
    surface = _geometry_surface(B, state.light_model.two_side)
    primary, secondary = shade(B, state, material, surface, full=full)
    color = finish(B, primary, secondary, state.light_model.clamp)

    emission = B.node("ShaderNodeEmission", label="Classic Emission")
    B._wire(emission, [(socket_by_name(emission.inputs, "Color"), color)])
    socket_by_name(emission.inputs, "Strength").default_value = 1.0
    output = B.node("ShaderNodeOutputMaterial", label="Classic Output", target="ALL")
    B._wire(output, [(socket_by_name(output.inputs, "Surface"),
                      NodeValue(socket_by_name(emission.outputs, "Emission"), "V"))])
    for node in tree.nodes:
        if node.bl_idname == "ShaderNodeOutputMaterial" and node != output:
            node.is_active_output = False
    output.is_active_output = True
    B.layout(x0=-200.0 * (max(B.depth.values(), default=0) + 1), y0=300.0)
    tree[SIGNATURE_KEY] = version
    return len(B.made)
