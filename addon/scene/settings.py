"""The extension's preferences as the refresh reads them: the stored ones, or their defaults
when the extension runs from a checkout (the panel that edits them is
``interface/preferences.py``)."""

import bpy

from ... import __package__ as ROOT  # the extension's package: bl_ext.<repo>.classic_shading


class _Defaults:
    default_mode = "PIXEL"
    auto_refresh = True


def get():
    """The preferences, or their defaults when the extension runs from a checkout."""
    addon = bpy.context.preferences.addons.get(ROOT) if bpy.context.preferences else None
    return addon.preferences if addon is not None and addon.preferences else _Defaults
