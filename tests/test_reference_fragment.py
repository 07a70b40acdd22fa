"""The float64 reference renderer's texturing, colour material, fog and per-object lights,
pixel by pixel against tests/gl_spec.py (the independent scalar transcription): the spec is
given the reference's own hits (position, barycentrics), and everything else -- the UV, the
texel, the lit colours at the pixel, the corners or the face, the fragment's operations --
it computes itself."""

import dataclasses

import numpy as np
import pytest

import gl_spec
from classic_shading.addon.lighting import reference, texturing
from classic_shading.addon.lighting.state import (Camera, ColorMaterial, Fog, Light,
                                                  LightingState, LightModel, Material,
                                                  ObjectLights, Texture)
from test_equation import _spec_lights

TOL = 1e-12


def _camera():
    # at (0, -4, 0.3) looking down +Y, a little from above is not needed: straight on
    M = ((1.0, 0.0, 0.0, 0.1), (0.0, 0.0, -1.0, -4.0), (0.0, 1.0, 0.0, 0.2),
         (0.0, 0.0, 0.0, 1.0))
    return Camera("Camera", M, (-0.3, 0.3, -0.3, 0.3), resolution=(24, 24))


def _quad(name, material_names, y=0.0, cm=None, rule_last=True):
    """Two triangles of the square [-1, 1]^2 in the plane y, facing -Y (the camera), with
    skewed normals, UVs running past [0, 1] (for REPEAT against CLAMP) and vertex colours."""
    p = np.array([[-1, y, -1], [1, y, -1], [1, y, 1], [-1, y, 1]], float)
    nrm = np.array([[-0.3, -1, -0.2], [0.4, -1, -0.1], [0.2, -1, 0.5], [-0.2, -1, 0.3]])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    uv = np.array([[-0.3, -0.2], [1.4, -0.1], [1.2, 1.3], [-0.1, 1.1]])
    col = np.array([[0.9, 0.1, 0.2], [0.1, 0.8, 0.3], [0.2, 0.3, 0.9], [0.7, 0.7, 0.1]])
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    # flat: the polygon (one quad) lit at its centre or its last vertex (index 3)
    face_p = np.repeat(p[3:4] if rule_last else p.mean(0, keepdims=True), 2, 0)
    face_n = np.repeat(nrm[3:4], 2, 0)
    face_c = np.repeat(col[3:4] if rule_last else col.mean(0, keepdims=True), 2, 0)
    return reference.MeshData(name, p[tris], nrm[tris], np.zeros(2, np.int64), material_names,
                              face_p, face_n, uvs=uv[tris], colors=col[tris], face_colors=face_c)


def _texels():
    rng = np.random.default_rng(5)
    return np.round(rng.uniform(0, 1, (5, 7, 4)) * 255) / 255  # codes / 255


def _state(material, fog=None, objects=(), clamp=True):
    lights = [Light("Key", "POINT", position=(1.5, -2.0, 1.0), ambient=(0.1, 0.1, 0.1, 1),
                    specular=(1, 1, 1, 1), linear_attenuation=0.1),
              Light("Fill", "DIRECTIONAL", direction=(-0.5, -1.0, 0.3), diffuse=(0.3, 0.4, 0.5, 1),
                    specular=(0.5, 0.5, 0.5, 1))]
    return LightingState(lights, [material], LightModel(
        ambient=(0.2, 0.2, 0.2, 1), clamp=clamp, color_control="SEPARATE_SPECULAR_COLOR"),
        _camera(), fog=fog, objects=list(objects)).validate()


def _material(mode, texture=None, cm=None):
    return Material("M", emission=(0.05, 0.0, 0.02, 1), ambient=(0.3, 0.2, 0.2, 1),
                    diffuse=(0.7, 0.6, 0.5, 1), specular=(0.6, 0.6, 0.6, 1), shininess=20.0,
                    mode=mode, flat_rule="PROVOKING", texture=texture, color_material=cm)


def _spec_image(state, mesh, result, mode):
    """gl_spec's colour at every covered pixel, from the reference's hits only."""
    material = state.materials[0]
    cam, lm = state.camera, state.light_model
    lights = _spec_lights(state.lights_reaching(mesh.name))
    M = np.asarray(cam.matrix_world)
    base = dict(emission=material.emission, ambient=material.ambient, diffuse=material.diffuse,
                specular=material.specular, shininess=material.shininess)
    tex = material.texture
    texels = None if tex is None else tex.texels.tolist()
    model = dict(ambient=lm.ambient, local_viewer=lm.local_viewer)

    def lit(P, n, color):
        m = base if material.color_material is None else gl_spec.color_material(
            base, list(color) + [1.0], material.color_material.mode)
        pri, sec = gl_spec.gl_color(list(P), list(n), list(cam.location), list(cam.axis_z),
                                    lights, m, model)
        return gl_spec.clamp_colors(pri, sec, lm.color_control)

    out = np.zeros(result.color.shape)
    for y, x in zip(*np.nonzero(result.mask)):
        t, b = result.triangle[y, x], result.bary[y, x]
        P = result.position[y, x]
        if mode == "PIXEL":
            n = b @ mesh.normals[t]
            pri, sec = lit(P, n / np.linalg.norm(n), b @ mesh.colors[t])
        elif mode == "GOURAUD":
            cs = [lit(mesh.corners[t][k], mesh.normals[t][k], mesh.colors[t][k]) for k in range(3)]
            pri = [sum(b[k] * cs[k][0][c] for k in range(3)) for c in range(3)]
            sec = [sum(b[k] * cs[k][1][c] for k in range(3)) for c in range(3)]
        else:
            pri, sec = lit(mesh.face_points[t], mesh.face_normals[t], mesh.face_colors[t])
        tau = None
        if tex is not None:
            s_, t_ = b @ mesh.uvs[t]
            tau = gl_spec.sample(texels, s_, t_, tex.filter, tex.wrap)
            if tex.format == "RGB":
                tau[3] = 1.0
        p_eye = (P - M[:3, 3]) @ M[:3, :3]
        fog = None if state.fog is None else dataclasses.asdict(state.fog)
        texd = None if tex is None else dict(env_mode=tex.env_mode, format=tex.format,
                                             env_color=tex.env_color)
        # colours already clamped: gl_spec.fragment clamps again, which changes nothing
        out[y, x] = gl_spec.fragment(pri, sec, 1.0, "SEPARATE_SPECULAR_COLOR", tau, texd, fog,
                                     list(p_eye))[:3]
    return out


MODES = ["PIXEL", "GOURAUD", "FLAT"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_mode,fmt,filt,wrap", [
    ("MODULATE", "RGBA", "LINEAR", "REPEAT"), ("REPLACE", "RGB", "NEAREST", "REPEAT"),
    ("DECAL", "RGBA", "NEAREST", "CLAMP_TO_EDGE"), ("BLEND", "RGB", "LINEAR", "CLAMP_TO_EDGE"),
    ("ADD", "RGBA", "LINEAR", "REPEAT")])
def test_textures_in_every_mode(mode, env_mode, fmt, filt, wrap):
    tex = Texture("T", env_mode=env_mode, format=fmt, filter=filt, wrap=wrap,
                  env_color=(0.2, 0.9, 0.4, 1.0), texels=_texels())
    state = _state(_material(mode, texture=tex))
    mesh = _quad("Quad", ["M"])
    result = reference.render(state, [mesh])
    assert result.mask.sum() > 300
    want = _spec_image(state, mesh, result, mode)
    assert np.abs(result.color - want)[result.mask].max() < TOL


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("cm_mode", ["AMBIENT_AND_DIFFUSE", "AMBIENT", "DIFFUSE", "SPECULAR",
                                     "EMISSION"])
def test_color_material_in_every_mode(mode, cm_mode):
    state = _state(_material(mode, cm=ColorMaterial("Col", cm_mode)))
    mesh = _quad("Quad", ["M"])
    result = reference.render(state, [mesh])
    want = _spec_image(state, mesh, result, mode)
    assert np.abs(result.color - want)[result.mask].max() < TOL


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("fog", [
    Fog("LINEAR", start=3.0, end=6.0, color=(0.5, 0.6, 0.7, 1)),
    Fog("EXP", density=0.3, color=(0.9, 0.2, 0.1, 1), distance="EYE_RADIAL"),
    Fog("EXP2", density=0.25, color=(0.1, 0.2, 0.9, 1))])
def test_fog_in_every_mode(mode, fog):
    tex = Texture("T", env_mode="MODULATE", texels=_texels())
    state = _state(_material(mode, texture=tex), fog=fog)
    mesh = _quad("Quad", ["M"])
    result = reference.render(state, [mesh])
    want = _spec_image(state, mesh, result, mode)
    assert np.abs(result.color - want)[result.mask].max() < TOL


@pytest.mark.parametrize("mode", MODES)
def test_per_object_lights(mode):
    # the same material on two objects; light linking keeps "Key" off the far one
    state = _state(_material(mode), objects=[ObjectLights("Far", ("Fill",), ("M",))])
    near, far = _quad("Near", ["M"]), _quad("Far", ["M"], y=0.5)
    near.corners[..., 0] -= 1.1  # side by side
    far.corners[..., 0] += 1.1
    far.face_points[..., 0] += 1.1
    near.face_points[..., 0] -= 1.1
    state.camera.frame = (-0.6, 0.6, -0.6, 0.6)
    result = reference.render(state, [near, far])
    for mesh, offset in ((near, 0), (far, 2)):
        sel = result.mask & (result.triangle >= offset) & (result.triangle < offset + 2)
        sub = dataclasses.replace(result, mask=sel, triangle=result.triangle - offset)
        want = _spec_image(state, mesh, sub, mode)
        assert sel.sum() > 50
        assert np.abs(result.color - want)[sel].max() < TOL
    # and "Key" does light the near one: the two differ by more than the geometry's change
    all_lights = reference.render(dataclasses.replace(state, objects=[]), [near, far])
    far_px = result.mask & (result.triangle >= 2)
    assert np.abs(all_lights.color - result.color)[far_px].max() > 0.05


@pytest.mark.parametrize("filt", ["NEAREST", "LINEAR"])
@pytest.mark.parametrize("wrap", ["REPEAT", "CLAMP_TO_EDGE"])
def test_sampler_against_gl_spec(filt, wrap):
    texels = _texels()
    rng = np.random.default_rng(9)
    uv = rng.uniform(-1.5, 2.5, (400, 2))
    uv[:40] = (np.floor(uv[:40] * [7, 5]) + 0.5) / [7, 5]  # texel centres exactly
    got = texturing.sample(texels, uv, filt, wrap)
    want = np.array([gl_spec.sample(texels.tolist(), s, t, filt, wrap) for s, t in uv])
    assert np.abs(got - want).max() < 1e-13
    # a texel centre gives that texel exactly, whatever the filter
    if wrap == "REPEAT":
        i = np.mod(np.floor(uv[:40, 0] * 7).astype(int), 7)
        j = np.mod(np.floor(uv[:40, 1] * 5).astype(int), 5)
        assert np.abs(got[:40] - texels[j, i]).max() < 1e-13


def test_texel_boundaries_are_found():
    tex = Texture("T", filter="NEAREST", texels=_texels())
    uv = np.array([[1 / 7 + 1e-4, 0.3 / 5], [0.5 / 7, 0.5 / 5]])
    assert texturing.near_texel_boundary(tex, uv).tolist() == [True, False]
    tex.filter = "LINEAR"
    assert texturing.near_texel_boundary(tex, uv).tolist() == [False, True]
