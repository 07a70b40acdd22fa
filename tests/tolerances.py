"""Tolerances shared by the render comparisons, each derived (not tuned to a measurement).

Cycles samples each pixel at (+1/2048, -1/2048) px from its centre (1 sample, Box filter
0.01: ``measure.cycles_sample_offset``); Mesa and the reference at pixel centres.
"""

import numpy as np

U = 2.0 ** -24
# Two float32 evaluations of the equation and of the interpolation (the bake or Cycles'
# tree, and Mesa's or the colour attribute's): each within the 64 u floor of the stability
# suite (the roundings of a program of up to 28 steps on colours <= 1: scripts/stability.py
# FLOOR_ROUNDINGS), so 2 x 64 u = 7.6e-6 = 0.002/255.
FLOAT32_FLOOR = 2 * 64 * U
# Inside a triangle (the pixels compared have all 8 neighbours on their triangle) a colour
# interpolated there is, along a row or column, c(x) = (a + b x) / (1 + k x) (perspective-
# correct interpolation; k the relative change of the eye depth per pixel, |k| < 1 while
# the neighbours are in front of the eye). Two sample points differ by |c'| |dx| + |c'| |dy|
# (|dx|, |dy| = 1/2048 px), the slope read off an image by central differences g: for that
# form c'(t) = g (1 - k^2) / (1 + k t)^2, at most 1.001 |g| for |t| <= 1/2048. A clamp
# inside the triangle (the colour sum's) puts a kink between the neighbours, flat on one
# side: there g is at least half the slope beside it. x2 x 1.001: both.
SLOPE_HEADROOM = 2.0 * 1.001


def sample_offset_allowance(image, offset):
    """Per pixel and channel: what moving the sample point by ``offset`` (px) can change in
    ``image``'s colour, plus the float32 floor."""
    ox, oy = offset
    c = np.asarray(image[..., :3], np.float64)
    gy, gx = np.abs(np.gradient(c, axis=0)), np.abs(np.gradient(c, axis=1))
    return SLOPE_HEADROOM * (abs(ox) * gx + abs(oy) * gy) + FLOAT32_FLOOR


# --- the real-asset corpus (tests/opengl/test_corpus.py), at Cycles' own sample point -------------
# Cycles builds each camera ray in float32: its direction is off by a few roundings (taken
# as 4) of 2^-24, an angle of 4 U radians, which on the image is 4 U / (the pixel's angle)
# pixels; the colour there moves by that times its slope (``sample_offset_allowance``).
RAY_ROUNDINGS = 4
# Per-pixel mode: the tree's float32 arithmetic (normalising the interpolated normal, the
# equation's powers): a measured ceiling, 3.6e-6 on the sphere (tests/renders/test_cycles_pixel.py),
# 7.4e-6 on the corpus on 4.2.23 and 2.3e-5 on 5.3.1 (the glTF cube, six materials, colour
# material: its axis-aligned normals are exact in 5.x's 16 bits), with headroom.
PIXEL_FLOAT32 = 3e-5
# Flat on a dense mesh (the bunny: edges of 1e-3, 0.1 from the origin): a facet normal made
# from float32 positions is off by about 2^-24 |P| / |edge| ~ 6e-6 rad, and the highlight
# multiplies it (shininess x specular ~ 30): a measured ceiling, 3.6e-5 on 4.2.23 (5.3.1:
# 6.2e-7), with headroom.
FLAT_DENSE = 1e-4


def ray_precision_px(camera):
    """How far (px) Cycles' float32 ray may be from the float64 one: ``RAY_ROUNDINGS`` U
    radians over the angle of one pixel of ``camera`` (a ``state.Camera``)."""
    left, right, _bottom, _top = camera.frame
    pixel_angle = (right - left) / camera.resolution[0]  # at unit distance, at the centre
    return RAY_ROUNDINGS * U / pixel_angle


def corpus_allowance(mode, traced, camera, dense=False):
    """Per pixel and channel, what a corpus render may differ from the reference traced at
    Cycles' sample point: flat's colour is one per polygon (the two float32 floors);
    Gouraud's and per-pixel's move with the ray's precision times their slope, plus the
    floors (Gouraud) or the per-pixel tree's float32 ceiling."""
    c = np.asarray(traced, np.float64)[..., :3]
    if mode == "FLAT":
        return np.full(c.shape, FLAT_DENSE if dense else FLOAT32_FLOOR)
    px = ray_precision_px(camera)
    allow = sample_offset_allowance(c, (px, px))
    return allow if mode == "GOURAUD" else allow - FLOAT32_FLOOR + PIXEL_FLOAT32


# A texture lookup is as exact as its texel position: the filtered value moves by the
# texture's gradient (``corpus_check.Lookups.gradient``, texel differences per texel) times
# the position's error. In Cycles that is the ray's (``ray_precision_px``) times the texels a
# pixel spans, plus the float32 roundings of u x size (a few, taken as 4, of its 2^-23 size
# relative spacing): a 512-texel image 25 texels a pixel across moves 1e-3 texel, not 1e-5.
CYCLES_TEXEL_ROUNDINGS = 4


def corpus_texture_allowance(looked, camera):
    """Per pixel and channel (RGBA): what a texture lookup in Cycles may differ from the
    reference's at the same sample point (``looked``: ``corpus_check.Lookups``)."""
    position = ray_precision_px(camera) * looked.texels_per_px + \
        CYCLES_TEXEL_ROUNDINGS * looked.size * 2.0 ** -23
    return looked.gradient * position[..., None]


# --- the corpus against Mesa (tests/opengl/test_corpus.py), both at pixel centres -----------------
# llvmpipe rasterises with vertices snapped to 1/2^8 px (lp_rast.h: FIXED_ORDER 8), each
# coordinate rounded to the nearest, so a triangle edge moves by up to sqrt(2) / 2^9 px: a
# centre that near an edge may be the next triangle's (flat: another polygon's colour;
# Gouraud: the next triangle's plane a little past its edge). Plus the window position's
# float32 roundings (a few U of a few hundred px, under 1e-4 px).
MESA_SUBPIXEL_BITS = 8
MESA_SNAP_PX = 2.0 ** 0.5 * 2.0 ** -(MESA_SUBPIXEL_BITS + 1) + 1e-4
# Gouraud in Mesa: llvmpipe interpolates the vertex colours in float32 (perspective-correct
# planes), which the floors do not cover on a dense mesh: a measured ceiling, 1.27e-5 at one
# pixel of the bunny (16,855 compared; the next 5.5e-6; the other models <= 2.7e-6), the same
# on 4.2.23 and 5.3.1 (llvmpipe, LLVM 15.0.6), with headroom. Flat's colour is one vertex's:
# the floors (measured <= 8.7e-7).
MESA_GOURAUD_FLOAT32 = 2e-5


# llvmpipe filters an RGBA8 texture in 8-bit fixed point (gallivm/lp_bld_sample_aos.c): the
# texel position x 256 rounded to an integer whose low 8 bits are the bilinear weight (the
# position to 1/512 texel), each of the two lerps of 8-bit codes by it truncated (a code
# each, 2/255). Times the lit colour MODULATE multiplies it by (<= 1: clamped).
MESA_TEXEL_POSITION = 2.0 ** -9
MESA_TEXEL_CODES = 2.0 / 255.0


def corpus_mesa_texture_allowance(looked):
    """Per pixel and channel (RGBA): what Mesa's texture lookup may differ from gl_spec's."""
    return np.where(looked.textured[..., None],
                    looked.gradient * MESA_TEXEL_POSITION + MESA_TEXEL_CODES, 0.0)


def corpus_mesa_allowance(mode):
    """What Mesa replaying a corpus scene may differ from the reference (Mesa's rule where
    it departs) at the same pixel centres, off triangle edges: one float32 lighting each
    side (the floors), plus Mesa's float32 interpolation for Gouraud."""
    return FLOAT32_FLOOR + (MESA_GOURAUD_FLOAT32 if mode == "GOURAUD" else 0.0)


# --- Mesa's own latitude against the specification (tests/opengl/test_gl_replay_textures_fog.py and
# tests/opengl/test_gl_replay_cycles_textures_fog.py; wt-claims, issue 24) ---
# llvmpipe filters LINEAR with 8-bit weights (measured 1.1/255 from the specification's
# float weights): a weight off by at most 2^-8 on each axis moves the filtered texel by at
# most 2^-8 x the step between the texels it weighs on that axis, and what follows (the
# environment, the colour sum, fog) multiplies it by at most 1 (texels and clamped colours
# in [0, 1]).
FILTER_WEIGHT = 2.0 ** -8


def linear_filter_allowance(codes, wrap):
    """The most 8-bit filter weights can move a LINEAR sample of ``codes`` ((h, w, 4) uint8):
    2^-8 x (the largest step between neighbouring texels along s + along t), the worst
    channel; with REPEAT the steps across the wrap too."""
    t = np.asarray(codes, np.float64) / 255.0
    if wrap == "REPEAT":
        ds, dt = np.abs(t - np.roll(t, 1, axis=1)), np.abs(t - np.roll(t, 1, axis=0))
    else:
        ds, dt = np.abs(np.diff(t, axis=1)), np.abs(np.diff(t, axis=0))
    return float(FILTER_WEIGHT * (ds.max(axis=(0, 1)) + dt.max(axis=(0, 1))).max())


# --- the program form (tests/opengl/test_glsl_program_mesa.py, test_glsl_program_stability.py) ----
# The target for the program form (GLSL 1.20 and ES 3.00 shaders, float32) in Mesa
# against the float64 reference at the same pixel centres, off triangle edges: 1e-4 (relative
# above 1, for HDR colours). What is asserted is a measured ceiling: llvmpipe (LLVM 15, Mesa
# 22.3) is within 7.1e-6 of the reference on the replay's scenes (the Phong sphere per pixel)
# and 6.1e-6 on the stability suite's stiff cases (spot exponent 128 per pixel), both GLSL
# versions, every mode, on bpy 4.2.23 and 5.3.1; with headroom.
PROGRAM_TARGET = 1e-4
PROGRAM_FLOAT32 = 3e-5
# Against fixed-function Mesa (Gouraud and flat), both in 8 bits: the same colour a float32
# rounding apart may round to neighbouring codes, never further: 1 code (1/255).
PROGRAM_VS_FIXED_CODES = 1.0
# The page (tests/opengl/test_html_page.py) in headless Chromium (SwiftShader through ANGLE) against
# Blender's render of the same scene and mode, off triangle edges: the bound.
PAGE_VS_BLENDER = 2.0 / 255.0


# EEVEE writes half floats (11-bit mantissa: up to 2.4e-4 of rounding on values below 1,
# 4.9e-4 below 2). The tree reads the normals the modifier stores (float32), not EEVEE's own
# vertex normals, packed to 10 bits per component (steps of 1/511, about 2e-3 rad, which this
# sphere's highlight of shininess 40 turned into max 4.8e-3, RMSE 7.8e-4 before): for the
# lighting alone what is left is the half floats. Measured: max 4.9e-4, RMSE 1.6e-4 (4.2 and
# 5.3, software GL).
EEVEE_LIGHTING_TOL = 1e-3


EEVEE_LIGHTING_RMSE_TOL = 3e-4


# Scenes with textures, cut-outs and blending add EEVEE's own filtering and half-float
# blending (the cut-out and blend scene below: 1.05e-3, RMSE 1.9e-4): looser bounds.
EEVEE_TOL = 1e-2


EEVEE_RMSE_TOL = 1.5e-3


# At Cycles' sample point, per-pixel is float32 arithmetic on a stored float32 normal: the
# highlight (shininess 30, k_s I_s up to 0.56) magnifies a normal's few float32 roundings
# (1e-7) by about 2 n k_s I_s ~ 34: a few 1e-6; measured 2.6e-6 (4.2 and 5.3). Flat and
# Gouraud: two float32 evaluations (tests/tolerances.FLOAT32_FLOOR, 7.6e-6) and the highlight.
SAMPLE_TOL = 2e-5
