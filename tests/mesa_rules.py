"""Where Mesa's fixed-function OpenGL departs from the OpenGL 2.1 specification, for the
comparisons that replay an exported state in Mesa (scripts/gl_replay.py): the colour Mesa
writes there, from tests/core_reference.py (tests/gl_spec.py) plus the departure, written
from Mesa's source; no extension code.

Shininess exactly 0 (src/mesa/main/ffvertex_prog.c, ``build_lighting``): the vertex program
keyed ``material_shininess_is_zero`` puts n.VP_pli into all four components of ``lit()``'s
input (``dots = nir_replicate(dot, 4)``), so a light with an attenuation (``att``: a spot, or a
positional light whose k0, k1, k2 are not 1, 0, 0) gets the specular factor
``pow(max(n.VP, 0), clamp(n.VP, -128, 128))`` = (n.VP)^(n.VP) for n.VP > 0, where the
specification's (n.h)^0 is 1 (f_i = 1). A light without one takes ``emit_degenerate_lit``,
whose factor is (n.VP > 0): the specification's. (n.VP)^(n.VP) is 1 at n.VP = 1 and least,
e^(-1/e) = 0.692, at n.VP = 1/e: Mesa is darker by up to 31 % of such a light's specular.
The exporter warns about it ("shininess 0: Mesa departs ...", lighting/gl_export.py).

Only the lighting departs: what OpenGL does to the lit colours afterwards (the texture
environment, the colour sum) is the specification's, from gl_spec, on Mesa's vertex colours.
"""

from dataclasses import replace

import numpy as np

import core_reference
import gl_spec

NO_COLOR = (0.0, 0.0, 0.0, 1.0)


def departs(light):
    """Whether Mesa gives ``light`` an attenuation in its vertex program (ffvertex_prog.c's
    ``calculate_light_attenuation`` returns one): a spot, or an attenuated positional light."""
    if light.type == "SPOT":
        return True
    return light.positional and (light.constant_attenuation, light.linear_attenuation,
                                 light.quadratic_attenuation) != (1.0, 0.0, 0.0)


def material_departs(state, material):
    """Whether Mesa's colour for ``material`` differs from the specification's at all."""
    return material.shininess == 0.0 and any(departs(L) for L in state.lights)


def sums(state, mat, P, n):
    """Mesa's (primary, secondary), unclamped: the specification's, less, for each light
    ``departs`` names, its specular term (att spot f k_s I_s) times 1 - (n.VP)^(n.VP)."""
    pri, sec = core_reference.sums(state, mat, P, n)
    if mat.shininess != 0.0:
        return pri, sec
    specular_only = replace(mat, emission=NO_COLOR, ambient=NO_COLOR, diffuse=NO_COLOR)
    for L in state.lights:
        if not departs(L):
            continue
        _, term = core_reference.sums(replace(state, lights=[L]), specular_only, P, n)
        vp = np.subtract(L.position, P)
        n_dot_vp = max(float(np.dot(n, vp / np.linalg.norm(vp))), 0.0)
        factor = n_dot_vp ** min(n_dot_vp, 128.0) if n_dot_vp > 0.0 else 0.0
        sec = [s - t * (1.0 - factor) for s, t in zip(sec, term)]
    return pri, sec


def color(state, mat, P, n, backfacing=False):
    """The colour Mesa's lighting writes at P with unit normal n (clamped as OpenGL's)."""
    return core_reference.color(state, mat, P, n, backfacing, lit=sums)


def vertex_colors(state, mat, P, n, backfacing=False):
    """(primary, secondary) as Mesa's lighting hands them on at a vertex: the back face lit
    with -n under two-sided lighting, each clamped (gl_spec.clamp_colors: with SINGLE_COLOR
    the specular belongs to the primary colour)."""
    if state.light_model.two_side and backfacing:
        n = [-x for x in n]
    pri, sec = sums(state, mat, P, n)
    return gl_spec.clamp_colors(pri, sec, state.light_model.color_control)


def expected(traced, state, meshes, cut=None):
    """The reference image ``traced`` (reference.RenderResult at pixel centres) with, on the
    pixels of materials where Mesa departs, Mesa's colour instead: lit at the triangle's
    corners (Gouraud, interpolated by the hit's barycentrics, perspective-correct as OpenGL)
    or at its polygon's provoking vertex (flat, PROVOKING); returns (image, departed mask).

    A texture on top: Mesa's primary and secondary colours interpolated, then gl_spec's
    texture environment (the texel sampled at the hit's UV, gl_spec.sample) and colour sum.
    ``cut``: the pixels whose fragment the alpha test discards (corpus_check.alpha_tests),
    which keep the reference's colour of what is behind. Colour material, fog, blending and
    the HDR switch on a departing material are refused, with its name."""
    image = np.array(traced.color, dtype=np.float64)
    departed = np.zeros(traced.mask.shape, bool)
    names = [n for m in meshes for n in m.material_names]
    offsets = np.cumsum([0] + [len(m.material_names) for m in meshes[:-1]])
    material = np.concatenate([np.where(m.material >= 0, m.material + o, -1)
                               for m, o in zip(meshes, offsets)])
    corners = np.concatenate([m.corners for m in meshes])
    normals = np.concatenate([m.normals for m in meshes])
    cam = state.camera
    for mat in state.materials:
        if not material_departs(state, mat):
            continue
        if mat.color_material is not None or state.fog is not None or mat.blend is not None \
                or (mat.texture is not None and not state.light_model.clamp):
            raise ValueError(f"{mat.name}: Mesa's shininess-0 departure is modelled for the "
                             "lighting and a texture on it, not with colour material, fog, "
                             "blending or unclamped colours")
        if mat.alpha_test is not None and cut is None:
            raise ValueError(f"{mat.name}: an alpha test, and no cut pixels given")
        if mat.mode not in ("GOURAUD", "FLAT") or \
                (mat.mode == "FLAT" and mat.flat_rule != "PROVOKING"):
            raise ValueError(f"{mat.name}: Mesa draws Gouraud or flat by the provoking "
                             f"vertex, not {mat.mode} ({mat.flat_rule})")
        ids = [i for i, n in enumerate(names) if n == mat.name]
        sel = traced.mask & np.isin(material[np.maximum(traced.triangle, 0)], ids)
        if cut is not None:
            sel &= ~cut
        departed |= sel
        tris, where = np.unique(traced.triangle[sel], return_inverse=True)
        if mat.mode == "FLAT":
            points = np.concatenate([m.face_points for m in meshes])[tris][:, None]
            point_normals = np.concatenate([m.face_normals for m in meshes])[tris][:, None]
        else:
            points, point_normals = corners[tris], normals[tris]
        lit = color if mat.texture is None else \
            (lambda *a: np.concatenate(vertex_colors(*a)))
        at_corners = np.array([[lit(state, mat, p, n, _backfacing(cam, c))
                                for p, n in zip(ps, ns)]
                               for ps, ns, c in zip(points, point_normals, corners[tris])])
        weights = traced.bary[sel] if mat.mode == "GOURAUD" else np.ones((int(sel.sum()), 1))
        interpolated = np.einsum("pk,pkc->pc", weights, at_corners[where.reshape(-1)])
        image[sel] = interpolated if mat.texture is None else \
            _textured(state, mat, traced, meshes, sel, interpolated)
    return image, departed


def _textured(state, mat, traced, meshes, sel, pri_sec):
    """The colours of ``sel``'s fragments from their interpolated (primary, secondary)
    colours ``pri_sec`` (P, 6): gl_spec.fragment with the texel at the hit's UV."""
    texture = mat.texture
    uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((len(m.corners), 3, 2))
                          for m in meshes])
    uv = np.einsum("pk,pki->pi", traced.bary[sel], uvs[traced.triangle[sel]])
    env = dict(env_mode=texture.env_mode, format=texture.format, env_color=texture.env_color)
    return np.array([gl_spec.fragment(
        list(ps[:3]), list(ps[3:]), gl_spec.lit_alpha({"diffuse": mat.diffuse}),
        state.light_model.color_control,
        gl_spec.sample(texture.texels, s, t, texture.filter, texture.wrap), env)[:3]
        for ps, (s, t) in zip(pri_sec, uv)])


def _backfacing(camera, triangle):
    """Whether ``camera`` sees the back of ``triangle`` (3, 3), counter-clockwise in front."""
    ng = np.cross(triangle[1] - triangle[0], triangle[2] - triangle[0])
    sight = -np.asarray(camera.axis_z) if camera.ortho else \
        triangle.mean(0) - np.asarray(camera.location)
    return bool(np.dot(ng, sight) > 0)
