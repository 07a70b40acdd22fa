"""The lighting equation, written once, against a small backend interface.

This is OpenGL 2.1's lighting equation (section 2.14.1), with the course's Phong specular
term as the alternative to OpenGL's Blinn-Phong:

    c = e_m + a_m * a_scene
        + sum_i att_i * spot_i * ( a_m a_i + max(n.l_i, 0) d_m d_i + f_i * S_i s_m s_i )

    f_i = 1 if n.l_i > 0 else 0                     (no highlight from behind)
    S_i = max(n.h_i, 0) ** shininess   BLINN_PHONG, h_i = normalize(l_i + v)
    S_i = max(v.r_i, 0) ** shininess   PHONG,       r_i = 2 (n.l_i) n - l_i
    att_i = 1 / (k_c + k_l d + k_q d^2)   for positional lights, else 1
    spot_i = max(-l_i.s_i, 0) ** exponent if -l_i.s_i >= cos(cutoff), else 0; 1 for cutoff 180

Every function takes a backend ``B`` first. A backend's values are whatever it computes with
(numpy arrays, shader node sockets); plain Python floats and 3-tuples are constants that every
backend accepts and that the node backend folds at build time. ``B.group(name, fn, ...)`` is
how a term becomes a named node group in the node backend and a plain call elsewhere.

What the scene does not need is left out here, once, for every backend: terms whose constant
coefficient is zero, attenuation (1, 0, 0), the spot factor of a light without a cone, the
power of shininess 0, lights that give a material nothing, the view vector where no term uses
it, and the clamp (or the HDR limit) where the colour provably stays inside it
(``color_bounds``).

Defined at OpenGL's undefined points, identically in every backend: normalize(0) = 0;
0 ** shininess is 0 for shininess > 0, and shininess 0 gives 1 without evaluating a power; an
attenuation denominator of 0 is raised to ``ATTENUATION_FLOOR``.

Written to stay stable in float32 (``scripts/stability.py`` measures it), the same in every
backend:

- No power ever sees a negative base or 0 ** 0 (x ** 0 is folded to 1; bases are max(., 0)),
  and no exponent is negative.
- The light vector is d / max(|d|, LENGTH_FLOOR): no node normalizes a zero or denormal
  vector (Cycles and EEVEE disagree there), and l goes to 0 continuously at the light.
- A lobe sharper than OpenGL's range (shininess or spot exponent above ``SHARP_EXPONENT``)
  is not a power of a rounded cosine: a float32 cos near 1 has a spacing of 6e-8, which an
  exponent s turns into a relative error of s * 6e-8 (0.6 at s = 1e7). It is
  exp((s/2) ln(1 - y)) with y = |a x b|^2 = sin^2 of the angle, whose rounding is relative,
  and ln(1 - y) by its series to y^4 (off by at most 67 / s^4 of the exact power).
- Positions enter only as differences (L - P); a backend may express P and the light
  positions relative to any origin of its own (the numpy bake uses the camera), since the
  equation is invariant under translation.
- Constants are folded in float64 and kept inside +-``CONST_LIMIT`` (below) where a
  backend stores them, so that 1e30 * 1e30 never becomes an infinity.

What a draw call sets besides the lights (version 2 of the format, OpenGL 2.1 sections
2.14.3, 3.9.14-15 and 3.10), written here once too:

- colour material: the vertex colour (``Surface.color``) replaces the material colour(s) its
  mode names before lighting (``color_material_targets``);
- per fragment (``finish``): the texture environment on the primary colour (``Fragment.texel``,
  sampled by the backend), then the secondary (specular) colour added (the colour sum), then
  fog with the fragment's eye distance (``Fragment.distance``, ``fog_coordinate``).

And version 3's alpha (OpenGL 2.1 sections 2.14.1, 3.8.13, 4.1.4 and 4.1.8): the lit alpha
is the diffuse colour's (the vertex colour's where colour material covers DIFFUSE;
``lit_alpha``), the texture environment's alpha rule on it (``texture_alpha``), kept by the
colour sum and fog, then the alpha test (``alpha_test``) and blending (``coverage``: how much
of the fragment is drawn over what is behind it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .state import (
    BLINN_PHONG,
    DIRECTIONAL,
    SEPARATE_SPECULAR_COLOR,
    Fog,
    Light,
    LightingState,
    Material,
)

ATTENUATION_FLOOR = 1e-30
# Colour products and folded constants stay inside +-CONST_LIMIT in every backend, and an
# unclamped (HDR) result is kept there too: room for a sum of a few terms and for an
# attenuation of up to 1 / ATTENUATION_FLOOR before float32's 3.4e38.
CONST_LIMIT = 1e37
LENGTH_FLOOR = 1e-18  # squares of lengths above it are normal float32 numbers (> 1.2e-38)
SHARP_EXPONENT = 128.0  # OpenGL's largest shininess and spot exponent


def cos_cutoff(degrees: float) -> float:
    """cos of a spot cutoff, exact at 90 degrees (a half-space) where math.cos is not."""
    import math

    return 0.0 if degrees == 90.0 else math.cos(math.radians(degrees))


def rgb(c) -> tuple:
    return (float(c[0]), float(c[1]), float(c[2]))


def cmul(a, b) -> tuple:
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


def is_zero(c) -> bool:
    return c[0] == 0.0 and c[1] == 0.0 and c[2] == 0.0


def factors(k, I) -> tuple:
    """(k, I) as a term takes them; where their product would leave float32 (a group would
    form it at run time: 1e30 * 1e30 = inf, and inf * max(n.l, 0) = NaN where n.l <= 0), the
    product folded in float64 and kept inside +-CONST_LIMIT, with I = 1."""
    p = cmul(k, I)
    for x in (*k, *I, *p):  # (a loop, not all(...): this runs per material and light)
        if not abs(x) <= CONST_LIMIT:  # (a NaN too)
            return tuple(min(max(x, -CONST_LIMIT), CONST_LIMIT) for x in p), (1.0, 1.0, 1.0)
    return k, I


# --- the terms: each one is a named node group in the node backend ------------------------

def light_vector(B, P, light_position):
    """Unit vector l from the shaded point towards a positional light, and the distance."""
    d = B.sub(light_position, P)
    distance = B.length(d)
    return B.scale(d, B.div(1.0, B.maximum(distance, LENGTH_FLOOR))), distance


def sharp_lobe(B, a, b, exponent):
    """max(a.b, 0) ** exponent for unit a, b and a large exponent, stable in float32:
    exp((exponent/2) ln(1 - y)), y = |a x b|^2, the gate a.b > 0 applied by the caller."""
    c = B.cross(a, b)
    y = B.dot(c, c)
    series = B.mul(y, B.mul_add(y, B.mul_add(y, B.mul_add(y, 0.25, 1.0 / 3.0), 0.5), 1.0))
    return B.exp(B.mul(series, B.mul(exponent, -0.5)))


def directional_light(B, direction):
    """Unit vector l towards a directional light (OpenGL position with w = 0)."""
    return B.normalize(direction)


def attenuation(B, distance, k_c, k_l, k_q):
    """1 / (k_c + k_l d + k_q d^2), the denominator kept away from 0."""
    den = B.mul_add(distance, B.mul_add(distance, k_q, k_l), k_c)  # k_c + d (k_l + d k_q)
    return B.div(1.0, B.maximum(den, ATTENUATION_FLOOR))


def spot_factor(B, l, spot_direction, cos_cutoff, exponent):
    """max(-l.s, 0) ** exponent inside the cone (-l.s >= cos cutoff), 0 outside."""
    c = B.dot(l, B.neg(spot_direction))  # -s: a constant of the scene, no negation per point
    inside = B.not_less(c, cos_cutoff)
    return B.mul(inside, B.power(B.maximum(c, 0.0), exponent))


def sharp_spot_factor(B, l, spot_direction, cos_cutoff, exponent):
    """The spot factor of an exponent above OpenGL's 128, in the stable form of the lobe."""
    to_light = B.neg(spot_direction)  # a constant of the scene: no negation per point
    c = B.dot(l, to_light)
    inside = B.not_less(c, cos_cutoff)
    return B.mul(inside, sharp_lobe(B, l, to_light, exponent))  # |l x -s| = |-l x s|


def point_light(B, P, light_position, k_c, k_l, k_q):
    """A point light: its light vector and attenuation."""
    l, d = B.group("Classic Light Vector", light_vector, P, light_position)
    return l, B.group("Classic Attenuation", attenuation, d, k_c, k_l, k_q)


def spot_light(B, P, light_position, spot_direction, cos_cutoff, exponent, k_c, k_l, k_q):
    """A spot light: its light vector, attenuation and spot factor."""
    l, d = B.group("Classic Light Vector", light_vector, P, light_position)
    att = B.group("Classic Attenuation", attenuation, d, k_c, k_l, k_q)
    spot = _spot(B, l, spot_direction, cos_cutoff, exponent)
    return l, att, spot


def _spot(B, l, spot_direction, cos_cutoff, exponent):
    if is_const_number(exponent) and exponent > SHARP_EXPONENT:
        return B.group("Classic Sharp Spot Factor", sharp_spot_factor, l, spot_direction,
                       cos_cutoff, exponent)
    return B.group("Classic Spot Factor", spot_factor, l, spot_direction, cos_cutoff, exponent)


def is_const_number(x) -> bool:
    return isinstance(x, (int, float))


def ambient_term(B, k_a, I_a):
    """k_a I_a: the light's (or the scene's) ambient reflected by the material."""
    return B.mul(k_a, I_a)


def diffuse_term(B, n, l, k_d, I_d):
    """Lambert: k_d I_d max(n.l, 0)."""
    return B.scale(B.mul(k_d, I_d), B.maximum(B.dot(n, l), 0.0))


def blinn_phong_specular(B, n, l, v, k_s, I_s, n_shiny):
    """OpenGL's specular: f k_s I_s max(n.h, 0)^n_shiny, h = normalize(l + v)."""
    h = B.normalize(B.add(l, v))
    f = B.greater(B.dot(n, l), 0.0)
    s = B.mul(f, B.power(B.maximum(B.dot(n, h), 0.0), n_shiny))
    return B.scale(B.mul(k_s, I_s), s)


def sharp_blinn_phong_specular(B, n, l, v, k_s, I_s, n_shiny):
    """Blinn-Phong for a shininess above OpenGL's 128, in the stable form of the lobe."""
    h = B.normalize(B.add(l, v))
    f = B.mul(B.greater(B.dot(n, l), 0.0), B.greater(B.dot(n, h), 0.0))
    return B.scale(B.mul(k_s, I_s), B.mul(f, sharp_lobe(B, n, h, n_shiny)))


def sharp_phong_specular(B, n, l, v, k_s, I_s, n_shiny):
    """Phong for a shininess above OpenGL's 128, in the stable form of the lobe."""
    nl = B.dot(n, l)
    r = B.sub(B.scale(n, B.mul(2.0, nl)), l)
    f = B.mul(B.greater(nl, 0.0), B.greater(B.dot(v, r), 0.0))
    return B.scale(B.mul(k_s, I_s), B.mul(f, sharp_lobe(B, v, r, n_shiny)))


def phong_specular(B, n, l, v, k_s, I_s, n_shiny):
    """The course's specular: f k_s I_s max(v.r, 0)^n_shiny, r = 2 (n.l) n - l."""
    nl = B.dot(n, l)
    r = B.sub(B.scale(n, B.mul(2.0, nl)), l)
    f = B.greater(nl, 0.0)
    s = B.mul(f, B.power(B.maximum(B.dot(v, r), 0.0), n_shiny))
    return B.scale(B.mul(k_s, I_s), s)


def front_facing_gate(B, n, l):
    """f k_s I_s with no power: the specular term at shininess 0."""
    return B.greater(B.dot(n, l), 0.0)


def light_contribution(B, n, l, v, att, spot, k_a, I_a, k_d, I_d, k_s, I_s, n_shiny):
    """One light, OpenGL's way: att spot (k_a I_a + diffuse + Blinn-Phong specular)."""
    terms = B.add(B.group("Classic Ambient", ambient_term, k_a, I_a),
                  B.group("Classic Diffuse", diffuse_term, n, l, k_d, I_d))
    terms = B.add(terms, B.group("Classic Blinn-Phong Specular", blinn_phong_specular,
                                 n, l, v, k_s, I_s, n_shiny))
    return B.scale(terms, B.mul(att, spot))


# --- what reaches a material ---------------------------------------------------------------

@dataclass(frozen=True)
class LightPlan:
    """Which parts of one light's contribution a material needs."""

    light: Light
    ambient: tuple  # k_a * I_a, folded
    diffuse: bool
    specular: bool
    attenuated: bool
    cone: bool


def plan_light(light: Light, material: Material, full: bool = False):
    """The parts of ``light`` that ``material`` needs, or None when it gives nothing."""
    return _plan(light, rgb(material.ambient), rgb(material.diffuse), rgb(material.specular),
                 full)


def _plan(light: Light, k_a, k_d, k_s, full):
    """``plan_light`` of the material's colours ``k_a``, ``k_d``, ``k_s`` (RGB)."""
    ka_Ia = cmul(k_a, rgb(light.ambient))
    diffuse = full or not is_zero(cmul(k_d, rgb(light.diffuse)))
    specular = full or not is_zero(cmul(k_s, rgb(light.specular)))
    if not full and not diffuse and not specular and is_zero(ka_Ia):
        return None
    return LightPlan(
        light=light,
        ambient=ka_Ia,
        diffuse=diffuse,
        specular=specular,
        attenuated=light.positional and (full or light.attenuated),
        cone=light.has_cone,  # even in full: a cutoff of 180 has no spot factor (1)
    )


def plan_material(state: LightingState, material: Material, full: bool = False, lights=None):
    """The plans of the lights (``lights``, default all of the state's: the lights that reach
    the object, under light linking) that give ``material`` something."""
    planned = planned_material(material)
    lights = state.lights if lights is None else lights
    k_a, k_d, k_s = rgb(planned.ambient), rgb(planned.diffuse), rgb(planned.specular)
    return [p for p in (_plan(light, k_a, k_d, k_s, full) for light in lights) if p]


def light_reach(state: LightingState, object_names) -> tuple:
    """(lights, switched) for a tree drawn on ``object_names`` (light linking): the lights
    that reach any of them (None: all of the state's), and the names of
    those that do not reach them all, which the tree switches per object."""
    if not state.objects or not object_names:
        return None, ()
    reach = [{light.name for light in state.lights_reaching(o)} for o in object_names]
    union, common = set().union(*reach), set.intersection(*reach)
    lights = [light for light in state.lights if light.name in union]
    switched = tuple(light.name for light in lights if light.name not in common)
    return (None if len(lights) == len(state.lights) else lights), switched


# --- colour material (glColorMaterial) -------------------------------------------------------

COLOR_MATERIAL_TARGETS = {
    "AMBIENT_AND_DIFFUSE": ("ambient", "diffuse"),
    "AMBIENT": ("ambient",),
    "DIFFUSE": ("diffuse",),
    "SPECULAR": ("specular",),
    "EMISSION": ("emission",),
}


def color_material_targets(material: Material) -> tuple:
    """The material colours the vertex colour replaces (none without colour material)."""
    cm = material.color_material
    return () if cm is None else COLOR_MATERIAL_TARGETS[cm.mode]


def planned_material(material: Material) -> Material:
    """``material`` as the plan sees it: a colour the vertex colour replaces can be anything,
    so it is taken as white, and no term it enters is pruned."""
    targets = color_material_targets(material)
    if not targets:
        return material
    return dataclasses.replace(material, **{t: (1.0, 1.0, 1.0, 1.0) for t in targets})


def _factors(k, I):
    """``factors`` for a constant k; a per-point k (a vertex colour) goes in as it is."""
    return factors(k, I) if isinstance(k, tuple) else (k, I)


# --- the whole equation --------------------------------------------------------------------

@dataclass
class Surface:
    """What a backend knows about the shaded points.

    ``n`` is the unit normal of the front face, ``backfacing`` 1 where the viewer sees the
    back (None when it never does), ``P`` the position, ``v`` the unit vector towards the eye
    (the local viewer's), or a function that makes it: it is called only if a term uses v.
    ``color`` is the vertex colour (RGB) at the points, for a material with colour material;
    ``alpha`` its alpha, for one whose alpha matters (``lit_alpha``).
    """

    P: object
    n: object
    v: object
    backfacing: object = None
    color: object = None
    alpha: object = None  # the vertex colour's alpha, where colour material gives the alpha


def shade(B, state: LightingState, material: Material, surface: Surface, full: bool = False,
          lights=None, switches=None, plans=None):
    """The lit colour (RGB) of ``material`` at ``surface``: (primary, secondary).

    ``secondary`` is the specular sum under SEPARATE_SPECULAR_COLOR and None otherwise.
    ``full`` keeps every term, for teaching ("show every term"); the result is the same.
    ``lights``: the lights that reach the object (light linking), default all;
    ``switches``: per light name, a value that is 1 where the light reaches and 0 where it
    does not (a material shared by objects that different lights reach).
    Under colour material, ``surface.color`` replaces the colours its mode names.
    """
    lm = state.light_model
    targets = color_material_targets(material)
    if targets and surface.color is None:
        raise ValueError(f"material {material.name!r} has colour material: the surface needs "
                         "its vertex colour")

    def coefficient(name):
        return surface.color if name in targets else rgb(getattr(material, name))

    k_a, k_d, k_s = coefficient("ambient"), coefficient("diffuse"), coefficient("specular")
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR

    n = surface.n
    if lm.two_side and surface.backfacing is not None:
        n = B.scale(n, B.mul_add(surface.backfacing, -2.0, 1.0))  # n (1 - 2 backfacing)
    view = _view(B, surface, lm.local_viewer)

    if full:
        scene_term = B.group("Classic Ambient", ambient_term, *_factors(k_a, rgb(lm.ambient)))
    elif is_zero(rgb(lm.ambient)):
        scene_term = (0.0, 0.0, 0.0)  # a vertex colour times no ambient: nothing
    else:  # folded as the full tree's group folds it: the same sum in both
        scene_term = B.mul(*_factors(k_a, rgb(lm.ambient)))
    primary = B.add(coefficient("emission"), scene_term)
    secondary = (0.0, 0.0, 0.0)

    if plans is None:  # (``plan_material``'s, when the caller has them)
        plans = plan_material(state, material, full, lights)
    primary, secondary = B.light_sum(light_sum, plans,
                                     material, separate, full, surface.P, n, view, primary,
                                     secondary, k_a, k_d, k_s, float(material.shininess),
                                     switches or None)
    if not separate:
        return primary, None
    return primary, secondary


def light_sum(B, plans, material: Material, separate: bool, full: bool, P, n, view, primary,
              secondary, k_a, k_d, k_s, n_shiny, switches=None):
    """``primary`` and ``secondary`` with each planned light's part (``light_part``) added, in
    order. The material's coefficients may be a backend's values (the inputs of a node group
    that materials of the same needs share, ``FoldingBackend.light_sum``; or per point, under
    colour material); a product that must be folded (``factors``) needs constants, and such
    a material shares nothing. Every product of constants is folded, the ambient ones too and
    in the plain tree as in the full one: each is kept inside +-CONST_LIMIT before it meets
    another, so both trees make one sum. ``switches``: per light name, 1 where the light
    reaches the object and 0 where not, multiplied onto that light's part (so the part
    itself stays the one every material shares)."""
    for plan in plans:
        light = plan.light
        B.begin_light(plan)  # the node backend frames each light's nodes
        I_a = rgb(light.ambient)
        part, spec = B.light_part(
            light_part, plan, material, separate, full, P, n, view,
            *_factors(k_a, I_a),
            *_factors(k_d, rgb(light.diffuse)), *_factors(k_s, rgb(light.specular)),
            n_shiny)
        switch = switches.get(light.name) if switches else None
        if switch is not None:
            part = B.scale(part, switch)
            spec = None if spec is None else B.scale(spec, switch)
        if spec is not None:
            secondary = B.add(secondary, spec)
        primary = B.add(primary, part)
    B.end_light()
    return primary, secondary


def light_part(B, plan: LightPlan, material: Material, separate: bool, full: bool, P, n,
               view, k_a, I_a, k_d, I_d, k_s, I_s, n_shiny):
    """One light's share of a material's colour: (att spot (k_a I_a + diffuse + specular),
    None), or under SEPARATE_SPECULAR_COLOR (att spot (k_a I_a + diffuse), att spot specular).

    What is made is decided by ``plan`` and ``material`` (which terms, which lobe); the
    values (P, n, ``view()``, the colours, n_shiny) may be constants or a backend's own, so
    that the node backend can build this once per light as a node group that many materials
    share, their colours fed in (``FoldingBackend.light_part``)."""
    l, att, spot = _light_geometry(B, plan, P)
    weight = B.mul(att, spot)

    terms = (0.0, 0.0, 0.0)
    if full:
        terms = B.group("Classic Ambient", ambient_term, k_a, I_a)
    elif not is_zero(plan.ambient):
        terms = B.mul(k_a, I_a)
    if plan.diffuse:
        terms = B.add(terms, B.group("Classic Diffuse", diffuse_term, n, l, k_d, I_d))
    spec = None
    if plan.specular:
        spec = _specular(B, material, n, l, view, k_s, I_s, n_shiny)
        if separate:
            spec = B.scale(spec, weight)
        else:
            terms, spec = B.add(terms, spec), None
    return B.scale(terms, weight), spec


def _view(B, surface: Surface, local_viewer: bool):
    """v, made the first time a term asks for it (a diffuse-only material never does): the
    local viewer's from the surface, else the camera's axis (the infinite viewer)."""
    made = []

    def view():
        if not made:
            if local_viewer:
                made.append(surface.v() if callable(surface.v) else surface.v)
            else:
                made.append(B.eye_axis())
        return made[0]
    return view


def _light_geometry(B, plan: LightPlan, P):
    light = plan.light
    if light.type == DIRECTIONAL:
        l = B.group("Classic Directional Light", directional_light, B.light_direction(light))
        return l, 1.0, 1.0
    k = (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation)
    if plan.cone and plan.attenuated:
        return B.group("Classic Spot Light", spot_light, P, B.light_position(light),
                       B.spot_direction(light), B.spot_cos_cutoff(light),
                       float(light.spot_exponent), *k)
    if plan.attenuated:
        l, att = B.group("Classic Point Light", point_light, P, B.light_position(light), *k)
        return l, att, 1.0
    l, _ = B.group("Classic Light Vector", light_vector, P, B.light_position(light))
    if plan.cone:
        spot = _spot(B, l, B.spot_direction(light), B.spot_cos_cutoff(light),
                     float(light.spot_exponent))
        return l, 1.0, spot
    return l, 1.0, 1.0


def _specular(B, material: Material, n, l, view, k_s, I_s, n_shiny):
    """The specular term; ``view()`` gives v (the gate of shininess 0 needs none). The lobe is
    chosen by ``material``; ``n_shiny`` is its shininess as a value (a constant, or a node
    group's input)."""
    if material.shininess == 0.0:
        # x ** 0 is 1 (OpenGL), evaluated without a power so that no backend sees pow(0, 0).
        return B.scale(B.mul(k_s, I_s), B.group("Classic Front Facing", front_facing_gate, n, l))
    v = view()
    sharp = material.shininess > SHARP_EXPONENT
    if material.specular_model == BLINN_PHONG:
        if sharp:
            return B.group("Classic Sharp Blinn-Phong Specular", sharp_blinn_phong_specular,
                           n, l, v, k_s, I_s, n_shiny)
        return B.group("Classic Blinn-Phong Specular", blinn_phong_specular, n, l, v, k_s, I_s,
                       n_shiny)
    if sharp:
        return B.group("Classic Sharp Phong Specular", sharp_phong_specular, n, l, v, k_s, I_s,
                       n_shiny)
    return B.group("Classic Phong Specular", phong_specular, n, l, v, k_s, I_s,
                   n_shiny)


# Room left below a proven bound of 1 (or of CONST_LIMIT) for float32 rounding: a dot product
# of unit vectors can exceed 1 by a few ulps, a power of up to 128 multiplies that relative
# error by 128 (~5e-5), and a sum of a few dozen terms adds an ulp each. Within 2^-12 of the
# bound, the clamp stays.
BOUND_ROOM = 2.0 ** -12


@dataclass(frozen=True)
class ColorBounds:
    """What the equation proves about a material's colour, whatever the geometry and the live
    values (positions, directions, the spot cone, the camera) are.

    ``primary`` and ``secondary`` are upper bounds per channel of the two sums (secondary:
    the separate specular colour, zeros otherwise); ``nonnegative`` holds when every term is
    >= 0; ``magnitude`` bounds |each channel| of primary + secondary.

    Each light gives at most att_max spot_max (k_a I_a + k_d I_d + k_s I_s): max(n.l, 0),
    the specular power and the spot factor are <= 1, the spot factor and the gates are
    >= 0, and att = 1 / (k_c + k_l d + k_q d^2) <= 1 / k_c (OpenGL's k >= 0, validated;
    k_c = 0 gives 1 / ATTENUATION_FLOOR, no useful bound). The colours and coefficients are
    constants of the trees (changing one regenerates them), so the bound holds until then.
    """

    primary: tuple
    secondary: tuple
    nonnegative: bool
    magnitude: float


def color_bounds(state: LightingState, material: Material, plans=None) -> ColorBounds:
    """The bounds of ``material``'s colour under ``state`` (the pruned plans': ``plans``,
    ``plan_material(state, material)``'s when the caller has them). Under colour material
    nothing is proven: a vertex colour is any float."""
    lm = state.light_model
    if color_material_targets(material):
        return ColorBounds((math.inf,) * 3, (math.inf,) * 3, False, math.inf)
    separate = lm.color_control == SEPARATE_SPECULAR_COLOR
    k_a, k_d, k_s = rgb(material.ambient), rgb(material.diffuse), rgb(material.specular)
    base = [rgb(material.emission), cmul(k_a, rgb(lm.ambient))]
    primary, secondary = [], []
    for plan in plan_material(state, material) if plans is None else plans:
        light = plan.light
        att = 1.0
        if light.positional and plan.attenuated:
            att = 1.0 / max(float(light.constant_attenuation), ATTENUATION_FLOOR)
        parts = [plan.ambient]
        if plan.diffuse:
            parts.append(cmul(k_d, rgb(light.diffuse)))
        specular = [cmul(k_s, rgb(light.specular))] if plan.specular else []
        if not separate:
            parts, specular = parts + specular, []
        primary += [(att * p[0], att * p[1], att * p[2]) for p in parts]
        secondary += [(att * p[0], att * p[1], att * p[2]) for p in specular]
    terms = base + primary + secondary
    return ColorBounds(
        primary=tuple(sum(t[i] for t in base + primary) for i in range(3)),
        secondary=tuple(sum(t[i] for t in secondary) for i in range(3)),
        nonnegative=all(c >= 0.0 for t in terms for c in t),
        magnitude=max(sum(abs(t[i]) for t in terms) for i in range(3)),
    )


def _below(bound, top) -> bool:
    return all(b <= top * (1.0 - BOUND_ROOM) for b in bound)


# --- per fragment: texture environment, colour sum, fog --------------------------------------

@dataclass
class Fragment:
    """What a backend knows per fragment besides the lit colour: ``texel`` the material's
    texture sampled there, (C_t, A_t) (RGB, alpha; A_t 1.0 for an RGB texture), and
    ``distance`` the fog coordinate c (``fog_coordinate``). None: not used (no texture, or
    fog off or never reaching the scene)."""

    texel: tuple | None = None
    distance: object = None


def texture_modulate(B, C_f, C_t):
    """GL_MODULATE: C = C_f C_t."""
    return B.mul(C_f, C_t)


def texture_decal(B, C_f, C_t, A_t):
    """GL_DECAL (RGBA): C = C_f (1 - A_t) + C_t A_t."""
    return B.add(C_f, B.scale(B.sub(C_t, C_f), A_t))


def texture_blend(B, C_f, C_t, C_c):
    """GL_BLEND: C = C_f (1 - C_t) + C_c C_t, C_c the environment colour."""
    return B.add(C_f, B.mul(B.sub(C_c, C_f), C_t))


def texture_add(B, C_f, C_t):
    """GL_ADD: C = C_f + C_t (clamped after, where the scene clamps)."""
    return B.add(C_f, C_t)


def texture_environment(B, texture, C_f, C_t, A_t):
    """OpenGL 2.1's texture environment (table 3.22, RGB and RGBA formats) on the primary
    colour C_f: REPLACE C_t; MODULATE C_f C_t; DECAL C_f (1 - A_t) + C_t A_t (RGB: C_t);
    BLEND C_f (1 - C_t) + C_c C_t; ADD C_f + C_t. Only RGB is computed: the Emission
    shader has no alpha, and A = A_f A_t or A_t never enters an RGB formula."""
    mode = texture.env_mode
    if mode == "REPLACE" or (mode == "DECAL" and texture.format == "RGB"):
        return C_t
    if mode == "MODULATE":
        return B.group("Classic Texture Modulate", texture_modulate, C_f, C_t)
    if mode == "DECAL":
        return B.group("Classic Texture Decal", texture_decal, C_f, C_t, A_t)
    if mode == "BLEND":
        return B.group("Classic Texture Blend", texture_blend, C_f, C_t, env_color(texture))
    if mode == "ADD":
        return B.group("Classic Texture Add", texture_add, C_f, C_t)
    raise ValueError(f"unknown texture environment {mode!r}")


def env_color(texture) -> tuple:
    """GL_TEXTURE_ENV_COLOR's RGB, clamped to [0, 1] as OpenGL 2.1 does when it is set."""
    return tuple(min(max(x, 0.0), 1.0) for x in rgb(texture.env_color))


def _after_texture(texture, top):
    """An upper bound per channel of the textured colour, given ``top`` for C_f and texels
    in [0, 1] (8-bit GL textures; the trees clamp a float image's texels)."""
    if texture is None or texture.env_mode == "MODULATE":
        return top
    if texture.env_mode == "ADD":
        return tuple(t + 1.0 for t in top)
    if texture.env_mode == "BLEND":
        return tuple(max(t, 1.0) for t in top)
    return tuple(max(t, 1.0) for t in top)  # REPLACE, DECAL: C_t or between C_f and C_t


def fog_coordinate(B, P, distance: str):
    """OpenGL's fog coordinate c of the fragment at world position P: EYE_PLANE_ABSOLUTE
    |z_e| = (eye - P).axis (a visible fragment lies in front of the camera, z_e < 0),
    EYE_RADIAL |P - eye|."""
    d = B.sub(B.camera_position(), P)
    if distance == "EYE_RADIAL":
        return B.length(d)
    return B.dot(d, B.eye_axis())


def fog_linear(B, c, fog_start, fog_end):
    """GL_LINEAR fog: f = (end - c) / (end - start), clamped to [0, 1]."""
    if all(is_const_number(x) for x in (fog_start, fog_end)):
        inv = 1.0 / (fog_end - fog_start)
        return B.clamp01(B.mul_add(c, -inv, fog_end * inv))
    return B.clamp01(B.div(B.sub(fog_end, c), B.sub(fog_end, fog_start)))


def fog_exp(B, c, density):
    """GL_EXP fog: f = exp(-density c) (in [0, 1]: c, density >= 0)."""
    return B.exp(B.mul(c, B.neg(density)))


def fog_exp2(B, c, density):
    """GL_EXP2 fog: f = exp(-(density c)^2)."""
    t = B.mul(c, density)
    return B.exp(B.neg(B.mul(t, t)))


def fog_blend(B, C, f, C_fog):
    """The fogged colour: f C + (1 - f) C_fog = C_fog + f (C - C_fog)."""
    return B.add(C_fog, B.scale(B.sub(C, C_fog), f))


def fog_factor(B, fog: Fog, c):
    if fog.mode == "LINEAR":
        return B.group("Classic Linear Fog", fog_linear, c, float(fog.start), float(fog.end))
    if fog.mode == "EXP":
        return B.group("Classic Exp Fog", fog_exp, c, float(fog.density))
    if fog.mode == "EXP2":
        return B.group("Classic Exp2 Fog", fog_exp2, c, float(fog.density))
    raise ValueError(f"unknown fog mode {fog.mode!r}")


def fog_needed(fog: Fog | None, max_distance: float | None = None) -> bool:
    """Whether fog changes any fragment: not with density 0 (EXP, EXP2), nor LINEAR fog that
    starts beyond ``max_distance`` (an upper bound of every fragment's c), where f = 1."""
    if fog is None:
        return False
    if fog.mode in ("EXP", "EXP2"):
        return fog.density > 0.0
    if max_distance is not None and fog.end > fog.start and max_distance <= fog.start:
        return False
    return True


def max_fog_distance(camera, distance: str):
    """An upper bound of any rendered fragment's fog coordinate: the far clip plane's
    distance (|z_e| <= clip_end), and for radial fog the far plane's corners."""
    if camera is None:
        return None
    far = float(camera.clip_end)
    if distance != "EYE_RADIAL":
        return far
    left, right, bottom, top = camera.frame
    if camera.ortho:  # the frame is in scene units at any distance
        return math.hypot(far, max(abs(left), abs(right)), max(abs(bottom), abs(top)))
    return far * math.hypot(1.0, max(abs(left), abs(right)), max(abs(bottom), abs(top)))


def scene_fog(state: LightingState):
    """The scene's fog where it changes some fragment, else None (pruned)."""
    fog = state.fog
    if fog is None:
        return None
    bound = max_fog_distance(state.camera, fog.distance)
    return fog if fog_needed(fog, bound) else None


def fog_color(fog: Fog) -> tuple:
    """GL_FOG_COLOR's RGB, clamped to [0, 1] as OpenGL 2.1 does when it is specified (HDR
    scenes too: ARB_color_buffer_float's unclamped fog colour is not modelled)."""
    return tuple(min(max(x, 0.0), 1.0) for x in rgb(fog.color))


def finish(B, primary, secondary, clamp: bool, bounds: ColorBounds | None = None,
           texture=None, fragment: Fragment | None = None, fog: Fog | None = None,
           clamped: bool = False):
    """The colour written out, per fragment as OpenGL makes it: the primary colour clamped
    to [0, 1], the texture environment (``texture`` with ``fragment.texel``), the secondary
    colour (clamped) added and the sum clamped (the colour sum), then ``fog`` with
    ``fragment.distance``. Unclamped (HDR) nothing is clamped and the result is kept inside
    +-CONST_LIMIT: float32 holds no more, and an overflow must not reach the image as an
    infinity. ``clamped``: primary and secondary are clamped already (Gouraud's
    interpolated vertex colours).

    With ``bounds`` (``color_bounds``), a clamp or limit the bounds prove idle is left out:
    a matte material under lights that cannot sum above 1 needs no clamp."""
    if texture is not None and (fragment is None or fragment.texel is None):
        raise ValueError("a textured material needs the texel of each fragment")
    fogged = fog is not None and fragment is not None and fragment.distance is not None
    proven = bounds is not None and bounds.nonnegative
    if clamp:
        p_top = tuple(min(b, 1.0) for b in bounds.primary) if proven else (1.0,) * 3
        if not clamped and not (proven and _below(bounds.primary, 1.0)):
            primary = B.clamp01(primary)
        if texture is not None:
            primary = texture_environment(B, texture, primary, *fragment.texel)
            p_top = _after_texture(texture, p_top)
            if not _below(p_top, 1.0) and texture.env_mode == "ADD":
                primary = B.clamp01(primary)
            p_top = tuple(min(t, 1.0) for t in p_top)
        color = primary
        if secondary is not None:
            if not clamped and not (proven and _below(bounds.secondary, 1.0)):
                secondary = B.clamp01(secondary)
            color = B.add(primary, secondary)
            s_top = tuple(min(s, 1.0) for s in bounds.secondary) if proven else (1.0,) * 3
            if not (proven and _below(tuple(p + s for p, s in zip(p_top, s_top)), 1.0)):
                color = B.clamp01(color)
        if fogged:  # a convex combination of colours in [0, 1]: no clamp needed after it
            color = B.group("Classic Fog", fog_blend, color,
                            fog_factor(B, fog, fragment.distance), fog_color(fog))
        return color
    if texture is not None:
        primary = texture_environment(B, texture, primary, *fragment.texel)
    color = primary if secondary is None else B.add(primary, secondary)
    if fogged:
        color = B.group("Classic Fog", fog_blend, color, fog_factor(B, fog, fragment.distance),
                        fog_color(fog))
    magnitude = None if bounds is None else bounds.magnitude
    if magnitude is not None and texture is not None:
        magnitude += 1.0  # texels and the environment colour are in [0, 1]
    if magnitude is not None and fogged:
        magnitude = max(magnitude, 1.0)
    if magnitude is not None and magnitude <= CONST_LIMIT * (1.0 - BOUND_ROOM):
        return color
    return hdr_limit(B, color)


def lit_color(B, state: LightingState, material: Material, surface: Surface,
              full: bool = False, fragment: Fragment | None = None, lights=None,
              switches=None):
    """``shade`` then ``finish``: the colour a backend writes out, with the clamps the scene
    needs (``full`` keeps them all, for teaching); the material's texture and the scene's
    fog where ``fragment`` supplies their inputs."""
    # the plans of every light (no light linking): the same for the bounds, made once
    plans = plan_material(state, material) if lights is None and not full else None
    primary, secondary = shade(B, state, material, surface, full=full, lights=lights,
                               switches=switches, plans=plans)
    return finish(B, primary, secondary, state.light_model.clamp,
                  None if full else color_bounds(state, material, plans),
                  texture=material.texture, fragment=fragment, fog=state.fog)


# --- alpha: the texture environment's alpha rule, the alpha test, blending -------------------

def alpha_from_vertex(material: Material) -> bool:
    """Whether the lit alpha is the vertex colour's: colour material covering DIFFUSE, whose
    alpha lighting hands on (OpenGL 2.1 section 2.14.1); else the material's diffuse alpha."""
    return "diffuse" in color_material_targets(material)


def lit_alpha(B, material: Material, vertex_alpha=None):
    """The alpha that lighting produces, clamped to [0, 1]: the diffuse material alpha, or
    ``vertex_alpha`` (the vertex colour's, interpolated or not) under colour material of the
    diffuse colour. Two-sided lighting's back material is the same material here
    (GL_FRONT_AND_BACK), so both sides have this alpha."""
    if alpha_from_vertex(material):
        if vertex_alpha is None:
            raise ValueError(f"material {material.name!r} takes its alpha from the vertex "
                             "colour: the surface needs the vertex colour's alpha")
        return B.clamp01(vertex_alpha)
    return min(max(float(material.diffuse[3]), 0.0), 1.0)


def texture_alpha(B, texture, A_f, A_t):
    """The texture environment's alpha (OpenGL 2.1 section 3.8.13, the texture functions'
    alpha column): an RGB texture leaves A_f; RGBA: REPLACE A_t, DECAL A_f, MODULATE, BLEND
    and ADD A_f A_t."""
    if texture is None or texture.format == "RGB" or texture.env_mode == "DECAL":
        return A_f
    if texture.env_mode == "REPLACE":
        return A_t
    return B.mul(A_f, A_t)


def fragment_alpha(B, material: Material, A_f, fragment: Fragment | None = None):
    """The fragment's final alpha from the lit alpha ``A_f``: the texture environment's rule
    (the texel's alpha from ``fragment``); the colour sum and fog keep alpha."""
    texture = material.texture
    if texture is None:
        return A_f
    if fragment is None or fragment.texel is None:
        raise ValueError("a textured material needs the texel of each fragment")
    return texture_alpha(B, texture, A_f, fragment.texel[1])


def alpha_test(B, func: str, ref: float, A):
    """``glAlphaFunc``: 1 where alpha ``A`` passes ``func`` against ``ref`` (clamped to
    [0, 1], as OpenGL does), else 0 (section 4.1.4)."""
    r = min(max(float(ref), 0.0), 1.0)
    if func == "ALWAYS":
        return 1.0
    if func == "NEVER":
        return 0.0
    if func == "LESS":
        return B.greater(r, A)
    if func == "LEQUAL":
        return B.not_less(r, A)
    if func == "GREATER":
        return B.greater(A, r)
    if func == "GEQUAL":
        return B.not_less(A, r)
    equal = B.mul(B.not_less(A, r), B.not_less(r, A))
    if func == "EQUAL":
        return equal
    if func == "NOTEQUAL":
        return B.sub(1.0, equal)
    raise ValueError(f"unknown alpha function {func!r}")


def coverage(B, material: Material, A):
    """How much of the fragment is drawn over what is behind it, from its final alpha ``A``:
    0 where the alpha test fails, else ``A`` under blending (SRC_ALPHA, ONE_MINUS_SRC_ALPHA:
    C = A C_s + (1 - A) C_d) and 1 without; 1.0 for a material that uses no alpha. Every
    backend composites C_s over what is behind with this weight."""
    passed = 1.0
    if material.alpha_test is not None:
        passed = alpha_test(B, material.alpha_test.func, material.alpha_test.ref, A)
    if material.blend is None:
        return passed
    return B.mul(passed, A)


def material_coverage(B, material: Material, surface: Surface, fragment=None):
    """``coverage`` of ``material`` at the fragments of ``surface``: its lit alpha (the
    vertex colour's ``surface.alpha`` where colour material gives it), the texture's rule,
    the test and the blend; 1.0 (no alpha work at all) when it uses no alpha."""
    if not material.translucent:
        return 1.0
    A_f = lit_alpha(B, material, surface.alpha)  # read only where the vertex gives it
    return coverage(B, material, fragment_alpha(B, material, A_f, fragment))


def hdr_limit(B, color):
    """``color`` kept inside +-CONST_LIMIT."""
    top = (CONST_LIMIT, CONST_LIMIT, CONST_LIMIT)
    return B.maximum(B.minimum(color, top), B.neg(top))
