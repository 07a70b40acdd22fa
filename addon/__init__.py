"""Everything that touches bpy: settings, operators, panels, the automatic refresh.

Imported lazily, so that ``addon.lighting`` (pure numpy) can be used without Blender.
"""

import importlib

MODULES = ("preferences", "properties", "operators", "io_operators", "ui", "presets", "convert",
           "gouraud_error_op", "gouraud_error_ui",
           "node_menu", "live")


def _modules():
    return [importlib.import_module(f"{__name__}.{name}") for name in MODULES]


def register():
    for module in _modules():
        module.register()


def unregister():
    for module in reversed(_modules()):
        module.unregister()
