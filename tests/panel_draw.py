"""A panel's ``draw`` run against a stand-in layout that records what it shows, without a
window (tests/blender/test_ui.py, tests/renders/test_gouraud_error_blender.py)."""

import types


def draw(panel_cls, **context):
    log = []
    panel = Panel(panel_cls, Layout(log))
    ctx = types.SimpleNamespace(**context)
    if hasattr(panel_cls, "poll") and not panel_cls.poll(ctx):  # its own or a mixin's
        return None
    if hasattr(panel_cls, "draw_header"):  # its own or a mixin's (bpy.types.Panel has none)
        panel_cls.draw_header(panel, ctx)
    panel_cls.draw(panel, ctx)
    return log


class Layout:
    """Stands in for UILayout: records the properties and operators drawn."""

    def __init__(self, log):
        self.log = log
        self.use_property_split = False
        self.active = True

    def __getattr__(self, name):
        def method(*args, **kwargs):
            if name in ("prop", "prop_search"):
                owner, key = args[0], args[1]
                assert hasattr(owner, key), key  # a property that does not exist
                if name == "prop_search":  # the collection searched exists too
                    assert hasattr(args[2], args[3]), args[3]
                self.log.append(("prop", key))
            elif name == "operator":
                self.log.append(("operator", args[0]))
                return types.SimpleNamespace()
            elif name == "label":
                self.log.append(("label", kwargs.get("text", "")))
            return Layout(self.log)
        return method


class Panel:
    """Stands in for the panel Blender makes itself: the recording layout, and the class's
    settings and methods (its own or a mixin's) bound to it."""

    def __init__(self, panel_cls, layout):
        self.panel_cls, self.layout = panel_cls, layout

    def __getattr__(self, name):
        value = getattr(self.panel_cls, name)
        return value.__get__(self) if isinstance(value, types.FunctionType) else value
