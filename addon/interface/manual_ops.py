"""The *Documentation* button: the manual shipped in the extension, opened offline.

The HTML is written from the shipped Markdown (``manual.build``) into the extension's own
user folder (``bpy.utils.extension_path_user``: the installed copy may be read-only) at each
press, then opened by Blender's ``wm.url_open`` as a ``file://`` address.
"""

import os
import pathlib
import tempfile

import bpy

from ... import __package__ as PACKAGE  # bl_ext.<repo>.classic_shading when installed
from ..scene import manifest
from . import manual


def manual_folder():
    """Where the HTML goes: the extension's user folder, or (run from a checkout, which is no
    extension) a folder in the temporary directory."""
    name = f"manual-{manifest.version()}"
    try:
        return bpy.utils.extension_path_user(PACKAGE, path=name, create=True)
    except (ValueError, KeyError):
        path = os.path.join(tempfile.gettempdir(), f"classic_shading-{name}")
        os.makedirs(path, exist_ok=True)
        return path


def start_url():
    """Write the manual's HTML; the ``file://`` address of its start page."""
    return pathlib.Path(manual.build(manual_folder())).resolve().as_uri()


class CLASSIC_SHADING_OT_open_manual(bpy.types.Operator):
    """Open the Classic Shading manual (shipped with the extension) in the web browser"""

    bl_idname = "classic_shading.open_manual"
    bl_label = "Documentation"
    bl_options = {"INTERNAL"}

    def execute(self, context):
        if not os.path.isfile(os.path.join(manual.DOCS, manual.START)):
            self.report({"ERROR"}, f"Classic Shading: the manual is missing ({manual.DOCS})")
            return {"CANCELLED"}
        try:
            url = start_url()
        except OSError as exc:
            self.report({"ERROR"}, f"Classic Shading: cannot write the manual: {exc}")
            return {"CANCELLED"}
        bpy.ops.wm.url_open(url=url)
        self.report({"INFO"}, f"Classic Shading: opened {url}")
        return {"FINISHED"}


def draw_button(layout):
    layout.operator(CLASSIC_SHADING_OT_open_manual.bl_idname, text="Documentation",
                    icon="HELP")


classes = (CLASSIC_SHADING_OT_open_manual,)
