"""A minimal PNG writer (zlib + struct), so pictures need no imaging library."""

import os
import struct
import zlib

import numpy as np


def write_png(path, rgb):
    """Write (H, W, 3) or (H, W, 4) values in [0, 1] (clipped) as an 8-bit PNG, no colour
    management: the numbers are written as they are, like an OpenGL framebuffer."""
    a = np.asarray(rgb, dtype=np.float64)
    a = np.nan_to_num(a, nan=0.0, posinf=1.0, neginf=0.0)
    data = np.round(np.clip(a, 0.0, 1.0) * 255.0).astype(np.uint8)
    h, w, c = data.shape
    color_type = {3: 2, 4: 6}[c]
    raw = b"".join(b"\x00" + data[y].tobytes() for y in range(h))

    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + \
            struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)

    body = (b"\x89PNG\r\n\x1a\n"
            + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, color_type, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    partial = f"{path}.partial"  # written whole, then renamed: never half a picture
    try:
        with open(partial, "wb") as f:
            f.write(body)
        os.replace(partial, path)
    finally:
        if os.path.exists(partial):
            os.remove(partial)
