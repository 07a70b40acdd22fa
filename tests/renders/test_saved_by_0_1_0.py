"""A file saved by 0.1.0 (whose mode identifiers were 'pixel', 'gouraud', 'flat') keeps its
meaning now that they are PIXEL, GOURAUD, FLAT: Blender stores an enum as its item's number,
and the numbers stayed. ``fixtures/saved_by_0_1_0.blend`` was made by
``fixtures/make_saved_by_0_1_0.py`` with the 0.1.0 code; the same script's ``build`` makes
the scene afresh with the current code, which is what the loaded file must equal."""

import os

import numpy as np
import pytest

from fixtures import make_saved_by_0_1_0 as made

pytestmark = pytest.mark.bpy

FIXTURE = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures",
                       "saved_by_0_1_0.blend")
MODES = ("PIXEL", "GOURAUD", "FLAT")
RESOLUTION = (144, 96)  # enough pixels off triangle edges on every low-poly object


def open_fixture(bpy):
    bpy.ops.wm.open_mainfile(filepath=FIXTURE, load_ui=False)
    return bpy.context.scene


def attributes_read(tree):
    """The attribute names the tree's Attribute nodes read, those of the shared groups it
    holds (``Classic Surface``...) included: what kind of tree it is."""
    from classic_shading.addon.trees import light_groups

    names = set()
    for n in tree.nodes:
        if n.bl_idname == "ShaderNodeAttribute":
            names.add(n.attribute_name)
        elif n.bl_idname == "ShaderNodeGroup" and n.node_tree is not None and \
                n.node_tree.get(light_groups.OWNER_KEY):
            names |= attributes_read(n.node_tree)
    return names


def test_the_fixture_is_a_small_compressed_file():
    with open(FIXTURE, "rb") as f:
        magic = f.read(4)
    assert magic[:2] == b"\x1f\x8b" or magic == b"\x28\xb5\x2f\xfd"  # gzip (4.2) or zstd
    assert os.path.getsize(FIXTURE) < 300_000


def test_settings_come_back_with_their_meaning(bpy_clean):
    bpy = bpy_clean
    scene = open_fixture(bpy)
    for name, (mode, rule, normals, model, kd, ks, n) in made.MATERIALS.items():
        mat = bpy.data.materials[name]
        cs = mat.classic_shading
        assert (cs.use, cs.mode, cs.flat_rule, cs.vertex_normals, cs.specular_model) == \
            (True, mode, rule, normals, model), name
        assert cs.shininess == pytest.approx(n) and tuple(cs.diffuse) == pytest.approx(kd)
        assert tuple(cs.specular) == pytest.approx(ks), name
        # what the file holds: the item's number, 0.1.0's and today's alike
        assert mat["classic_shading"]["mode"] == MODES.index(mode), name
    name, mode, rule, normals, model = made.UNUSED
    cs = bpy.data.materials[name].classic_shading
    assert (cs.use, cs.mode, cs.flat_rule, cs.vertex_normals, cs.specular_model) == \
        (False, mode, rule, normals, model)
    for key, value in made.SCENE.items():
        got = getattr(scene.classic_shading, key)
        assert (tuple(got) == pytest.approx(value)) if isinstance(value, tuple) else got == value
    lights = {o.name: o.data for o in scene.objects if o.type == "LIGHT"}
    assert lights["Spot"].classic_shading.spot_exponent == 8.0
    assert lights["Point"].classic_shading.quadratic_attenuation == pytest.approx(0.02)


def test_update_makes_the_tree_each_mode_says(bpy_clean):
    bpy = bpy_clean
    from classic_shading.addon.refresh import bake

    open_fixture(bpy)
    assert bpy.ops.classic_shading.update_materials(scope="ALL") == {"FINISHED"}
    expected = {"GOURAUD": {bake.GOURAUD, bake.GOURAUD_BACK, bake.GOURAUD_SPECULAR,
                            bake.GOURAUD_BACK_SPECULAR},  # two-sided, separate specular
                "FLAT": {bake.FACE_POINT, bake.FACE_NORMAL}}
    for name, (mode, *_rest) in made.MATERIALS.items():
        want = expected.get(mode, {bake.NORMAL})  # per-pixel: the normals it interpolates
        assert attributes_read(bpy.data.materials[name].node_tree) == want, name
        obj = bpy.data.objects[name]
        mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        assert want <= set(mesh.attributes.keys()), name  # and the modifier or bake wrote them


def render(bpy, scene, path):
    from harness import measure

    return measure.render_exr(scene, str(path), resolution=RESOLUTION)


def test_the_old_file_renders_as_the_same_scene_made_now(bpy_clean, tmp_path):
    """The loaded file, brought up to date, renders as the scene built afresh with today's
    identifiers; and both are what the float64 reference says each mode gives, while
    any other mode would be visibly different (so a mode read wrongly cannot pass)."""
    bpy = bpy_clean
    from harness import measure

    scene = open_fixture(bpy)
    assert bpy.ops.classic_shading.update_materials(scope="ALL") == {"FINISHED"}
    old = render(bpy, scene, tmp_path / "old.exr")  # sets the resolution the reference uses
    ref = measure.reference_of(scene)
    pixels = material_pixels(bpy, scene, ref)
    swapped = {other: measure.reference_of(scene, mode=other).color for other in MODES}
    fresh = render(bpy, made.build(lambda meaning: meaning), tmp_path / "fresh.exr")
    covered = old[..., 3] > 0.999
    assert covered.sum() > 0.2 * covered.size
    diff = np.abs(old - fresh).max()
    mask = ref.triangle_interior() & covered
    err = np.abs(old[..., :3] - ref.color)[mask].max()
    for name in made.MATERIALS:
        assert (mask & pixels[name]).sum() >= 10, name
    apart = min(np.abs(swapped[other] - ref.color)[mask & pixels[name]].max()
                for name, (mode, *_rest) in made.MATERIALS.items()
                for other in MODES if other != mode)
    print(f"\n0.1.0 file vs fresh scene: max {diff:.3g}; vs float64 reference "
          f"{err:.3g} over {mask.sum()} px off triangle edges; another mode: >= {apart:.3g}")
    # The same trees and bakes, one sample, a fixed seed: six renders of one scene agree to
    # 0; these two differed by 5e-8 to 2.4e-6 from process to process (in the shininess-40
    # per-pixel highlight; cause not traced), 3e4 times below what a wrong mode does (0.305).
    assert diff <= 1e-5
    assert err <= 3e-4  # Cycles' sample offset times the gradient (README, Accuracy)
    assert apart > 1e-2  # every material would look clearly different in any other mode


def material_pixels(bpy, scene, ref):
    """{material name: the pixels whose nearest hit has that material}."""
    from classic_shading.addon.lighting import reference
    from classic_shading.addon.scene import gather_mesh

    meshes = gather_mesh.scene_meshes(scene, bpy.context.evaluated_depsgraph_get())
    names, of_triangle = reference.material_indices(meshes)
    hit = ref.triangle >= 0
    index = np.where(hit, of_triangle[np.maximum(ref.triangle, 0)], -1)
    return {name: hit & (index == i) for i, name in enumerate(names)}
