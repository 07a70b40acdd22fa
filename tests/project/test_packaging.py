"""The extension as users get it: the zip that Blender's own extension CLI builds.

It must build and validate, hold only what ships (and all of it), and install into a fresh
``bpy`` (its own user folder, in a subprocess), enable, work there, then disable cleanly.
bpy is not imported in this process: the build tool runs standalone and the install needs a
Blender that has never seen the checkout.
"""

import os
import pathlib
import subprocess
import sys
import tomllib
import zipfile

import pytest

from packages import blender_ext_tool, installed_facts, run_captured

pytestmark = pytest.mark.bpy

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXT_ID = "classic_shading"

# Files and folders that ship; anything else in the zip is a leak.
SHIPPED_FILES = {"__init__.py", "blender_manifest.toml"}
SHIPPED_PREFIXES = ("addon/", "node_groups/", "presets/", "docs/", "LICENSE")
REQUIRED = ("blender_manifest.toml", "__init__.py", "addon/__init__.py",
            "addon/lighting/equation.py", "node_groups/node_backend.py")
FORBIDDEN_TOP = {"tests", "scripts", "out", "dist", "dev", "README.md", "Makefile", "locks",
                 "requirements.in",
                 "requirements.txt"}


def _manifest():
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        return tomllib.load(f)


def _names(zip_path):
    with zipfile.ZipFile(zip_path) as z:
        return [n for n in z.namelist() if not n.endswith("/")]


def test_zip_validates(package):
    manifest = _manifest()
    assert package.name == f"{manifest['id']}-{manifest['version']}.zip"
    proc, output = run_captured([sys.executable, blender_ext_tool(), "validate", str(package)])
    assert proc.returncode == 0, output
    assert "Success" in proc.stdout, output


def test_zip_manifest_is_the_checkouts(package):
    with zipfile.ZipFile(package) as z:
        shipped = tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))
    assert shipped == _manifest()
    assert shipped["id"] == EXT_ID


def test_zip_holds_only_what_ships(package):
    names = _names(package)
    missing = [n for n in REQUIRED if n not in names]
    assert not missing, f"missing from the zip: {missing}"

    leaked = []
    for name in names:
        parts = name.split("/")
        if (parts[0] in FORBIDDEN_TOP or parts[0].startswith("requirements")
                or any(p.startswith(".") or p == "__pycache__" for p in parts)
                or name.endswith((".pyc", ".zip", ".blend", ".blend1"))):
            leaked.append(name)
        elif name not in SHIPPED_FILES and not name.startswith(SHIPPED_PREFIXES):
            leaked.append(name)
    assert not leaked, f"not meant to ship: {leaked}"


def test_zip_holds_all_shipped_code(package):
    """Every source file of addon/ and node_groups/ in the checkout is in the zip."""
    names = set(_names(package))
    expected = set()
    for folder in ("addon", "node_groups"):
        for dirpath, dirnames, filenames in os.walk(os.path.join(ROOT, folder)):
            dirnames[:] = [d for d in dirnames if d != "__pycache__" and not d.startswith(".")]
            for filename in filenames:
                if not filename.startswith(".") and not filename.endswith(".pyc"):
                    expected.add(os.path.relpath(os.path.join(dirpath, filename), ROOT)
                                 .replace(os.sep, "/"))
    assert expected, "no source files found under addon/ and node_groups/"
    assert sorted(expected - names) == [], "source files left out of the zip"


def test_zip_holds_the_manual(package):
    """The manual ships: every page and picture under docs/ that git keeps is in the zip
    (the Documentation button opens it offline: tests/blender/test_ui.py, and installed below)."""
    names = set(_names(package))
    tracked = subprocess.run(["git", "ls-files", "docs"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.split()
    assert "docs/index.md" in tracked and any(n.startswith("docs/img/") for n in tracked)
    assert sorted(set(tracked) - names) == [], "manual pages left out of the zip"
    print(f"\nthe zip's manual: {len(tracked)} files: " + ", ".join(sorted(tracked)))


# Runs in a fresh interpreter: BLENDER_USER_RESOURCES must be set before bpy is imported.
INSTALL_SCRIPT = r'''
import json
import os
import sys

zip_path, resources = sys.argv[1], sys.argv[2]
os.environ["BLENDER_USER_RESOURCES"] = resources

import bpy  # first: it puts addon_utils on the path
import addon_utils  # noqa: E402

EXT_ID = "classic_shading"
facts = {"user_resources": bpy.utils.resource_path("USER")}


def ours(module_name):
    return module_name == key or module_name.startswith(key + ".")


def state():
    handlers = [fn.__module__ for name in ("depsgraph_update_post", "load_post",
                                           "frame_change_post", "render_pre")
                for fn in getattr(bpy.app.handlers, name)]
    return {
        "enabled": key in bpy.context.preferences.addons,
        "operators": sorted(dir(bpy.ops.classic_shading)) + sorted(
            f"{group}.{name}" for group in ("export_scene", "import_scene")
            for name in dir(getattr(bpy.ops, group)) if name == "classic_gl_lighting"),
        "owners": [t for t in ("Scene", "Light", "Material")
                   if hasattr(getattr(bpy.types, t), "classic_shading")],
        "handlers": sorted(m for m in handlers if ours(m)),
        "menus": sorted(n for n in dir(bpy.types) if n.startswith("NODE_MT_classic_shading")),
        "add_menu_entries": sorted(f.__module__ for f in getattr(
            bpy.types.NODE_MT_shader_node_add_all.draw, "_draw_funcs", []) if ours(f.__module__)),
    }


key = "bl_ext.user_default." + EXT_ID
facts["before"] = state()
facts["install"] = sorted(bpy.ops.extensions.package_install_files(
    filepath=zip_path, repo="user_default", enable_on_install=True))
facts["addon_keys"] = [k for k in bpy.context.preferences.addons.keys() if k.endswith(EXT_ID)]
facts["enabled"] = state()
module = sys.modules.get(key)
facts["module_file"] = getattr(module, "__file__", None)
# Modules of the extension that came from anywhere but the installed copy.
install_dir = os.path.dirname(facts["module_file"] or "") + os.sep
facts["foreign_modules"] = sorted(
    name for name, m in list(sys.modules.items())
    if (ours(name) or name == EXT_ID or name.startswith(EXT_ID + "."))
    and getattr(m, "__file__", None) and not m.__file__.startswith(install_dir))

# The installed code works: node groups (node_groups/) and materials (addon/).
if facts["enabled"]["enabled"]:
    # The preferences are found (``from .. import __package__``): a material made classic
    # starts in the mode they name, not in the checkout's default (PIXEL).
    prefs_module = sys.modules[key + ".addon.scene.settings"]
    facts["preferences_root"] = prefs_module.ROOT
    facts["preferences_found"] = prefs_module.get() is not prefs_module._Defaults
    bpy.context.preferences.addons[key].preferences.default_mode = "GOURAUD"
    facts["add_node_groups"] = sorted(bpy.ops.classic_shading.add_node_groups())
    facts["node_groups"] = len(bpy.data.node_groups)
    facts["update_materials"] = sorted(bpy.ops.classic_shading.update_materials(scope="ALL"))
    facts["classic_materials"] = sorted(m.name for m in bpy.data.materials
                                        if m.classic_shading.use)
    facts["classic_modes"] = sorted({m.classic_shading.mode for m in bpy.data.materials
                                     if m.classic_shading.use})
    import webbrowser  # the Documentation button, without a browser: the address it opens
    opened = []
    webbrowser.open = lambda url, *args, **kwargs: opened.append(url) or True
    facts["open_manual"] = sorted(bpy.ops.classic_shading.open_manual())
    facts["manual_urls"] = opened
    facts["manual_user_folder"] = bpy.utils.extension_path_user(key, path="")
    addon_utils.disable(key, default_set=True)
facts["disabled"] = state()
print("FACTS=" + json.dumps(facts))
'''


def test_installs_enables_and_disables(package, tmp_path):
    resources = tmp_path / "blender_user"
    facts, output = installed_facts(INSTALL_SCRIPT, package, tmp_path, resources)
    key = "bl_ext.user_default." + EXT_ID
    idle = {"enabled": False, "operators": [], "owners": [], "handlers": [], "menus": [],
            "add_menu_entries": []}

    assert os.path.realpath(facts["user_resources"]) == os.path.realpath(resources), output
    assert facts["before"] == idle, output
    assert facts["install"] == ["FINISHED"], output
    assert facts["addon_keys"] == [key], output
    enabled = facts["enabled"]
    assert enabled["enabled"], output
    assert enabled["operators"] == [
        "add_headlight", "add_node_group", "add_node_groups", "apply_light_preset",
        "apply_material_preset",
        "bake_gouraud", "convert_lights", "convert_materials", "convert_scene",
        "gouraud_error", "light_preset_add", "material_preset_add", "open_manual", "report",
        "update_materials",
        "export_scene.classic_gl_lighting", "import_scene.classic_gl_lighting"], output
    assert enabled["owners"] == ["Scene", "Light", "Material"], output
    assert enabled["handlers"], output
    assert enabled["menus"] == ["NODE_MT_classic_shading_add"], output
    assert enabled["add_menu_entries"] == [key + ".addon.interface.node_menu"], output
    # Loaded from the installed copy under the temporary user folder, not from the checkout.
    installed = os.path.join(os.path.realpath(resources), "extensions", "user_default", EXT_ID)
    assert os.path.realpath(facts["module_file"]) == os.path.join(installed, "__init__.py"), output
    assert facts["foreign_modules"] == [], output

    assert facts["add_node_groups"] == ["FINISHED"], output
    assert facts["node_groups"] > 0, output
    assert facts["update_materials"] == ["FINISHED"], output
    assert facts["classic_materials"], output
    assert facts["preferences_root"] == key and facts["preferences_found"], output
    assert facts["classic_modes"] == ["GOURAUD"], output  # the preferences' default_mode

    # The Documentation button opens the manual written from the installed docs/ into the
    # extension's user folder: a file:// address of a page that exists there.
    assert facts["open_manual"] == ["FINISHED"], output
    (url,) = facts["manual_urls"]
    with open(os.path.join(ROOT, "blender_manifest.toml"), "rb") as f:
        version = tomllib.load(f)["version"]
    folder = os.path.join(os.path.realpath(facts["manual_user_folder"]), f"manual-{version}")
    assert url == pathlib.Path(folder, "index.html").as_uri(), (url, output)
    assert os.path.isfile(os.path.join(folder, "index.html")), output
    assert os.path.isfile(os.path.join(folder, "img", "demo.png")), output
    print(f"\nthe Documentation button opens {url}")

    assert facts["disabled"] == idle, output
