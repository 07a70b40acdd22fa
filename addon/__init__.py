"""The extension's Python, in rooms, each importing only the rooms below it (bottom to top):
``lighting/`` the pure core (numpy only, never bpy: the state, the equation, its backends,
the reference renderer, the conversions, the preset tables); then Blender's side:
``node_groups/`` (beside this folder: the node backends and the named groups),
``scene/`` (reading Blender), ``trees/`` (shader trees), ``modifier/`` (Geometry Nodes),
``refresh/`` (update, bake, live), ``files/`` (GL and glTF files) and ``interface/``
(properties, operators, panels, menus). tests/project/test_scripts.py holds the order.

Imported lazily, so that ``addon.lighting`` can be used without Blender. Registration is
Blender's own bl_operators style: each module lists its bpy classes in ``classes`` (registered
here, in order), and has register()/unregister() only for other work (properties on IDs,
menus, handlers, the preset path).
"""

import importlib

MODULES = ("interface.preferences", "interface.properties", "interface.operators",
           "refresh.notify", "interface.io_operators", "interface.manual_ops", "interface.ui",
           "interface.presets", "interface.convert", "interface.gouraud_error_op",
           "interface.gouraud_error_ui", "interface.node_menu", "refresh.live")


def _modules():
    return [importlib.import_module(f"{__name__}.{name}") for name in MODULES]


def register():
    import bpy

    for module in _modules():
        for cls in getattr(module, "classes", ()):
            bpy.utils.register_class(cls)
        if hasattr(module, "register"):
            module.register()


def unregister():
    import bpy

    for module in reversed(_modules()):
        if hasattr(module, "unregister"):
            module.unregister()
        for cls in reversed(getattr(module, "classes", ())):
            bpy.utils.unregister_class(cls)
