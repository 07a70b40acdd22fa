"""Enable, disable and re-enable the installed extension 50 times in one process, reload
scripts, and check that every class, property, handler and timer goes with it and that
nothing is printed to stderr."""

import json
import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent('''
    import json, os, sys
    os.environ["BLENDER_USER_RESOURCES"] = sys.argv[2]
    import bpy
    import addon_utils

    KEY = "bl_ext.user_default.classic_shading"
    HANDLERS = ("depsgraph_update_post", "load_post", "frame_change_post", "render_pre")

    def state():
        ours = lambda fn: getattr(fn, "__module__", "").startswith(KEY)
        live = sys.modules.get(KEY + ".addon.refresh.live")
        return {
            "enabled": KEY in bpy.context.preferences.addons,
            "handlers": sum(ours(fn) for h in HANDLERS for fn in getattr(bpy.app.handlers, h)),
            "props": [t for t in ("Scene", "Light", "Material")
                      if hasattr(getattr(bpy.types, t), "classic_shading")],
            "panels": [c for c in ("CLASSIC_SHADING_PT_sidebar", "CLASSIC_SHADING_PT_light")
                       if hasattr(bpy.types, c)],
            "operators": sorted(dir(bpy.ops.classic_shading)),
            "timer": bool(live and bpy.app.timers.is_registered(live._on_timer)),
            "menus": sum(getattr(f, "__module__", "").startswith(KEY)
                         for menu in ("TOPBAR_MT_file_export", "NODE_MT_shader_node_add_all")
                         for f in getattr(bpy.types, menu)._dyn_ui_initialize()),
        }

    facts = {"install": sorted(bpy.ops.extensions.package_install_files(
        filepath=sys.argv[1], repo="user_default", enable_on_install=True))}
    facts["first"] = state()
    cycles = []
    for i in range(50):
        addon_utils.disable(KEY, default_set=True)
        off = state()
        addon_utils.enable(KEY, default_set=True)
        on = state()
        cycles.append((off, on))
    facts["off_states"] = [json.dumps(c[0], sort_keys=True) for c in cycles]
    facts["on_states"] = [json.dumps(c[1], sort_keys=True) for c in cycles]
    bpy.ops.script.reload()
    facts["after_reload"] = state()
    facts["update"] = sorted(bpy.ops.classic_shading.update_materials(scope="ALL"))
    addon_utils.disable(KEY, default_set=True)
    facts["last"] = state()
    print("FACTS=" + json.dumps(facts))
    sys.stdout.flush()
    os._exit(0)  # bpy 4.2 crashes in its own teardown once add-ons ran (classic_loader.exit_now)
''')


@pytest.mark.slow
def test_fifty_enable_disable_cycles_and_a_reload(package, tmp_path):
    script = tmp_path / "cycle.py"
    script.write_text(SCRIPT)
    proc = subprocess.run([sys.executable, str(script), str(package), str(tmp_path / "user")],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    out = proc.stdout + "\n--- stderr\n" + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    facts = json.loads(next(ln for ln in proc.stdout.splitlines()
                            if ln.startswith("FACTS="))[6:])
    first, last = facts["first"], facts["last"]
    assert first["enabled"] and first["handlers"] == 4 and len(first["props"]) == 3
    assert first["menus"] == 3 and first["panels"]  # File > Export (2), shader editor > Add
    off = {"enabled": False, "handlers": 0, "props": [], "panels": [], "operators": [],
           "timer": False, "menus": 0}
    assert last == off, last
    assert set(facts["off_states"]) == {json.dumps(off, sort_keys=True)}
    assert set(facts["on_states"]) == {json.dumps(first, sort_keys=True)}
    assert facts["after_reload"] == first
    assert facts["update"] == ["FINISHED"]
    stderr = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert stderr == [], "\n".join(stderr[-40:])
