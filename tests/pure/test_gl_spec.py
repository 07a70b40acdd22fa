"""tests/gl_spec.py's version-2 transcription against values worked by hand from the
OpenGL 2.1 specification's formulas (the replay tests then hold it against Mesa)."""

import math

import pytest

import gl_spec

A, B = [0.2, 0.4, 0.6, 1.0], [1.0, 0.0, 0.5, 0.0]
ROW = [[A, B]]  # a 2 x 1 texture: texel centres at s = 0.25 and 0.75


@pytest.mark.parametrize("s, filt, wrap, want", [
    (0.25, "LINEAR", "REPEAT", A),  # a texel centre is that texel alone
    (0.75, "LINEAR", "CLAMP_TO_EDGE", B),
    (0.5, "LINEAR", "REPEAT", [(a + b) / 2 for a, b in zip(A, B)]),
    (0.0, "LINEAR", "REPEAT", [(a + b) / 2 for a, b in zip(A, B)]),  # wraps to the last texel
    (0.0, "LINEAR", "CLAMP_TO_EDGE", A),  # s clamped to 1/(2w): the edge texel's centre
    (1.0, "LINEAR", "CLAMP_TO_EDGE", B),
    (0.375, "LINEAR", "REPEAT", [0.75 * a + 0.25 * b for a, b in zip(A, B)]),
    (0.49, "NEAREST", "REPEAT", A),
    (0.51, "NEAREST", "REPEAT", B),
    (1.0, "NEAREST", "REPEAT", A),  # frac(1) = 0
    (1.0, "NEAREST", "CLAMP_TO_EDGE", B),
    (-0.3, "NEAREST", "REPEAT", B),  # frac(-0.3) = 0.7
    (-0.3, "NEAREST", "CLAMP_TO_EDGE", A),
])
def test_sampling(s, filt, wrap, want):
    assert gl_spec.sample(ROW, s, 0.5, filt, wrap) == pytest.approx(want, abs=1e-12, rel=0)


def test_rows_run_from_the_bottom():
    column = [[A], [B]]  # row 0 is t = 0
    assert gl_spec.sample(column, 0.5, 0.1, "NEAREST", "REPEAT") == A
    assert gl_spec.sample(column, 0.5, 0.9, "NEAREST", "REPEAT") == B


CF, AF, CC = [0.4, 0.5, 0.7], 0.8, [1.0, 0.0, 0.5, 1.0]
TAU = [0.8, 0.5, 0.6, 0.25]


@pytest.mark.parametrize("mode, fmt, want_c, want_a", [
    ("REPLACE", "RGBA", [0.8, 0.5, 0.6], 0.25),
    ("REPLACE", "RGB", [0.8, 0.5, 0.6], 0.8),
    ("MODULATE", "RGBA", [0.32, 0.25, 0.42], 0.2),
    ("MODULATE", "RGB", [0.32, 0.25, 0.42], 0.8),
    ("DECAL", "RGBA", [0.4 * 0.75 + 0.8 * 0.25, 0.5, 0.7 * 0.75 + 0.6 * 0.25], 0.8),
    ("DECAL", "RGB", [0.8, 0.5, 0.6], 0.8),
    ("BLEND", "RGBA", [0.4 * 0.2 + 0.8, 0.25, 0.7 * 0.4 + 0.3], 0.2),
    ("BLEND", "RGB", [0.4 * 0.2 + 0.8, 0.25, 0.7 * 0.4 + 0.3], 0.8),
    ("ADD", "RGBA", [1.0, 1.0, 1.0], 0.2),  # 1.2, 1.0, 1.3 clamped
    ("ADD", "RGB", [1.0, 1.0, 1.0], 0.8),
])
def test_texture_environments(mode, fmt, want_c, want_a):
    c, a = gl_spec.texture_env(CF, AF, TAU, mode, fmt, CC)
    assert c == pytest.approx(want_c, abs=1e-12, rel=0)
    assert a == pytest.approx(want_a, abs=1e-12, rel=0)


@pytest.mark.parametrize("mode, want", [
    ("LINEAR", 0.75), ("EXP", math.exp(-1.0)), ("EXP2", math.exp(-1.0))])
def test_fog_factors(mode, want):
    assert gl_spec.fog_factor(mode, 0.5, 1.0, 5.0, 2.0) == pytest.approx(want, abs=1e-15, rel=0)


def test_fog_factor_is_clamped_and_distances():
    assert gl_spec.fog_factor("LINEAR", 0, 1.0, 5.0, 0.0) == 1.0
    assert gl_spec.fog_factor("LINEAR", 0, 1.0, 5.0, 9.0) == 0.0
    assert gl_spec.fog_distance([3.0, 0.0, -4.0], "EYE_PLANE_ABSOLUTE") == 4.0
    assert gl_spec.fog_distance([3.0, 0.0, -4.0], "EYE_RADIAL") == 5.0


def test_color_material_replaces_only_what_its_mode_names():
    mat = {"emission": [0, 0, 0, 1], "ambient": [0.2] * 4, "diffuse": [0.8] * 4,
           "specular": [0.1] * 4, "shininess": 8}
    c = [0.1, 0.2, 0.3, 0.4]
    both = gl_spec.color_material(mat, c, "AMBIENT_AND_DIFFUSE")
    assert both["ambient"] == c and both["diffuse"] == c and both["specular"] == [0.1] * 4
    spec = gl_spec.color_material(mat, c, "SPECULAR")
    assert spec["specular"] == c and spec["diffuse"] == [0.8] * 4 and mat["specular"] == [0.1] * 4
    assert gl_spec.lit_alpha(both) == 0.4


def test_fragment_order_texture_then_sum_then_fog():
    pri, sec = [0.6, 0.2, 0.0], [0.3, 0.3, 0.3]
    tex = {"env_mode": "MODULATE", "format": "RGBA", "env_color": [0, 0, 0, 0]}
    fogp = {"mode": "LINEAR", "density": 1, "start": 0.0, "end": 4.0,
            "color": [1.0, 1.0, 1.0, 1.0], "distance": "EYE_PLANE_ABSOLUTE"}
    got = gl_spec.fragment(pri, sec, 0.5, "SEPARATE_SPECULAR_COLOR", [0.5, 0.5, 0.5, 0.5],
                           tex, fogp, [0.0, 0.0, -1.0])
    # MODULATE 0.3, 0.1, 0 ; + 0.3 -> 0.6, 0.4, 0.3 ; f = 0.75 -> 0.7, 0.55, 0.475 ; a 0.25
    assert got == pytest.approx([0.7, 0.55, 0.475, 0.25], abs=1e-12, rel=0)
    single = gl_spec.fragment(pri, sec, 0.5, "SINGLE_COLOR", [0.5, 0.5, 0.5, 0.5], tex)
    assert single == pytest.approx([0.45, 0.25, 0.15, 0.25], abs=1e-12, rel=0)  # (pri+sec) * 0.5
