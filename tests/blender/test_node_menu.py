"""Shader editor > Add > Classic Shading: every Classic group, before any is in the file."""

import types

import pytest

from classic_shading.addon.interface import node_menu

pytestmark = pytest.mark.bpy


class Recorder:
    """Stands in for UILayout (Blender draws menus only in a window): records the calls."""

    def __init__(self):
        self.calls = []

    def __getattr__(self, name):
        def method(*args, **kwargs):
            props = types.SimpleNamespace()
            self.calls.append((name, args, kwargs, props))
            return props
        return method


def drawn(fn, tree_type="ShaderNodeTree"):
    layout = Recorder()
    fn(types.SimpleNamespace(layout=layout),
       types.SimpleNamespace(space_data=types.SimpleNamespace(tree_type=tree_type)))
    return layout.calls


def shader_editor(bpy, tree):
    """A node editor area showing ``tree`` (pinned), and what an operator's context needs."""
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type not in ("PROPERTIES", "OUTLINER"))
    area.type = "NODE_EDITOR"
    area.ui_type = "ShaderNodeTree"
    space = area.spaces.active
    space.pin = True
    space.node_tree = tree
    region = next(r for r in area.regions if r.type == "WINDOW")
    return space, dict(window=win, area=area, region=region, space_data=space)


def new_material(bpy, name="M"):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True  # 5.x materials always have a tree
    return mat


def test_the_submenu_hangs_on_the_shader_add_menu(bpy_clean):
    bpy = bpy_clean
    host = getattr(bpy.types, node_menu.HOST)
    assert node_menu._draw_submenu in host.draw._draw_funcs
    assert hasattr(bpy.types, node_menu.NODE_MT_classic_shading_add.bl_idname)
    calls = [(name, args) for name, args, _, _ in drawn(node_menu._draw_submenu)]
    assert ("menu", ("NODE_MT_classic_shading_add",)) in calls
    assert drawn(node_menu._draw_submenu, "GeometryNodeTree") == []  # shader trees only


def test_the_submenu_lists_every_group_add_node_groups_makes(bpy_clean):
    bpy = bpy_clean
    calls = drawn(node_menu.NODE_MT_classic_shading_add.draw)
    items = [(args[0], kwargs["text"], props.group) for name, args, kwargs, props in calls
             if name == "operator"]
    assert all(op == "classic_shading.add_node_group" and text == group
               for op, text, group in items)
    assert len(items) == len({group for _, _, group in items})
    assert not bpy.data.node_groups  # nothing generated yet, and the menu is full already
    assert bpy.ops.classic_shading.add_node_groups() == {"FINISHED"}
    assert {group for _, _, group in items} == {g.name for g in bpy.data.node_groups}


def test_choosing_one_builds_the_group_and_adds_a_node_at_the_cursor(bpy_clean):
    bpy = bpy_clean
    mat = new_material(bpy)
    space, ctx = shader_editor(bpy, mat.node_tree)
    space.cursor_location = (120.0, -40.0)
    before = set(mat.node_tree.nodes)
    assert "Classic Spot Light" not in bpy.data.node_groups
    with bpy.context.temp_override(**ctx):
        assert bpy.ops.classic_shading.add_node_group(group="Classic Spot Light") == {"FINISHED"}
        assert bpy.ops.classic_shading.add_node_group(group="Classic Spot Light") == {"FINISHED"}
    added = [n for n in mat.node_tree.nodes if n not in before]
    assert [n.bl_idname for n in added] == ["ShaderNodeGroup"] * 2
    group = bpy.data.node_groups["Classic Spot Light"]
    assert all(n.node_tree == group for n in added)  # built once, then reused
    assert [g.name for g in bpy.data.node_groups if g.name.startswith("Classic Spot Light")] == \
        ["Classic Spot Light"]
    assert tuple(added[-1].location) == pytest.approx((120.0, -40.0))
    assert mat.node_tree.nodes.active == added[-1] and added[-1].select and not added[0].select
    inputs = {s.name for s in group.interface.items_tree if s.in_out == "INPUT"}
    assert {"P", "light_position", "spot_direction", "cos_cutoff", "exponent"} <= inputs
    # its parts (nested groups) came with it
    assert {"Classic Light Vector", "Classic Attenuation", "Classic Spot Factor"} <= \
        {g.name for g in bpy.data.node_groups}


def test_an_unknown_group_is_refused_by_name(bpy_clean):
    bpy = bpy_clean
    mat = new_material(bpy)
    _, ctx = shader_editor(bpy, mat.node_tree)
    count = len(mat.node_tree.nodes)
    with bpy.context.temp_override(**ctx), pytest.raises(RuntimeError, match="'Nope' is not a"):
        bpy.ops.classic_shading.add_node_group(group="Nope")
    assert len(mat.node_tree.nodes) == count and not bpy.data.node_groups


def test_the_operator_needs_a_shader_editor(bpy_clean):
    assert not bpy_clean.ops.classic_shading.add_node_group.poll()
