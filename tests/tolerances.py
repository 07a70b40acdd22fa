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
# interpolated there is linear in the pixel up to perspective's second order, so two sample
# points differ by |dc/dx| |dx| + |dc/dy| |dy|, the slopes read off an image by central
# differences (exact for a linear field); x2 for the perspective curvature and the float32
# storage of the colour attribute.
SLOPE_HEADROOM = 2.0


def sample_offset_allowance(image, offset):
    """Per pixel and channel: what moving the sample point by ``offset`` (px) can change in
    ``image``'s colour, plus the float32 floor."""
    ox, oy = offset
    c = np.asarray(image[..., :3], np.float64)
    gy, gx = np.abs(np.gradient(c, axis=0)), np.abs(np.gradient(c, axis=1))
    return SLOPE_HEADROOM * (abs(ox) * gx + abs(oy) * gy) + FLOAT32_FLOOR
