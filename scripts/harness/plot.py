"""Lines drawn into numpy images (H, W, 3): the one line plotter of the course pictures and
the report's plot, so that pictures need no imaging library."""

import numpy as np


def line(img, x0, y0, x1, y1, color, thick=1, dash=0):
    """Draw a line from (x0, y0) to (x1, y1) (pixels, x right, y down) into ``img``, ``thick``
    pixels wide, clipped to it; ``dash`` > 0: dashes and gaps of that many pixels."""
    h, w = img.shape[:2]
    n = int(max(abs(x1 - x0), abs(y1 - y0)) * 2) + 2
    t = np.linspace(0.0, 1.0, n)
    if dash:
        t = t[np.floor(t * np.hypot(x1 - x0, y1 - y0) / dash) % 2 == 0]
    xs = np.round(x0 + (x1 - x0) * t).astype(int)
    ys = np.round(y0 + (y1 - y0) * t).astype(int)
    r = thick // 2
    for dy in range(-r, thick - r):
        for dx in range(-r, thick - r):
            x, y = xs + dx, ys + dy
            ok = (x >= 0) & (x < w) & (y >= 0) & (y < h)
            img[y[ok], x[ok]] = color
