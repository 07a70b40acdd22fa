"""Texture sampling as OpenGL 2.1 does it without mipmaps (sections 3.8.7, 3.8.8), in numpy.

The reference renderer's sampler. ``texels`` is (height, width, 4), row 0 at the bottom
(t = 0), column 0 at the left (s = 0); texel (i, j) has its centre at ((i + 1/2) / w,
(j + 1/2) / h). NEAREST takes the texel containing (u, v) = (s w, t h); LINEAR the weighted
mean of the four texels around (u - 1/2, v - 1/2). REPEAT wraps the integer indices modulo
the size; CLAMP_TO_EDGE clamps the coordinate to the edge texels' centres, so that the filter
never reads past them.
"""

from __future__ import annotations

import numpy as np


def _indices(i, size, wrap):
    return np.mod(i, size) if wrap == "REPEAT" else np.clip(i, 0, size - 1)


def sample(texels, uv, filter: str = "LINEAR", wrap: str = "REPEAT"):
    """The RGBA texture value (P, 4) at texture coordinates ``uv`` (P, 2), float64."""
    texels = np.asarray(texels, dtype=np.float64)
    h, w = texels.shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    u, v = uv[:, 0] * w, uv[:, 1] * h
    if wrap == "CLAMP_TO_EDGE":
        u, v = np.clip(u, 0.5, w - 0.5), np.clip(v, 0.5, h - 0.5)
    elif wrap != "REPEAT":
        raise ValueError(f"unknown wrap mode {wrap!r}")
    if filter == "NEAREST":
        i = _indices(np.floor(u).astype(np.int64), w, wrap)
        j = _indices(np.floor(v).astype(np.int64), h, wrap)
        return texels[j, i]
    if filter != "LINEAR":
        raise ValueError(f"unknown filter {filter!r}")
    x, y = u - 0.5, v - 0.5
    i0, j0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    a, b = (x - i0)[:, None], (y - j0)[:, None]
    i1, j1 = _indices(i0 + 1, w, wrap), _indices(j0 + 1, h, wrap)
    i0, j0 = _indices(i0, w, wrap), _indices(j0, h, wrap)
    return ((1 - a) * (1 - b) * texels[j0, i0] + a * (1 - b) * texels[j0, i1]
            + (1 - a) * b * texels[j1, i0] + a * b * texels[j1, i1])


def texel_of(texture, uv):
    """(C_t, A_t) of ``texture`` (a state ``Texture`` with its texels) at ``uv``: what the
    texture environment takes; an RGB texture's alpha is 1."""
    if texture.texels is None:
        raise ValueError(f"texture {texture.image!r} has no texels (read them with the image)")
    tau = sample(texture.texels, uv, texture.filter, texture.wrap)
    alpha = np.ones(len(tau)) if texture.format == "RGB" else tau[:, 3]
    return tau[:, :3], alpha


def near_texel_boundary(texture, uv, margin: float = 0.05):
    """Points whose (u, v) lie within ``margin`` texels of a texel boundary (NEAREST) or a
    texel centre line (LINEAR's kinks): where a sub-pixel shift changes the texel taken, so
    that a renderer's sample point there is no measure of its arithmetic."""
    h, w = np.asarray(texture.texels).shape[:2]
    uv = np.asarray(uv, dtype=np.float64)
    u, v = uv[:, 0] * w, uv[:, 1] * h
    if texture.filter == "LINEAR":
        u, v = u - 0.5, v - 0.5
    du, dv = np.abs(u - np.round(u)), np.abs(v - np.round(v))
    return (du < margin) | (dv < margin)
