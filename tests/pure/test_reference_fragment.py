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
from classic_shading.addon.lighting.state import (
    AlphaTest,
    Blend,
    Camera,
    ColorMaterial,
    Fog,
    Light,
    LightingState,
    LightModel,
    Material,
    ObjectLights,
    Texture,
)
from random_states import spec_lights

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
    alpha = np.array([0.2, 1.3, -0.1, 0.9])  # outside [0, 1] too: clamped
    tris = np.array([[0, 1, 2], [0, 2, 3]])
    # flat: the polygon (one quad) lit at its centre or its last vertex (index 3)
    face_p = np.repeat(p[3:4] if rule_last else p.mean(0, keepdims=True), 2, 0)
    face_n = np.repeat(nrm[3:4], 2, 0)
    face_c = np.repeat(col[3:4] if rule_last else col.mean(0, keepdims=True), 2, 0)
    face_a = np.repeat(alpha[3] if rule_last else alpha.mean(), 2)
    return reference.MeshData(name, p[tris], nrm[tris], np.zeros(2, np.int64), material_names,
                              face_p, face_n, uvs=uv[tris], colors=col[tris], face_colors=face_c,
                              alphas=alpha[tris], face_alphas=face_a)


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


def _spec_image(state, mesh, result, mode, material=None, rgba=False):
    """gl_spec's colour (``rgba``: and alpha) at every covered pixel, from the reference's
    hits only."""
    material = material or state.materials[0]
    cam, lm = state.camera, state.light_model
    lights = spec_lights(state.lights_reaching(mesh.name))
    M = np.asarray(cam.matrix_world)
    base = dict(emission=material.emission, ambient=material.ambient, diffuse=material.diffuse,
                specular=material.specular, shininess=material.shininess)
    tex = material.texture
    texels = None if tex is None else tex.texels.tolist()
    model = dict(ambient=lm.ambient, local_viewer=lm.local_viewer)

    def lit(P, n, color, alpha=1.0):
        m = base if material.color_material is None else gl_spec.color_material(
            base, list(color) + [alpha], material.color_material.mode)
        pri, sec = gl_spec.gl_color(list(P), list(n), list(cam.location), list(cam.axis_z),
                                    lights, m, model)
        return gl_spec.clamp_colors(pri, sec, lm.color_control) + (gl_spec.lit_alpha(m),)

    out = np.zeros(result.color.shape[:2] + (4 if rgba else 3,))
    for y, x in zip(*np.nonzero(result.mask)):
        t, b = result.triangle[y, x], result.bary[y, x]
        P = result.position[y, x]
        if mode == "PIXEL":  # the extension's own: the vertex alpha interpolated, then clamped
            n = b @ mesh.normals[t]
            pri, sec, a = lit(P, n / np.linalg.norm(n), b @ mesh.colors[t], b @ mesh.alphas[t])
        elif mode == "GOURAUD":  # each vertex's lit alpha (clamped), interpolated
            cs = [lit(mesh.corners[t][k], mesh.normals[t][k], mesh.colors[t][k],
                      mesh.alphas[t][k]) for k in range(3)]
            pri = [sum(b[k] * cs[k][0][c] for k in range(3)) for c in range(3)]
            sec = [sum(b[k] * cs[k][1][c] for k in range(3)) for c in range(3)]
            a = sum(b[k] * cs[k][2] for k in range(3))
        else:
            pri, sec, a = lit(mesh.face_points[t], mesh.face_normals[t], mesh.face_colors[t],
                              mesh.face_alphas[t])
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
        out[y, x] = gl_spec.fragment(pri, sec, a, "SEPARATE_SPECULAR_COLOR", tau, texd, fog,
                                     list(p_eye))[:out.shape[2]]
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


# --- version 3: the alpha test and blending, over what is behind ------------------------------

ALPHA_CASES = [
    ("cut-out of a texture's alpha", dict(texture="MODULATE"), AlphaTest("GREATER", 0.45), False),
    ("cut-out of the vertex alpha", dict(cm="DIFFUSE"), AlphaTest("LESS", 0.5), False),
    ("blend of a texture's alpha", dict(texture="REPLACE"), None, True),
    ("blend of the vertex alpha", dict(cm="AMBIENT_AND_DIFFUSE"), None, True),
    ("cut-out and blend", dict(texture="MODULATE", cm="DIFFUSE"), AlphaTest("GEQUAL", 0.3),
     True)]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("label, options, test, blend", ALPHA_CASES,
                         ids=[c[0] for c in ALPHA_CASES])
def test_alpha_over_what_is_behind_in_every_mode(mode, label, options, test, blend):
    """A translucent quad in front of an opaque one: where the test fails the ray goes on
    and the back quad shows; a blended fragment is composited over it (gl_spec.blend). Both
    fragments from gl_spec, at the reference's own hits (the back one's from a render of the
    back quad alone)."""
    tex = None if "texture" not in options else Texture(
        "T", env_mode=options["texture"], texels=_texels(), filter="NEAREST")
    cm = None if "cm" not in options else ColorMaterial("Col", options["cm"])
    front = dataclasses.replace(_material(mode, texture=tex, cm=cm), alpha_test=test,
                                blend=Blend() if blend else None)
    front.diffuse = (0.7, 0.6, 0.5, 0.8)
    back = Material("W", emission=(0.1, 0.3, 0.1, 1), diffuse=(0.3, 0.4, 0.9, 1), mode=mode,
                    flat_rule="PROVOKING")
    state = _state(front)
    state.materials.append(back)
    near, far = _quad("Near", ["M"]), _quad("Far", ["W"], y=0.7)
    far.corners[..., [0, 2]] *= 2.0  # behind every pixel of the near quad
    result = reference.render(state, [near, far])
    behind = reference.render(state, [far])
    on_near = result.mask & (result.triangle < 2)
    want_front = _spec_image(state, near, dataclasses.replace(result, mask=on_near), mode,
                             front, rgba=True)
    want_back = _spec_image(state, far, behind, mode, back)
    want = np.zeros(result.color.shape)
    shown = {"passed": 0, "cut": 0}
    covered = np.zeros(on_near.shape, bool)  # the front fragment alone is seen
    for y, x in zip(*np.nonzero(on_near)):
        rgba, dst = list(want_front[y, x]), list(want_back[y, x]) + [1.0]
        if test is not None and not gl_spec.alpha_test(test.func, test.ref, rgba[3]):
            want[y, x], shown["cut"] = dst[:3], shown["cut"] + 1
        else:
            want[y, x] = gl_spec.blend(rgba, dst)[:3] if blend else rgba[:3]
            shown["passed"] += 1
            covered[y, x] = not blend or rgba[3] == 1.0
    print(f"\n{label}, {mode}: {shown}")
    assert on_near.sum() > 300 and result.layers is not None
    assert np.abs(result.color - want)[on_near].max() < TOL
    if test is not None and not (mode == "FLAT" and tex is None):  # (one alpha per polygon)
        assert shown["passed"] > 20 and shown["cut"] > 20, shown  # the test keeps and cuts
    # behind every pixel the front does not cover the far quad was reached, and only there
    assert (result.layers[..., 1][on_near & ~covered] >= 2).all()
    assert (result.layers[..., 1][on_near & covered] == -1).all()


def test_opaque_scenes_stay_one_layer_and_layers_stop_at_an_opaque_hit():
    state = _state(_material("PIXEL"))
    near, far = _quad("Near", ["M"]), _quad("Far", ["M"], y=0.7)
    assert reference.render(state, [near, far]).layers is None  # no alpha: one cast
    state.materials[0].blend = Blend()
    state.materials[0].diffuse = (0.7, 0.6, 0.5, 0.5)
    result = reference.render(state, [near, far])  # both blended: two layers, then black
    on_near = result.mask & (result.triangle < 2)
    assert result.layers.shape[2] == 3 and (result.layers[..., 2][on_near] == -1).all()
