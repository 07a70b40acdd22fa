"""The real-asset corpus (tests/fixtures/corpus, scenes/corpus.py) in every mode against the
float64 reference traced through Cycles' own sample point, and in Gouraud and flat (OpenGL's
provoking vertex) replayed in Mesa's fixed-function OpenGL (gl_replay) against the reference
at the same pixel centres (``corpus_check.against_mesa``): Mesa's rule where it departs from
the specification (tests/mesa_rules.py, shininess 0), centres within Mesa's vertex snapping
of a triangle edge left out (tolerances.MESA_SNAP_PX).

Pixels compared: ``harness.surface_mask`` (all covered pixels but silhouettes, occlusion
boundaries, folds and creases); a triangle-edge mask would leave nothing of the bunny.
Tolerances: ``tolerances.corpus_allowance`` (per pixel: derived floors plus the ray's float32
precision times the colour's slope). Cases that fail today for what another item of issue 23
fixes are strict xfails naming it, with their figure of today in /work/notes/corpus.md."""

import numpy as np
import pytest

import corpus_check
import needs
from scenes import corpus
from tolerances import corpus_allowance, corpus_mesa_allowance

MODELS = list(corpus.MODELS)
CURVED = {"obj_vn", "fbx", "ngons", "bunny", "modifiers"}  # the cubes' normals are exact
CUSTOM_CURVED = {"obj_vn", "fbx", "modifiers"}  # custom normals (vn, FBX, Weighted Normal)


def _version():
    import bpy

    return bpy.app.version


def expected_failure(name, mode):
    """Why (name, mode) fails today on this Blender, or None."""
    v = _version()
    if name == "modifiers" and mode == "GOURAUD" and v < (4, 5, 0):
        return ("4.2 refuses Gouraud under modifiers that change the topology (Mirror, "
                "Array, Bevel, Solidify): no item of issue 23 fixes it")
    return None


@pytest.mark.parametrize("mode", corpus.MODES)
@pytest.mark.parametrize("name", MODELS)
def test_corpus_against_the_reference(bpy_clean, request, name, mode):
    why = expected_failure(name, mode)
    if why is not None:
        request.applymarker(pytest.mark.xfail(strict=True, reason=why))
    scene = corpus.corpus_scene(name, mode)
    r = corpus_check.against_reference(scene, f"{name} {mode}", instances=name == "instances")
    allow = (corpus_allowance(mode, r.traced.color, r.camera, dense=corpus.MODELS[name].dense)
             + r.texture)[r.keep]
    d = np.abs(r.image[..., :3] - r.traced.color)[r.keep]
    print(f"allowed up to {allow.max():.3g}, worst difference/allowed {(d / allow).max():.3g}")
    # most of the surface is compared: measured 45 % (the instanced cows, small and
    # legged) to 94 % (the bunny) of the covered pixels (drawn: not cut out)
    assert r.figures.pixels >= 0.4 * int(r.drawn.sum()) > 0, str(r)
    assert abs(int(r.drawn.sum()) - int((r.image[..., 3] > 0.5).sum())) <= \
        2 + int(r.ties.sum()), str(r)
    assert (d <= allow).all(), (str(r), float((d / allow).max()))


@pytest.mark.parametrize("mode", corpus.MODES)
def test_the_cut_outs_are_cut(bpy_clean, mode):
    """Where the fragment's alpha (the diffuse alpha times the RGBA texture's, filtered as
    gl_spec.sample filters it at the hit's UV) is under the glTF's cutoff (0.42) nothing is
    drawn, and everything else is: the conversion read the importer's Mix between the image
    and Base Color (baseColorFactor) and its alpha clip."""
    import bpy

    scene = corpus.corpus_scene("gltf_cutout", mode)
    cs = bpy.data.materials["Alpha_Mask"].classic_shading
    assert cs.texture.use and cs.texture.format == "RGBA" and cs.texture.env_mode == "MODULATE"
    assert (cs.alpha.test, cs.alpha.func) == (True, "GEQUAL") and cs.alpha.ref == \
        pytest.approx(0.42, rel=0, abs=1e-7)
    r = corpus_check.against_reference(scene, f"gltf_cutout {mode} (cut-outs)")
    hit, cut = r.traced.mask, r.traced.mask & ~r.drawn
    drawn = r.image[..., 3] > 0.5
    print(f"cut-out under {int(hit.sum())} covered px: {int(cut.sum())} cut, drawn there "
          f"{int((drawn & cut & ~r.ties).sum())}; not cut {int((hit & ~cut).sum())}, left "
          f"empty there {int((~drawn & hit & ~cut & ~r.ties).sum())}; alpha ties "
          f"{int(r.ties.sum())}")
    assert cut.sum() > 100 and (hit & ~cut).sum() > 100
    assert not (drawn & cut & ~r.ties).any() and (drawn | cut | r.ties)[hit].all()


def test_the_gltf_color_attribute_is_the_color_material(bpy_clean):
    """glTF's COLOR_0 times baseColorFactor (the importer's Color Factor Mix over a Color
    Attribute node on 4.2, an Attribute node on 5.3) is converted, not set by hand, to colour
    material AMBIENT_AND_DIFFUSE naming the mesh's attribute, on each of the cube's six
    materials (what the comparisons with the reference and Mesa then render)."""
    import bpy

    corpus.corpus_scene("gltf_slots", "GOURAUD")
    cube = bpy.data.objects["all_mat_vc"]
    wanted = corpus.MODELS["gltf_slots"].color_attribute
    assert wanted in cube.data.color_attributes
    for slot in cube.material_slots:
        cm = slot.material.classic_shading.color_material
        assert (cm.use, cm.attribute, cm.mode) == (True, wanted, "AMBIENT_AND_DIFFUSE"), \
            slot.material.name
    assert len(cube.material_slots) == 6


# gl_replay draws the scene's objects, not the depsgraph's instances (nor does the exported
# state name an instance): the instanced scene has nothing to replay
MESA_MODELS = [m for m in MODELS if m != "instances"]
TOPOLOGY_REFUSED = "change the number of vertices or corners"


@pytest.mark.parametrize("mode", ["GOURAUD", "FLAT"])
@pytest.mark.parametrize("name", MESA_MODELS)
def test_corpus_against_mesa(bpy_clean, name, mode):
    import gl_offscreen

    ok, why_not = gl_offscreen.available()
    needs.check(ok, needs.MESA, why_not)
    if name == "modifiers" and _version() < (4, 5, 0):
        # 4.2 bakes Gouraud and the provoking vertex's flat on the mesh: the topology
        # modifiers are refused with the object and the modifiers named, nothing is made
        with pytest.raises(RuntimeError, match=TOPOLOGY_REFUSED):
            corpus.corpus_scene(name, mode, flat_rule="PROVOKING")
        return
    scene = corpus.corpus_scene(name, mode, flat_rule="PROVOKING")  # OpenGL's flat rule
    r = corpus_check.against_mesa(scene, f"{name} {mode}")
    allow = corpus_mesa_allowance(mode) + r.texture[r.keep]
    print(f"allowed up to {allow.max():.3g}, worst difference/allowed "
          f"{(r.difference / allow).max():.3g}")
    assert r.keep.sum() >= 0.4 * r.mask.covered > 0, str(r)
    drawn = r.gl_image[..., 3] > 0.0  # cleared to alpha 0; a fragment's alpha can be < 0.5
    assert drawn[r.keep & ~r.cut].all(), ("Mesa leaves compared pixels empty", str(r))
    assert not drawn[r.keep & r.cut].any(), ("Mesa draws what the alpha test cuts", str(r))
    assert (r.difference <= allow).all(), (str(r), float((r.difference / allow).max()))
