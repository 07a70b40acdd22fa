"""Objects that cannot be lit are refused one by one: the others are updated, the refused one
keeps everything it had, and the report names it and the value.

The good objects' colours are compared with OpenGL's equation transcribed from the
specification (tests/core_reference.py, float64, one vertex at a time), not with the code
under test: the modifier computes in float32, and test_geometry_nodes.py's TOL32 (1e-5:
a few float32 roundings magnified by a shininess of 40) bounds the difference.
"""

import numpy as np
import pytest

from classic_shading.addon.modifier import shading_modifier
from classic_shading.addon.refresh import bake
from mesh_references import TOL32, reference_colors
from scenes import builders as scenes


def _values(attr):
    width = 4 if attr.data_type == "FLOAT_COLOR" else (3 if "VECTOR" in attr.data_type else 1)
    key = {"FLOAT_COLOR": "color", "FLOAT_VECTOR": "vector"}.get(attr.data_type, "value")
    out = np.empty(len(attr.data) * width, np.float32 if key != "value" or
                   attr.data_type == "FLOAT" else np.int32)
    attr.data.foreach_get(key, out)
    return out


def snapshot(obj):
    """Everything of ``obj`` the update could touch, as bytes and names."""
    mesh = obj.data
    attrs = {a.name: (a.domain, a.data_type, _values(a).tobytes()) for a in mesh.attributes
             if a.data_type in ("FLOAT_COLOR", "FLOAT_VECTOR", "FLOAT", "INT")}
    mats = []
    for slot in obj.material_slots:
        m = slot.material
        tree = sorted((n.name, n.bl_idname) for n in m.node_tree.nodes) if m.node_tree else None
        mats.append((m.name, m.classic_shading.use, m.classic_shading.mode, tree))
    return dict(attrs=attrs, modifiers=[(m.name, m.type) for m in obj.modifiers],
                mesh_props=sorted(mesh.keys()), obj_props=sorted(obj.keys()), mats=mats)


def three_objects(bpy):
    """Two good Gouraud objects (one material already classic, one made classic now) and
    "Odd", whose mesh holds a user attribute under the extension's Gouraud name."""
    scenes.three_lights_scene()
    bpy.data.materials["Shiny"].classic_shading.mode = "GOURAUD"
    matte = scenes.add_material("Matte", mode="GOURAUD", diffuse=(0.2, 0.6, 0.3, 1.0))
    scenes.add_sphere("Ball", location=(1.6, 0.5, -0.4), radius=0.5, segments=24, rings=12,
                      material=matte)
    own = scenes.add_material("Odd Material", mode="GOURAUD", diffuse=(0.9, 0.9, 0.1, 1.0))
    odd = scenes.add_sphere("Odd", location=(-1.6, 0.5, -0.4), radius=0.5, segments=24,
                            rings=12, material=own)
    if bpy.app.version < (5, 0, 0):  # 5.x: every material has its tree
        own.use_nodes = True  # a tree of the user's own, to be kept as it is
    assert own.node_tree is not None and len(own.node_tree.nodes) >= 2
    odd.modifiers.new("Wave", "WAVE")
    user = odd.data.attributes.new(bake.GOURAUD, "FLOAT_COLOR", "POINT")
    user.data.foreach_set("color", np.tile([0.25, 0.5, 0.75, 1.0],
                                           len(user.data)).astype(np.float32))
    return odd


def test_one_refused_object_two_updated(bpy_clean, capsys):
    bpy = bpy_clean
    odd = three_objects(bpy)
    before = snapshot(odd)
    capsys.readouterr()
    assert bpy.ops.classic_shading.update_materials() == {"FINISHED"}
    out = capsys.readouterr().out
    expected = (f"Classic Shading: skipped, left as it was: Odd: attribute = '{bake.GOURAUD}'"
                " exists on the mesh but was not made by Classic Shading; rename it")
    assert f"Warning: {expected}" in out, out  # the WARNING report, one line, naming the value
    assert snapshot(odd) == before  # attributes (bytes), modifiers, material and its tree
    assert not bpy.data.materials["Odd Material"].classic_shading.use
    for name in ("Sphere", "Ball"):
        obj = bpy.data.objects[name]
        assert shading_modifier.ours(obj) and obj.modifiers[-1].name == shading_modifier.MODIFIER
        assert obj.material_slots[0].material.classic_shading.use
        mesh = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        got = np.empty(len(mesh.vertices) * 4, np.float32)
        mesh.attributes[bake.GOURAUD].data.foreach_get("color", got)
        got = got.reshape(-1, 4)
        ref = reference_colors(bpy, obj)
        err = float(np.abs(got[:, :3] - ref).max())
        print(f"\n{name}: modifier vs core_reference (float64), per vertex: {err:.2g}")
        assert np.isfinite(got).all() and err <= TOL32
        assert ref.max() > 0.3  # lit, not black


def test_the_refresh_reports_the_refused_object_once_and_updates_the_rest(bpy_clean,
                                                                         monkeypatch, capfd):
    from classic_shading.addon.refresh import live, notify

    bpy = bpy_clean
    shown = []
    monkeypatch.setattr(notify, "to_interface", lambda message, level="ERROR":
                        shown.append((message, level)) or True)
    odd = three_objects(bpy)
    bpy.data.materials["Odd Material"].classic_shading.use = True  # classic: refused each time
    bpy.ops.classic_shading.update_materials()
    before = snapshot(odd)
    sphere = bpy.data.objects["Sphere"]
    key = sphere.modifiers[-1].node_group[shading_modifier.BUILD_KEY]
    shown.clear()
    live.last_error = ""
    bpy.data.materials["Shiny"].classic_shading.shininess = 12.0  # the refresh runs at once
    live.refresh_now()  # and again: reported once
    assert snapshot(odd) == before
    warnings = [(m, lv) for m, lv in shown if lv == "WARNING"]
    assert len(warnings) == 1 and "Odd: attribute" in warnings[0][0], shown
    assert sphere.modifiers[-1].node_group[shading_modifier.BUILD_KEY] != key  # rebuilt
    mesh = sphere.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    got = np.empty(len(mesh.vertices) * 4, np.float32)
    mesh.attributes[bake.GOURAUD].data.foreach_get("color", got)
    err = float(np.abs(got.reshape(-1, 4)[:, :3] - reference_colors(bpy, sphere)).max())
    assert err <= TOL32, err


def test_a_bad_light_still_stops_everything(bpy_clean):
    """A light is shared by every object it lights: a bad value in it refuses the whole
    update, naming the light and the value, and nothing changes (test_bad_input.py too)."""
    bpy = bpy_clean
    odd = three_objects(bpy)
    ball = bpy.data.objects["Ball"]
    before = snapshot(ball), snapshot(odd)
    bpy.data.lights["Spot"].classic_shading["linear_attenuation"] = -1.0
    with pytest.raises(RuntimeError, match="Spot: linear_attenuation = -1.0"):
        bpy.ops.classic_shading.update_materials()
    assert (snapshot(ball), snapshot(odd)) == before
    assert not shading_modifier.ours(ball)
