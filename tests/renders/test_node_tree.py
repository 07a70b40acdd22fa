"""The generated node tree as a student reads it: frames per light, named sockets with
descriptions, left to right; regenerating keeps the user's nodes; the full tree renders the
same as the pruned one."""

import numpy as np

from classic_shading.node_groups import TERMS
from classic_shading.node_groups.node_backend import PREFIX
from harness import measure
from scenes import builders as scenes


def absolute(node):
    x, y = node.location
    parent = node.parent
    while parent is not None:
        x, y = x + parent.location.x, y + parent.location.y
        parent = parent.parent
    return x, y


def test_one_frame_per_light_labelled_with_type_and_terms(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.data.lights["Sun"].classic_shading.specular = (0, 0, 0, 1)
    bpy_clean.ops.classic_shading.update_materials()
    material_tree = bpy_clean.data.materials["Shiny"].node_tree
    # the lights' parts are one group node of the material's tree, shared by the materials
    # that need the same of each light (light_groups.py); inside it, a frame per light
    (tree,) = [n.node_tree for n in material_tree.nodes if n.bl_idname == "ShaderNodeGroup"
               and n.node_tree.name.startswith("Classic Lights")]
    assert tree.name == "Classic Lights: Point, Spot, Sun"
    frames = sorted(n.label for n in tree.nodes if n.bl_idname == "NodeFrame")
    assert frames == ['Directional "Sun": (diffuse)',
                      'Point "Point": att (ambient + diffuse + specular)',
                      'Spot "Spot": spot (diffuse + specular)'], frames
    groups = [n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup"]
    assert groups and all(n.parent is not None for n in groups)
    # each light's frame holds its part (a group of its own, shared too), built of the term
    # groups
    inside = {g.node_tree.name for n in groups for g in n.node_tree.nodes
              if g.bl_idname == "ShaderNodeGroup"}
    assert inside >= {"Classic Diffuse", "Classic Point Light", "Classic Blinn-Phong Specular"}
    assert {n.node_tree.name for n in groups} == {f"Classic {label}" for label in frames}


def test_sockets_are_the_equations_symbols_with_descriptions(bpy_clean):
    bpy_clean.ops.classic_shading.add_node_groups()
    expect = {
        "Classic Diffuse": ["n", "l", "k_d", "I_d"],
        "Classic Blinn-Phong Specular": ["n", "l", "v", "k_s", "I_s", "n_shiny"],
        "Classic Phong Specular": ["n", "l", "v", "k_s", "I_s", "n_shiny"],
        "Classic Ambient": ["k_a", "I_a"],
        "Classic Spot Light": ["P", "light_position", "spot_direction", "cos_cutoff",
                               "exponent", "k_c", "k_l", "k_q"],
    }
    for name in TERMS:
        tree = bpy_clean.data.node_groups[name]
        assert tree.description, name
        items = [i for i in tree.interface.items_tree if i.item_type == "SOCKET"]
        assert all(i.description for i in items), name
        if name in expect:
            assert [i.name for i in items if i.in_out == "INPUT"] == expect[name]


def test_left_to_right(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    tree = bpy_clean.data.materials["Shiny"].node_tree
    for link in tree.links:
        a, b = link.from_node, link.to_node
        if a.name.startswith(PREFIX) and b.name.startswith(PREFIX):
            assert absolute(a)[0] < absolute(b)[0], (a.name, b.name)


def test_regenerating_keeps_the_users_nodes(bpy_clean):
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    tree = bpy_clean.data.materials["Shiny"].node_tree
    note = tree.nodes.new("ShaderNodeValue")
    note.name = "My value"
    note.outputs[0].default_value = 0.25
    mine = tree.nodes.new("ShaderNodeBsdfPrincipled")
    mine.name = "My BSDF"
    bpy_clean.data.lights["Point"].classic_shading.diffuse = (0.2, 0.3, 0.4, 1.0)
    bpy_clean.ops.classic_shading.update_materials()
    assert tree.nodes["My value"].outputs[0].default_value == 0.25
    assert "My BSDF" in tree.nodes


def test_every_term_tree_renders_the_same(bpy_clean):
    scene = scenes.three_lights_scene()
    bpy_clean.data.lights["Sun"].classic_shading.specular = (0, 0, 0, 1)
    bpy_clean.ops.classic_shading.update_materials()
    mat = bpy_clean.data.materials["Shiny"]
    pruned_nodes = len(mat.node_tree.nodes)
    pruned = measure.render_exr(scene)
    mat.classic_shading.full_tree = True
    bpy_clean.ops.classic_shading.update_materials()
    full_nodes = len(mat.node_tree.nodes)
    full = measure.render_exr(scene)
    print(f"\npruned {pruned_nodes} nodes, every term {full_nodes} nodes, "
          f"max difference {np.abs(full - pruned).max():.3g}")
    assert full_nodes > pruned_nodes
    assert np.abs(full - pruned).max() <= 2e-6
