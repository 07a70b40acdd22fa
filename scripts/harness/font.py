"""A 3 x 5 pixel font for numbers in pictures (digits, '.', '-', 'e', '+', '<', '=', ' '),
so that figures can be written beside a panel with numpy alone."""

import numpy as np

GLYPHS = {
    "0": ("111", "101", "101", "101", "111"), "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"), "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"), "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"), "7": ("111", "001", "010", "010", "010"),
    "8": ("111", "101", "111", "101", "111"), "9": ("111", "101", "111", "001", "111"),
    ".": ("000", "000", "000", "000", "010"), "-": ("000", "000", "111", "000", "000"),
    "+": ("000", "010", "111", "010", "000"), "e": ("000", "111", "111", "100", "111"),
    "<": ("001", "010", "100", "010", "001"), "=": ("000", "111", "000", "111", "000"),
    " ": ("000", "000", "000", "000", "000"),
}


def text_size(text, scale=2):
    """(width, height) in pixels of ``text`` drawn at ``scale``."""
    return (4 * len(text) - 1) * scale, 5 * scale


def draw(img, x, y, text, color, scale=2):
    """Draw ``text`` into ``img`` (H, W, 3) with its top left at (x, y), clipped to it."""
    h, w = img.shape[:2]
    for i, ch in enumerate(text):
        rows = GLYPHS.get(ch)
        if rows is None:
            raise ValueError(f"the picture font has no glyph for {ch!r}")
        mask = np.array([[c == "1" for c in r] for r in rows]).repeat(scale, 0).repeat(scale, 1)
        x0 = x + 4 * scale * i
        ys, xs = np.nonzero(mask)
        ys, xs = ys + y, xs + x0
        keep = (ys >= 0) & (ys < h) & (xs >= 0) & (xs < w)
        img[ys[keep], xs[keep]] = color
    return img
