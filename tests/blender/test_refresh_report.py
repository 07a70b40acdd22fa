"""The automatic refresh reports its errors where Blender users look: once on stderr, and
through the report operator in the status bar and the Info log when there is a window."""

import pytest

from classic_shading.addon.refresh import live, notify
from scenes import builders as scenes


def test_a_refresh_error_is_reported_once(bpy_clean, monkeypatch, capfd):
    shown = []
    monkeypatch.setattr(notify, "to_interface", lambda message, level="ERROR":
                        shown.append((message, level)) or True)
    scenes.three_lights_scene()
    bpy_clean.ops.classic_shading.update_materials()
    bpy_clean.data.lights["Spot"].classic_shading["linear_attenuation"] = -1.0
    capfd.readouterr()
    for _ in range(2):  # the same error twice: reported once
        live.refresh_now()
    err = capfd.readouterr().err
    expected = ("Classic Shading: not updated: Spot: linear_attenuation = -1.0 is negative "
                "(OpenGL requires >= 0)")
    assert shown == [(expected, "ERROR")]
    assert err.count(expected) == 1
    assert live.last_error == expected
    bpy_clean.data.lights["Spot"].classic_shading["linear_attenuation"] = 0.0
    live.refresh_now()
    assert live.last_error == "" and len(shown) == 1


def test_without_a_window_stderr_is_the_place(bpy_clean):
    # background mode (scripts, farms, this test): no window to show a report in
    assert notify.to_interface("Classic Shading: test") is False


def test_the_report_operator_reports(bpy_clean, capfd):
    assert bpy_clean.ops.classic_shading.report(message="Classic Shading: a warning",
                                                level="WARNING") == {"FINISHED"}
    assert "Classic Shading: a warning" in capfd.readouterr().out  # bpy prints reports
    with pytest.raises(RuntimeError, match="Classic Shading: an error"):
        bpy_clean.ops.classic_shading.report(message="Classic Shading: an error")
