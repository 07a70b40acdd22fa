"""The scene's live values in a classic tree: drivers on light and camera objects.

Drivers of the built-in Sum kind with Transform and Single Property variables, never a
Python expression, so that a saved file follows a moving light with the extension absent and
auto-exec off. Shared by the material trees (``material_builder``), the shared light groups
(``light_groups``) and the modifier's tree (``modifier_tree``)."""

from __future__ import annotations

from ...node_groups.node_backend import NodeValue, socket_by_name


def exact(fcurve):
    """The driver's value as it is. Blender 5.x gives a new driver F-Curve two keyframes,
    (0, 0) and (1, 1), and evaluates the value through that Bezier curve in float32: values
    below about 1e-4 come out as 0 (a light 1e-6 above a surface lands on it) and others in
    [0, 1] move by an ulp. Without keyframes (4.x has an identity Generator instead) the
    value passes unchanged."""
    points = fcurve.keyframe_points
    for point in reversed(list(points)):
        points.remove(point, fast=True)
    fcurve.update()
    return fcurve


class DrivenSources:
    """Light and camera values of the material tree, driven by the scene's objects."""

    def __init__(self, gathered):
        self.gathered = gathered
        self.cache = {}

    def _once(self, key, make):
        if key not in self.cache:
            self.cache[key] = make()
        return self.cache[key]

    @staticmethod
    def _drive(obj, channel, components):
        """Drive ``components`` ((socket, index or None) for X, Y, Z) with ``obj``'s world
        location (``channel`` LOC: Transform variables) or its world matrix's column
        ``channel`` (an int: Single Property variables on matrix_world[column][row])."""
        for axis, (sock, index) in zip("XYZ", components):
            fcurve = exact(sock.driver_add("default_value") if index is None else
                           sock.driver_add("default_value", index))
            driver = fcurve.driver
            driver.type = "SUM"
            var = driver.variables.new()
            target = var.targets[0]
            if channel == "LOC":
                var.name = f"loc_{axis.lower()}"
                var.type = "TRANSFORMS"
                target.id = obj
                target.transform_type = f"LOC_{axis}"
                target.transform_space = "WORLD_SPACE"
            else:
                var.name = f"axis_{axis.lower()}"
                var.type = "SINGLE_PROP"
                target.id_type = "OBJECT"
                target.id = obj
                target.data_path = f"matrix_world[{channel}][{'xyz'.index(axis.lower())}]"

    def _transform_vector(self, B, obj, channel, label):
        node = B.node("ShaderNodeCombineXYZ", label=label)
        self._drive(obj, channel, [(socket_by_name(node.inputs, a), None) for a in "XYZ"])
        return NodeValue(socket_by_name(node.outputs, "Vector"), "V")

    def _z_axis(self, B, obj, label):
        """``obj``'s local +Z in world space, as OpenGL and the state take it (the world
        matrix's third column, scale included): a Combine XYZ of three driven values, which
        Cycles folds into a constant like the Vector Math after it (it never folds a Vector
        Rotate: that would run at every sample)."""
        return self._transform_vector(B, obj, 2, label)

    def _obj(self, light):
        return self.gathered.light_objects[light.name]

    def light_position(self, B, light):
        return self._once(("pos", light.name), lambda: self._transform_vector(
            B, self._obj(light), "LOC", f"{light.name} position"))

    def light_direction(self, B, light):
        return self._once(("dir", light.name), lambda: self._z_axis(
            B, self._obj(light), f"{light.name} direction to light"))

    def spot_direction(self, B, light):
        # the unit direction the spot shines in: -Z, normalized (constants for Cycles)
        return self._once(("spot", light.name), lambda: B.neg(B.normalize(self._z_axis(
            B, self._obj(light), f"{light.name} spot axis (+Z)"))))

    def spot_cos_cutoff(self, B, light):
        if light.source_type == "AREA":
            return 0.0  # cutoff 90: a half-space
        def make():
            obj = self._obj(light)
            node = B.node("ShaderNodeMath", label=f"{light.name} spot size",
                          operation="MULTIPLY")
            fcurve = exact(node.inputs[0].driver_add("default_value"))
            driver = fcurve.driver
            driver.type = "SUM"
            var = driver.variables.new()
            var.name = "spot_size"
            var.type = "SINGLE_PROP"
            var.targets[0].id_type = "LIGHT"
            var.targets[0].id = obj.data
            var.targets[0].data_path = "spot_size"
            node.inputs[1].default_value = 0.5
            B.place(node)
            half = NodeValue(node.outputs[0], "S")
            return B.math("COSINE", half)
        return self._once(("cos", light.name), make)

    def camera_position(self, B):
        cam = self.gathered.camera_object
        return self._once(("campos",), lambda: self._transform_vector(
            B, cam, "LOC", "camera position"))

    def eye_axis(self, B):
        cam = self.gathered.camera_object
        if cam is None:
            return (0.0, 0.0, 1.0)
        return self._once(("eye",), lambda: B.normalize(self._z_axis(
            B, cam, "camera axis (infinite viewer)")))
