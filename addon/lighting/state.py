"""The scene's classic lighting as plain data, read from Blender once and checked once.

Every backend (the node trees, the numpy bake, the reference renderer, the exporters) is a
function of a ``LightingState``. Nothing here imports bpy, so the tests and the exporters can
build states by hand. Positions and directions are in Blender's world space (Z up): lighting
is invariant under the rigid view transform, so world space gives what eye space gives.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field

DIRECTIONAL, POINT, SPOT = "DIRECTIONAL", "POINT", "SPOT"
LIGHT_TYPES = (DIRECTIONAL, POINT, SPOT)
PHONG, BLINN_PHONG = "PHONG", "BLINN_PHONG"
SPECULAR_MODELS = (PHONG, BLINN_PHONG)
FLAT, GOURAUD, PIXEL = "FLAT", "GOURAUD", "PIXEL"  # the file format writes them lower case
SHADING_MODES = (FLAT, GOURAUD, PIXEL)
FLAT_RULES = ("CENTER", "PROVOKING")  # the polygon's centre and facet normal, or OpenGL's
NORMAL_METHODS = ("BLENDER", "AVERAGE", "AREA", "ANGLE")
SINGLE_COLOR, SEPARATE_SPECULAR_COLOR = "SINGLE_COLOR", "SEPARATE_SPECULAR_COLOR"
COLOR_CONTROLS = (SINGLE_COLOR, SEPARATE_SPECULAR_COLOR)


class StateError(ValueError):
    """Invalid lighting input. The message names the object and the value."""

    def __init__(self, owner: str, key: str, value, why: str):
        self.owner, self.key, self.value = owner, key, value
        super().__init__(f"{owner}: {key} = {value!r} {why}")


@dataclass
class Light:
    """One light as OpenGL sees it (OpenGL 2.1, section 2.14.1).

    ``position`` is the light's location for POINT and SPOT; ``direction`` points from the
    scene TOWARDS a DIRECTIONAL light (OpenGL's w = 0 position). ``spot_direction`` is the
    direction the spot shines in. ``spot_cutoff`` is OpenGL's half-angle in degrees.
    """

    name: str
    type: str = POINT
    ambient: tuple = (0.0, 0.0, 0.0, 1.0)
    diffuse: tuple = (1.0, 1.0, 1.0, 1.0)
    specular: tuple = (1.0, 1.0, 1.0, 1.0)
    position: tuple = (0.0, 0.0, 1.0)
    direction: tuple = (0.0, 0.0, 1.0)
    spot_direction: tuple = (0.0, 0.0, -1.0)
    spot_cutoff: float = 180.0
    spot_exponent: float = 0.0
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0
    fixed_to: str = "world"
    source_type: str = ""  # Blender's light type where it differs (AREA), for warnings

    @property
    def positional(self) -> bool:
        return self.type != DIRECTIONAL

    @property
    def attenuated(self) -> bool:
        return self.positional and (
            self.constant_attenuation != 1.0
            or self.linear_attenuation != 0.0
            or self.quadratic_attenuation != 0.0
        )

    @property
    def has_cone(self) -> bool:
        return self.type == SPOT and self.spot_cutoff != 180.0


@dataclass
class Material:
    """One material's classic coefficients (``glMaterialfv``) and shading choices."""

    name: str
    emission: tuple = (0.0, 0.0, 0.0, 1.0)
    ambient: tuple = (0.2, 0.2, 0.2, 1.0)
    diffuse: tuple = (0.8, 0.8, 0.8, 1.0)
    specular: tuple = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0
    specular_model: str = BLINN_PHONG
    mode: str = PIXEL
    flat_rule: str = "CENTER"
    vertex_normals: str = "BLENDER"


@dataclass
class LightModel:
    """``glLightModel`` state plus the one fidelity switch OpenGL fixes: clamping."""

    ambient: tuple = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False
    two_side: bool = False
    color_control: str = SINGLE_COLOR
    clamp: bool = True


@dataclass
class Camera:
    """A pinhole (or orthographic) camera in world space.

    ``matrix_world`` is the camera's rigid 4x4 world matrix (looking down its local -Z).
    ``frame`` is (left, right, bottom, top) of the image plane at distance 1 for a
    perspective camera, or at any distance for an orthographic one.
    """

    name: str
    matrix_world: tuple
    frame: tuple
    resolution: tuple = (64, 64)
    ortho: bool = False
    clip_start: float = 0.1
    clip_end: float = 100.0

    @property
    def location(self):
        return tuple(self.matrix_world[i][3] for i in range(3))

    @property
    def axis_z(self):
        """The camera's +Z axis: OpenGL's eye-space (0, 0, 1), towards an infinite viewer."""
        return tuple(self.matrix_world[i][2] for i in range(3))


@dataclass
class LightingState:
    lights: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    light_model: LightModel = field(default_factory=LightModel)
    camera: Camera | None = None

    def material(self, name: str) -> Material:
        for m in self.materials:
            if m.name == name:
                return m
        raise KeyError(name)

    def validate(self) -> "LightingState":
        """Raise StateError for the first bad value; return self so calls can chain."""
        validate_light_model(self.light_model)
        names = set()
        for light in self.lights:
            validate_light(light)
            if light.name in names:
                raise StateError(light.name, "name", light.name, "is used by two lights")
            names.add(light.name)
        for material in self.materials:
            validate_material(material)
        if self.camera is not None:
            validate_camera(self.camera)
        return self


def _finite(owner, key, value):
    if isinstance(value, (str, bytes, bool)) or value is None:
        raise StateError(owner, key, value, "is not a number")
    try:
        ok = math.isfinite(float(value))
    except (TypeError, ValueError):
        raise StateError(owner, key, value, "is not a number") from None
    if not ok:
        raise StateError(owner, key, value, "is not finite")


def _vector(owner, key, value, size):
    try:
        items = tuple(value)
    except TypeError:
        raise StateError(owner, key, value, f"is not a list of {size} numbers") from None
    if len(items) != size:
        raise StateError(owner, key, value, f"has {len(items)} components, not {size}")
    for i, x in enumerate(items):
        _finite(owner, f"{key}[{i}]", x)


MAX_COORDINATE = 1e18  # squared distances stay inside float32 (3.4e38) in the node trees


def _coordinates(owner, key, value):
    _vector(owner, key, value, 3)
    for i, x in enumerate(value):
        if abs(float(x)) > MAX_COORDINATE:
            raise StateError(owner, f"{key}[{i}]", x,
                             f"is too far from the origin (more than {MAX_COORDINATE:g})")


MAX_COLOR = 1e30
# Blender stores colours in float32: its 1e30 is 1.0000000150474662e+30, which is still 1e30
_MAX_COLOR_FLOAT32 = struct.unpack("f", struct.pack("f", MAX_COLOR))[0]


def _color(owner, key, value):
    _vector(owner, key, value, 4)
    for i, x in enumerate(value):
        if abs(float(x)) > max(MAX_COLOR, _MAX_COLOR_FLOAT32):
            raise StateError(owner, f"{key}[{i}]", x, f"is beyond +-{MAX_COLOR:g}")


def _nonzero_direction(owner, key, value):
    _vector(owner, key, value, 3)
    if not any(float(x) != 0.0 for x in value) or not math.isfinite(math.hypot(*value)):
        raise StateError(owner, key, value, "is not a usable direction (zero length)")


def validate_light(light: Light) -> None:
    o = light.name or "<unnamed light>"
    if not isinstance(light.name, str) or not light.name:
        raise StateError(o, "name", light.name, "must be a non-empty string")
    if light.type not in LIGHT_TYPES:
        raise StateError(o, "type", light.type, f"is not one of {', '.join(LIGHT_TYPES)}")
    for key in ("ambient", "diffuse", "specular"):
        _color(o, key, getattr(light, key))
    _coordinates(o, "position", light.position)
    _nonzero_direction(o, "direction", light.direction)
    _nonzero_direction(o, "spot_direction", light.spot_direction)
    for key in ("constant_attenuation", "linear_attenuation", "quadratic_attenuation"):
        value = getattr(light, key)
        _finite(o, key, value)
        if value < 0:
            raise StateError(o, key, value, "is negative (OpenGL requires >= 0)")
    _finite(o, "spot_cutoff", light.spot_cutoff)
    if not (0.0 <= light.spot_cutoff <= 90.0 or light.spot_cutoff == 180.0):
        raise StateError(o, "spot_cutoff", light.spot_cutoff, "is outside 0..90 and not 180")
    _finite(o, "spot_exponent", light.spot_exponent)
    if light.spot_exponent < 0:
        raise StateError(o, "spot_exponent", light.spot_exponent, "is negative")
    if light.fixed_to not in ("world", "camera"):
        raise StateError(o, "fixed_to", light.fixed_to, "is not 'world' or 'camera'")


def validate_material(m: Material) -> None:
    o = m.name or "<unnamed material>"
    if not isinstance(m.name, str) or not m.name:
        raise StateError(o, "name", m.name, "must be a non-empty string")
    for key in ("emission", "ambient", "diffuse", "specular"):
        _color(o, key, getattr(m, key))
    _finite(o, "shininess", m.shininess)
    if m.shininess < 0:
        raise StateError(o, "shininess", m.shininess, "is negative")
    if m.specular_model not in SPECULAR_MODELS:
        raise StateError(o, "specular_model", m.specular_model, "is not PHONG or BLINN_PHONG")
    if m.mode not in SHADING_MODES:
        raise StateError(o, "mode", m.mode, f"is not one of {', '.join(SHADING_MODES)}")
    if m.flat_rule not in FLAT_RULES:
        raise StateError(o, "flat_rule", m.flat_rule, f"is not one of {', '.join(FLAT_RULES)}")
    if m.vertex_normals not in NORMAL_METHODS:
        raise StateError(o, "vertex_normals", m.vertex_normals,
                         f"is not one of {', '.join(NORMAL_METHODS)}")


def validate_light_model(lm: LightModel) -> None:
    _color("light model", "ambient", lm.ambient)
    if lm.color_control not in COLOR_CONTROLS:
        raise StateError("light model", "color_control", lm.color_control, "is unknown")


def validate_camera(c: Camera) -> None:
    o = c.name or "<camera>"
    for i, row in enumerate(c.matrix_world):
        _vector(o, f"matrix_world[{i}]", row, 4)
    _vector(o, "frame", c.frame, 4)
    left, right, bottom, top = c.frame
    if not (right > left and top > bottom):
        raise StateError(o, "frame", c.frame, "is empty")
    w, h = c.resolution
    if int(w) < 1 or int(h) < 1:
        raise StateError(o, "resolution", c.resolution, "must be at least 1x1")
