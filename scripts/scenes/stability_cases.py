"""Stiff and extreme cases of the classic lighting equation, for ``scripts/stability.py``.

Each case is a scene built from nothing with ``scenes/builders.py`` (and, where Blender
cannot hold a value, an edit of the gathered state), what it stresses, and how its
tolerance follows from float32 and from the case's conditioning.

How every tolerance is derived (the same rule for every case; ``stability.tolerance``)
------------------------------------------------------------------------------------------
float32 rounds each value to a relative error of at most u = 2^-24 = 6.0e-8. A stable
float32 evaluation of the equation gives, at best, the exact result for inputs that are each
off by a few u: its error is u times the condition number of the case. That condition
number is measured, not guessed: the float64 reference is re-evaluated with ONE input at a
time moved by its float32 representation error, both ways, and the changes are summed
(a worst-case first-order bound, which also sees the steps of the equation: the n.l > 0
gate, the spot cone, max(x, 0)):

    tol(pixel) = 4 * sum_i max(|ref(x_i + d_i) - ref(x)|, |ref(x_i - d_i) - ref(x)|)
                 + 64 u max(1, |ref|)                          (the arithmetic floor)

with d_i: colours, attenuation coefficients, shininess, spot exponent: u relative;
directions (light, spot, camera axis): u per component; the normal and the view vector: a
turn of u per component (a direction error; their length is no input); light positions:
u |L - camera| per component; cos(cutoff): u theta sin(theta), the input being the float32
spot size (the float32 rounding of the cosine itself is the cone test's weakness, not the
problem's, and is not allowed for); the normal also sqrt(18)/(2 x 32767) = 6.5e-5 on bpy 5.x
for smooth normals (Cycles stores them octahedrally in 2 x 16-bit integers; measured 3.8e-5)
and 1/511 for EEVEE (10-bit packed normals); the shaded point P:

- renderers (Cycles, EEVEE): u (|P| + |P - camera|) per component (EEVEE: 4 times that, P
  rebuilt from its depth buffer by four float32 steps). Both hand the shader a world-space
  float32 position, computed from world-space float32 vertices: at 1e6 units from the
  origin its spacing is 0.0625, and no node can recover the lost digits (l = L - P is
  already exact in float32 there: Sterbenz). Near the origin this is the renderer's own
  input error, and the tolerance carries it; for the scenes 1e6 and 1e7 away
  (``world_positions``) the tolerance is the problem's (u |P - camera|, as the bake's) and
  the renderers' error is a known limit held under a ceiling (``Limit``).
- numpy bake: u |P - camera| per component. The bake has the float64 positions, so it can
  and must work in coordinates relative to the camera, where float32 keeps them exact.

4 (``stability.ROUNDINGS_PER_INPUT``) is the backward error, in u, that a stable float32
evaluation puts on each input (about 4 roundings act on an input on its way to a colour);
64 u (3.8e-6, ``stability.FLOOR_ROUNDINGS``) is the floor for the roundings that are no
input's: the cases' programs have 9 to 28 steps, at most about 2.3 scalar roundings each on
a path. EEVEE adds 2^-10 |ref| (its film is half float: one step) and saturates at 65504
(half float's largest value). stability.py states each constant as that formula.

Known limits (``Case.limits``), not made stable and held under a ceiling so that they may
not get worse: the renderers' float32 world positions 1e6 and 1e7 from the origin (worst
error under 0.035 and 0.44 in Cycles, 0.095 and 0.57 in EEVEE), and the bake's float32
cone test below 0.02 degrees (every point over tolerance within ``FLOAT32_CONE`` = sqrt(8 u) =
6.9e-4 rad of the axis). Where a case's conditioning is known in closed form, the docstring
gives it as a check: e.g. a highlight of shininess s moves by about sqrt(s) u for a u turn of
its vectors (its width is sqrt(8/s) rad), but by s u if the power is taken of a rounded n.h
near 1 (a float32 unit vector is 1 +- u long), which is why the equation evaluates sharp lobes
in a stable form.

The export has no arithmetic: its tolerance is float32 rounding of each number written
(u relative), no NaN or Infinity, and the JSON must re-import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import bpy

from scenes import builders as scenes

U = 2.0 ** -24


@dataclass(frozen=True)
class Limit:
    """A known limit of one backend, not made stable, held under a ceiling so that it may
    not get worse: ``error`` bounds the worst error; ``cone`` bounds the angle (radians)
    from a spot's axis of every point over its tolerance."""

    reason: str
    error: float | None = None
    cone: float | None = None


# float32's cone test: -l.s, a float32 dot product of float32 unit vectors, is within about
# 4 u of its exact value (2 u from normalizing l, 2 u from the dot product), and cos(cutoff)
# rounds to 1 below 0.02 degrees; so a point is inside a cone of cutoff ~0 when
# 1 - theta^2 / 2 >= 1 - 4 u: theta <= sqrt(8 u) = 6.9e-4 rad. No point farther from the
# axis may be lit.
FLOAT32_CONE = math.sqrt(8.0 * 2.0 ** -24)


@dataclass
class Case:
    name: str
    stresses: str
    build: object  # (resolution) -> scene
    edit_state: object = None  # state -> state, for values Blender cannot hold
    renders: bool = True  # False: Blender cannot represent the case (bake and export only)
    why_no_render: str = ""
    smooth: bool = False  # smooth-shaded mesh (5.x compact normals)
    mask: str = "interior"  # "interior" (same surface around) or "triangles" (same triangle)
    extra_points: object = None  # state -> [(material name, P (N,3), n (N,3))] for the bake
    eevee: bool = False  # one of the few EEVEE cases of the report
    notes: str = ""
    world_positions: bool = False  # far from the origin: the renderers' float32 world positions
    limits: dict = field(default_factory=dict)  # backend -> Limit (known, held under a ceiling)
    resolution: tuple = None  # the render's, where the suite's 32 x 32 shows too few pixels


# --- scene pieces ---------------------------------------------------------------------------

def _base(resolution, ambient=(0.2, 0.2, 0.2, 1.0), local_viewer=True, clamp=True):
    scenes.clear()
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.classic_shading.ambient = ambient
    scene.classic_shading.local_viewer = local_viewer
    scene.classic_shading.clamp = clamp
    return scene


def _ortho_down(center=(0.0, 0.0), size=3.0, height=2.0, resolution=(32, 32)):
    """An orthographic camera looking straight down -Z at (center, 0), ``size`` wide."""
    cam = scenes.add_camera(location=(center[0], center[1], height), rotation=(0.0, 0.0, 0.0),
                            resolution=resolution)
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = size
    cam.data.clip_start, cam.data.clip_end = 1e-3, 10.0 * height
    return cam


def _perspective(location=(0.0, -4.0, 3.0), target=(0.0, 0.0, 0.0), lens=35.0,
                 resolution=(32, 32), clip=(0.1, 100.0)):
    from mathutils import Vector

    cam = scenes.add_camera(location=location, lens=lens, resolution=resolution)
    direction = Vector(target) - Vector(location)
    cam.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    cam.data.clip_start, cam.data.clip_end = clip
    return cam


def _material(**kw):
    base = dict(use=True, ambient=(0.1, 0.1, 0.1, 1.0), diffuse=(0.3, 0.25, 0.2, 1.0),
                specular=(0.6, 0.6, 0.6, 1.0), shininess=8.0)
    base.update(kw)
    return scenes.add_material("Stiff", **base)


def _plane(mat, size=4.0, location=(0.0, 0.0, 0.0)):
    return scenes.add_plane("Plane", location=location, size=size, material=mat)


def _lobe_frame(shininess, height):
    """Width of an ortho frame holding +-3 widths of a Blinn-Phong lobe seen from above."""
    if shininess <= 1.0:
        return 3.0
    return min(3.0, 6.0 * height * math.tan(min(math.sqrt(8.0 / shininess), 1.0)))


# --- the cases -------------------------------------------------------------------------------

def shininess_case(s, model="BLINN_PHONG"):
    """Shininess ``s``: a point light straight above a plane, seen from straight above (v =
    (0, 0, 1)), the frame holding +-3 lobe widths (sqrt(8/s) rad). Conditioning: the lobe
    (n.h)^s = exp(-s theta^2/8) moves by s theta/4 per radian of theta, at most 0.6 sqrt(s)
    u for a u change of the vectors: tol ~ 4 * 0.6 sqrt(s) u k_s I_s. A power of a float32
    n.h near 1 (spacing u) instead errs by s u: 0.6 at s = 1e7."""
    height = 1.0
    tag = "phong" if model == "PHONG" else "shininess"

    def build(resolution):
        scene = _base(resolution, ambient=(0.0, 0.0, 0.0, 1.0))
        _ortho_down(size=_lobe_frame(s, height), resolution=resolution)
        mat = _material(shininess=s, specular_model=model)
        _plane(mat)
        scenes.add_light("Lamp", "POINT", (0.0, 0.0, height))
        return scene

    label = f"{s:g}"
    return Case(f"{tag} {label}", f"{model.replace('_', '-').lower()} exponent {label}"
                + ("; v.r within 1e-7 of 1 at the lobe's centre" if model == "PHONG" else
                   ("; no power evaluated (f k_s I_s)" if s == 0 else
                    "; n.h within 1e-7 of 1 at the lobe's centre" if s >= 1e5 else "")),
                build, eevee=(s == 128.0 and model == "BLINN_PHONG"))


def grazing_sun_case(name, angle_from_normal, stresses, shininess=1.0, local_viewer=True,
                     overhead=False):
    """A Sun at ``angle_from_normal`` (radians, about X) from the plane's normal (0, 0, 1):
    n.l = cos(angle) exactly as float32 trigonometry of the float32 angle gives it. The
    gate f = (n.l > 0) is a step; the case is well conditioned as long as n.l is far from
    0 compared with its own rounding (relative u here, since n is exactly (0, 0, 1)).
    ``overhead``: an orthographic camera straight above (v = n), so that a sharp highlight
    fills the frame: with the Sun 4.5e-4 rad off the normal and shininess 1e7, n.h = 1 -
    2.5e-8 and (n.h)^s = 0.78, a value a float32 n.h (spacing 6e-8) cannot give."""

    def build(resolution):
        scene = _base(resolution, local_viewer=local_viewer)
        if overhead:
            _ortho_down(size=3.0, resolution=resolution)
        else:
            _perspective(location=(0.0, -3.0, 3.0), resolution=resolution)
        mat = _material(shininess=shininess)
        _plane(mat)
        scenes.add_light("Sun", "SUN", (0.0, 0.0, 5.0), rotation=(angle_from_normal, 0.0, 0.0))
        return scene

    return Case(name, stresses, build)


def vr_zero_case(shininess):
    """Phong, v.r crossing 0 inside the image: a Sun at 45 degrees, the local viewer at
    right angles to the mirror direction in the middle of the frame. max(v.r, 0)^s is a
    step of height (u)^s at v.r = 0 for s < 1 (0.98 at s = 1e-3): pixels within float32
    reach of the crossing are undecidable, which the perturbed tolerance shows."""

    def build(resolution):
        scene = _base(resolution)
        # mirror direction of a light at 45 degrees (towards -Y, up): r = (0, +s45, c45);
        # a viewer along (0, -s45, c45) from the plane's centre is at right angles to it.
        d = 3.0
        _perspective(location=(0.0, -d * math.sin(math.pi / 4), d * math.cos(math.pi / 4)),
                     resolution=resolution, lens=30.0)
        mat = _material(shininess=shininess, specular_model="PHONG")
        _plane(mat)
        scenes.add_light("Sun", "SUN", (0.0, 0.0, 5.0), rotation=(math.pi / 4, 0.0, 0.0))
        return scene

    return Case(f"phong v.r = 0, s {shininess:g}",
                f"v.r within 1e-7 of 0 along a line of the image, exponent {shininess:g}",
                build)


def light_height_case(height, name, stresses, attenuation=(1.0, 0.0, 0.0), colors=None):
    """A point light ``height`` above a plane (z = 0 exactly: P.z is exactly 0 there in
    float32 too), inside the frame. n.l = height / distance: exactly 0 on the surface (no
    diffuse, no highlight: f = 0), tiny but positive at 1e-6 (the gate must stay on)."""

    def build(resolution):
        scene = _base(resolution)
        _perspective(location=(0.0, -3.5, 2.5), resolution=resolution)
        mat = _material(shininess=8.0)
        _plane(mat)
        k_c, k_l, k_q = attenuation
        light_colors = colors or {}
        scenes.add_light("Lamp", "POINT", (0.25, 0.5, height), ambient=(0.3, 0.3, 0.3, 1.0),
                         constant_attenuation=k_c, linear_attenuation=k_l,
                         quadratic_attenuation=k_q, **light_colors)
        return scene

    def extra(state):
        # bake points exactly at the light, and 1e-20 / 1e-30 / 1e-6 from it
        import numpy as np

        L = np.asarray(state.lights[0].position, dtype=np.float64)
        offsets = np.array([[0, 0, 0], [1e-20, 0, 0], [0, 1e-30, 0], [1e-6, -1e-6, 0],
                            [0.1, 0.0, 0.0]])
        P = L[None, :] + offsets
        n = np.tile([0.0, 0.0, 1.0], (len(P), 1))
        return [("Stiff", P, n)]

    return Case(name, stresses, build, extra_points=extra)


def attenuation_case(name, stresses, k, light_colors, notes="", clamp=True):
    """A point light 1.2 above a plane with attenuation ``k``: the denominator's floor (an
    attenuation of up to 1e30) against tiny and huge colours."""

    def build(resolution):
        scene = _base(resolution, ambient=(0.0, 0.0, 0.0, 1.0), clamp=clamp)
        _perspective(location=(0.0, -3.5, 2.5), resolution=resolution)
        mat = _material(shininess=16.0)
        _plane(mat)
        scenes.add_light("Lamp", "POINT", (0.3, 0.2, 1.2), constant_attenuation=k[0],
                         linear_attenuation=k[1], quadratic_attenuation=k[2], **light_colors)
        return scene

    return Case(name, stresses, build, notes=notes)


def color_case(name, stresses, material, light, clamp=True, eevee=False):
    """Colours at the ends of the float32 range on a smooth sphere half in the dark (n.l <
    0 on its far side: a 1e60 product times max(n.l, 0) = 0 is NaN in float32 unless the
    folded constant is kept inside the float32 range)."""

    def build(resolution):
        scene = _base(resolution, ambient=(0.2, 0.2, 0.2, 1.0), clamp=clamp)
        _perspective(location=(0.0, -6.0, 0.0), target=(0.0, 0.0, 0.0), lens=50.0,
                     resolution=resolution)
        mat = _material(**material)
        scenes.add_sphere(material=mat, segments=32, rings=16)
        scenes.add_light("Sun", "SUN", (0, 0, 5), rotation=(0.0, math.radians(80), 0.0),
                         **light)
        return scene

    return Case(name, stresses, build, smooth=True, eevee=eevee)


def far_case(offset):
    """The whole scene at (offset, offset, 0): a 4x4 plane whose corners are exact float32
    numbers (so Cycles' world-space vertices are the reference's), a point light 1.5 above
    it, a local viewer 5 away. The renderers' P has a spacing of ulp(offset) (0.0625 at
    1e6, 1 at 1e7): l = L - P is off by ulp/2 / |L - P| (2e-2 and 0.3), inherent to them
    and carried by their tolerance. The bake has float64 positions and works relative to
    the camera: its tolerance is float32's at 5 units (1e-7)."""
    o = float(offset)

    def build(resolution):
        scene = _base(resolution)
        _perspective(location=(o, o - 4.0, 3.0), target=(o, o, 0.0), resolution=resolution,
                     clip=(0.5, 50.0))
        mat = _material(shininess=16.0)
        _plane(mat, size=4.0, location=(o, o, 0.0))
        scenes.add_light("Lamp", "POINT", (o + 0.5, o - 0.5, 1.5), linear_attenuation=0.1)
        return scene

    # Known limit of the renderers, held under a ceiling: they hand the shader P in world
    # space float32, spaced ulp(offset) (0.0625 at 1e6, 1 at 1e7), which no node can undo;
    # the first-order effect of that spacing is stability.py's "world_ratio" (the worst
    # error within it: 0.14 and 0.43 for Cycles, 0.11 and 0.43 for EEVEE). Ceilings: the worst
    # error measured on bpy 4.2.23 and 5.3.1 (the same on both: Cycles 0.028 at 1e6, 0.35 at
    # 1e7; EEVEE 0.076 and 0.455, its P rebuilt from depth) with a quarter of headroom (the
    # renderers' own intersection code may round differently between versions), so that it
    # cannot grow unnoticed.
    cycles, eevee = {1e6: (0.035, 0.095), 1e7: (0.44, 0.57)}[float(offset)]
    why = "renderers' float32 world-space positions"
    return Case(f"scene at {offset:.0e}", "cancellation in L - P and in the view vector at "
                f"{offset:.0e} units from the origin", build, eevee=(offset == 1e6),
                world_positions=True,
                limits={"cycles": Limit(why, error=cycles), "eevee": Limit(why, error=eevee)})


def scale_case(name, stresses, scale, rotation=(0.0, 0.0, 0.0)):
    """A smooth sphere whose object transform scales by ``scale`` (non-uniform, negative):
    Blender hands Cycles normals through the normal matrix (inverse transpose); the bake
    uses the same. Camera and light scale with the object (so the picture is the same)."""
    size = max(abs(s) for s in scale)

    def build(resolution):
        scene = _base(resolution)
        _perspective(location=(0.0, -6.0 * size, 1.5 * size), resolution=resolution,
                     clip=(0.05 * size, 100.0 * size))
        mat = _material(shininess=20.0)
        obj = scenes.add_sphere(material=mat, segments=32, rings=16)
        obj.scale = scale
        obj.rotation_euler = rotation
        scenes.add_light("Lamp", "POINT", (2.0 * size, -3.0 * size, 2.5 * size),
                         quadratic_attenuation=0.02 / size ** 2)
        return scene

    # small in the frame (a few dozen pixels at 32 x 32, one for (1, 3, 0.2)): rendered at
    # 96 x 96 so that the comparison covers the surface (82 to 614 pixels)
    return Case(name, stresses, build, smooth=True, resolution=(96, 96))


def degenerate_mesh_case():
    """A smooth grid with zero-area faces (collapsed rows: repeated vertex positions and a
    sliver of three collinear vertices). Their facet normal is 0: no NaN may reach a vertex
    normal, a colour or a pixel."""

    def build(resolution):
        scene = _base(resolution)
        _perspective(location=(0.0, -3.0, 3.0), resolution=resolution)
        mat = _material(shininess=12.0)
        verts, faces = [], []
        n = 5
        for j in range(n):
            y = -1.0 + 2.0 * j / (n - 1)
            if j == 2:
                y = -1.0 + 2.0 * 1 / (n - 1)  # row 2 collapses onto row 1: zero-area faces
            for i in range(n):
                x = -1.0 + 2.0 * i / (n - 1)
                verts.append((x, y, 0.1 * x * x))
        for j in range(n - 1):
            for i in range(n - 1):
                a = j * n + i
                faces.append((a, a + 1, a + n + 1, a + n))
        k = len(verts)
        verts += [(1.2, -1.0, 0.0), (1.4, -1.0, 0.0), (1.6, -1.0, 0.0)]  # collinear sliver
        faces.append((k, k + 1, k + 2))
        scenes.add_mesh("Degenerate", verts, faces, material=mat, smooth=True)
        scenes.add_light("Lamp", "POINT", (0.5, -1.0, 1.5))
        return scene

    # 96 x 96: at 32 x 32 one pixel has all its neighbours on its own triangle (594 here)
    return Case("zero-area faces", "facet normals of length 0 among smooth faces", build,
                smooth=True, mask="triangles", resolution=(96, 96))


def custom_normals_case():
    """Custom split normals of length 0 and 5 (Blender's normals_split_custom_set takes 0
    as 'the automatic normal' and normalizes the others), on a smooth grid."""

    def build(resolution):
        scene = _base(resolution)
        _perspective(location=(0.0, -3.0, 3.0), resolution=resolution)
        mat = _material(shininess=12.0)
        obj = scenes.add_grid("Custom", size=2.0, cuts=4, material=mat)
        mesh = obj.data
        custom = []
        for loop in mesh.loops:
            v = mesh.vertices[loop.vertex_index].co
            if abs(v.x) < 1e-6:
                custom.append((0.0, 0.0, 0.0))  # zero length
            else:
                custom.append((5.0 * 0.2 * v.x, 0.0, 5.0))  # length ~5, tilted
        if bpy.app.version < (4, 1, 0):
            mesh.use_auto_smooth = True
        mesh.normals_split_custom_set(custom)
        scenes.add_light("Lamp", "POINT", (0.3, -0.8, 1.6))
        return scene

    def extra(state):
        import numpy as np

        # the bake on zero-length and non-unit normals given directly
        P = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.0, 0.5, 0.0]])
        n = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 5.0], [1e-30, 0.0, 1e-30]])
        return [("Stiff", P, n)]

    return Case("custom normals 0 and 5", "zero-length and non-unit custom normals", build,
                smooth=True, extra_points=extra)


def spot_case(cutoff, exponent=2.0, name=None, stresses=None):
    """A spot straight above a plane, pointing down, its cone edge inside the frame. The
    cone test -l.s >= cos(cutoff) is a step: pixels within float32 reach of the edge are
    undecidable (the perturbed tolerance shows it). Blender's spot size is 1 to 180 degrees
    (cutoff 0.5 to 90): smaller cutoffs and 180 are set on the gathered state (bake and
    export only). A cutoff of 1e-4 degrees is below what a float32 cosine can resolve
    (cos 1e-4 deg rounds to 1: every float32 backend's cone, and OpenGL's, is then 3.5e-4
    rad wide): not made stable, stated (tests/renders/test_stability.py KNOWN_LIMITS)."""
    blender_cutoff = min(max(cutoff, 0.5), 90.0) if cutoff != 180.0 else 45.0
    height = 1.0
    frame = 3.0 if blender_cutoff >= 45 else max(0.2, 3.0 * height *
                                                 math.tan(math.radians(blender_cutoff)))

    def build(resolution):
        scene = _base(resolution)
        _ortho_down(size=frame, resolution=resolution)
        mat = _material(shininess=10.0)
        _plane(mat, size=4.0)
        scenes.add_light("Spot", "SPOT", (0.0, 0.0, height), rotation=(0.0, 0.0, 0.0),
                         spot_size=math.radians(2.0 * blender_cutoff), spot_exponent=exponent,
                         ambient=(0.1, 0.1, 0.1, 1.0))
        return scene

    def extra(state):
        # bake points at chosen angles from the spot's axis: on it, 1e-6 .. 2e-4 rad off it
        # (inside a cone of 1e-4 degrees = 1.7e-6 rad, or not), and 0.1 % either side of the
        # cone's edge
        import numpy as np

        theta = math.radians(min(state.lights[0].spot_cutoff, 89.0))
        angles = [0.0, 1e-6, 1e-5, 2e-4, theta * 0.999, theta * 1.001]
        P = np.array([[height * math.tan(a), 0.0, 0.0] for a in angles])
        n = np.tile([0.0, 0.0, 1.0], (len(P), 1))
        return [("Stiff", P, n)]

    representable = 0.5 <= cutoff <= 90.0
    edit = None
    if not representable:
        def edit(state, cutoff=cutoff):
            for light in state.lights:
                if light.type == "SPOT":
                    light.spot_cutoff = float(cutoff)
            return state
    limits = {}
    if cutoff < 0.02:  # below what a float32 cosine resolves: a known limit of the bake
        limits["bake"] = Limit("float32 cone test (cos cutoff rounds to 1)", cone=FLOAT32_CONE)
    return Case(name or f"spot cutoff {cutoff:g}",
                stresses or f"spot cutoff {cutoff:g} degrees, exponent {exponent:g}",
                build, edit_state=edit, renders=representable, extra_points=extra,
                limits=limits,
                why_no_render="" if representable else
                "Blender's spot size is 1..180 degrees (cutoff 0.5..90)")


def spot_exponent_case(exponent):
    """Spot exponent e: (-l.s)^e is a lobe like shininess (width sqrt(2/e) rad), framed."""
    height = 1.0
    width = 3.0 if exponent < 1 else min(3.0, 6.0 * height * math.tan(
        min(math.sqrt(2.0 / exponent), 1.0)))

    def build(resolution):
        scene = _base(resolution)
        _ortho_down(size=width, resolution=resolution)
        mat = _material(shininess=10.0, specular=(0.2, 0.2, 0.2, 1.0))
        _plane(mat, size=4.0)
        scenes.add_light("Spot", "SPOT", (0.0, 0.0, height), spot_size=math.radians(120.0),
                         spot_exponent=exponent, ambient=(0.1, 0.1, 0.1, 1.0))
        return scene

    return Case(f"spot exponent {exponent:g}", f"spot exponent {exponent:g} (cutoff 60)",
                build)


def all_cases():
    cases = [shininess_case(s) for s in (0.0, 1e-3, 1.0, 128.0, 1e3, 1e5, 1e7)]
    cases.append(shininess_case(1e5, model="PHONG"))
    eps = 1.2e-7  # the float32 angle next to pi/2 gives n.l = cos of it: about 1e-7
    cases += [
        grazing_sun_case("n.l = +1e-7", math.pi / 2 - eps,
                         "n.l within 1e-7 of 0, positive: the highlight gate must stay on"),
        grazing_sun_case("n.l = -1e-7", math.pi / 2 + eps,
                         "n.l within 1e-7 of 0, negative: no diffuse, no highlight"),
        grazing_sun_case("n.l = 1 - 1e-7", 4.5e-4,
                         "n.l within 1e-7 of 1 (a Sun 4.5e-4 rad off the normal), "
                         "shininess 1e7, infinite viewer along the normal",
                         shininess=1e7, local_viewer=False, overhead=True),
        vr_zero_case(1.0),
        vr_zero_case(1e-3),
        light_height_case(0.0, "light on the surface",
                          "a point light exactly on the plane: n.l = 0, l = 0 at the light"),
        light_height_case(1e-6, "light 1e-6 above",
                          "a point light 1e-6 above the plane: n.l ~ 1e-6, gate on"),
        light_height_case(1e6, "light 1e6 above",
                          "a point light 1e6 above the plane, quadratic attenuation 1e-12",
                          attenuation=(1.0, 0.0, 1e-12)),
        attenuation_case("attenuation (0, 0, 0)",
                         "k_c = k_l = k_q = 0: the denominator's floor (1e-30) times light "
                         "colours of 1e-30", (0.0, 0.0, 0.0),
                         dict(diffuse=(1e-30, 1e-30, 1e-30, 1.0),
                              specular=(1e-30, 1e-30, 1e-30, 1.0))),
        attenuation_case("attenuation (0, 0, 0), colours 1e30, HDR",
                         "an attenuation of 1e30 times colours of 1e30, unclamped: 1e60 "
                         "overflows float32", (0.0, 0.0, 0.0),
                         dict(diffuse=(1e30, 1.0, 1e-30, 1.0), specular=(1e30, 1e30, 1.0, 1.0)),
                         clamp=False),
        attenuation_case("k_q = 1e30, colours 1e30",
                         "huge quadratic attenuation against huge light colours",
                         (1.0, 0.0, 1e30), dict(diffuse=(1e30, 1e30, 1e30, 1.0),
                                                specular=(1e30, 1e30, 1e30, 1.0))),
        attenuation_case("k_q = 1e38", "a quadratic term at the top of float32: k_q d^2 "
                         "overflows float32 (att = 0 there)", (1.0, 1e20, 1e38),
                         dict(diffuse=(1e30, 1e30, 1e30, 1.0))),
        color_case("colours 1e30", "material and light colours of 1e30 (products 1e60)",
                    dict(diffuse=(1e30, 1e30, 1e30, 1.0), specular=(1e30, 0.0, 0.0, 1.0),
                         ambient=(1e30, 1e30, 0.0, 1.0)),
                    dict(diffuse=(1e30, 1e30, 1e30, 1.0), specular=(1e30, 1e30, 1e30, 1.0),
                         ambient=(1e-30, 1e-30, 1e-30, 1.0)), eevee=True),
        color_case("colours 1e30, HDR", "colours of 1e30 and 1e-30 whose products are 1, "
                    "and 1e60 products, unclamped",
                    dict(diffuse=(1e30, 1e-30, 1e30, 1.0), specular=(1e30, 0.0, 0.0, 1.0),
                         ambient=(0.2, 0.2, 0.2, 1.0)),
                    dict(diffuse=(1e-30, 1e30, 1e-30, 1.0), specular=(1e-30, 1.0, 1.0, 1.0)),
                    clamp=False),
        color_case("colours 1e-30", "colours of 1e-30 (products 1e-60, below float32)",
                    dict(diffuse=(1e-30, 1e-30, 1e-30, 1.0), specular=(1e-30, 1e-30, 1e-30, 1),
                         ambient=(1e-30, 1e-30, 1e-30, 1.0), emission=(1e-30, 0.0, 0.0, 1.0)),
                    dict(diffuse=(1e-30, 1.0, 1.0, 1.0)), clamp=False),
        far_case(1e6),
        far_case(1e7),
        scale_case("scale 1e-4", "object, camera and light at 1e-4", (1e-4, 1e-4, 1e-4)),
        scale_case("scale 1e4", "object, camera and light at 1e4", (1e4, 1e4, 1e4)),
        scale_case("scale (1, 3, 0.2)", "non-uniform scale: the normal matrix", (1.0, 3.0, 0.2),
                   rotation=(0.4, 0.3, 0.2)),
        scale_case("scale (-1, 2, 0.5)", "negative, non-uniform scale: mirrored winding",
                   (-1.0, 2.0, 0.5), rotation=(0.3, -0.2, 0.5)),
        degenerate_mesh_case(),
        custom_normals_case(),
        spot_case(0.0),
        spot_case(1e-4),
        spot_case(0.5, name="spot cutoff 0.5", stresses="Blender's smallest spot (size 1 deg)"),
        spot_case(89.9999),
        spot_case(90.0, stresses="cutoff 90 (Blender's largest spot, size 180 deg)"),
        spot_case(180.0, stresses="a SPOT with cutoff 180 (no cone: a point light)"),
        spot_exponent_case(0.0),
        spot_exponent_case(128.0),
        spot_exponent_case(1e4),
    ]
    return cases


def by_name(name):
    for case in all_cases():
        if case.name == name:
            return case
    raise KeyError(name)


__all__ = ["Case", "Limit", "FLOAT32_CONE", "U", "all_cases", "by_name"]
