"""8-bit PNG files as the texel codes OpenGL receives: written and read exactly, no imaging
library, no colour management (a texture's codes / 255 are what GL samples).

Arrays here are (height, width, 4) uint8 with row 0 at the BOTTOM (UV v = 0, Blender's and
glTexImage2D's order); PNG stores rows top-down, so both directions flip. Pure Python, numpy
and zlib: no bpy.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"
MAX_SIDE = 16384  # GL_MAX_TEXTURE_SIZE of current hardware; a texture past it is refused
MAX_PIXELS = 8192 * 8192  # 256 MiB of RGBA codes: the most a texture may unpack to
_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # colour type -> samples per pixel (8 bits each)


class PNGError(ValueError):
    """A file that is not an 8-bit PNG this reader takes; the message says why."""


def _chunk(tag, body):
    return struct.pack(">I", len(body)) + tag + body + \
        struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)


def encode(codes) -> bytes:
    """The PNG (8-bit RGBA, colour type 6) of ``codes``: (h, w, 4) uint8, row 0 at the
    bottom."""
    a = np.asarray(codes)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 4 or 0 in a.shape[:2]:
        raise PNGError(f"texels of shape {a.shape} and type {a.dtype} are not (h, w, 4) uint8")
    h, w = a.shape[:2]
    top_down = a[::-1]
    raw = b"".join(b"\x00" + top_down[y].tobytes() for y in range(h))
    return (SIGNATURE + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
            + _chunk(b"IDAT", zlib.compress(raw, 6)) + _chunk(b"IEND", b""))


def _unfilter(data, h, w, bpp):
    """The PNG rows (top first) with their filters (0 None, 1 Sub, 2 Up, 3 Average,
    4 Paeth) undone: (h, w * bpp) uint8."""
    stride = w * bpp
    if len(data) != h * (stride + 1):
        raise PNGError(f"the image data holds {len(data)} bytes, not {h * (stride + 1)} "
                       f"for {w}x{h}")
    out = np.zeros((h, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.uint8)
    for y in range(h):
        kind = data[y * (stride + 1)]
        line = np.frombuffer(data, np.uint8, stride, y * (stride + 1) + 1)
        if kind == 0:
            cur = line.copy()
        elif kind == 1:  # each byte plus the decoded one bpp to its left: a running sum
            cur = (np.cumsum(line.reshape(w, bpp), axis=0, dtype=np.int64) % 256) \
                .astype(np.uint8).reshape(-1)
        elif kind == 2:
            cur = line + prev  # uint8 arithmetic wraps modulo 256, as PNG wants
        elif kind in (3, 4):  # the left neighbour enters non-linearly: byte by byte
            raw, up, cur_b = line.tobytes(), prev.tobytes(), bytearray(stride)
            for x in range(stride):
                a = cur_b[x - bpp] if x >= bpp else 0
                b = up[x]
                if kind == 3:
                    pred = (a + b) >> 1
                else:
                    c = up[x - bpp] if x >= bpp else 0
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur_b[x] = (raw[x] + pred) & 0xFF
            cur = np.frombuffer(bytes(cur_b), np.uint8)
        else:
            raise PNGError(f"row {y} has filter type {kind} (PNG knows 0..4)")
        out[y] = cur
        prev = out[y]
    return out


def decode(data: bytes):
    """(h, w, 4) uint8 codes, row 0 at the bottom, of an 8-bit greyscale, grey-alpha, RGB or
    RGBA PNG (non-interlaced); anything else raises PNGError saying what it is."""
    if not data.startswith(SIGNATURE):
        raise PNGError("is not a PNG file (no PNG signature)")
    pos, header, idat = len(SIGNATURE), None, []
    while True:
        if pos + 8 > len(data):
            raise PNGError("ends before its IEND chunk (truncated)")
        length, tag = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        crc = data[pos + 8 + length:pos + 12 + length]
        if len(body) != length or len(crc) != 4:
            raise PNGError("is truncated inside a chunk")
        if struct.unpack(">I", crc)[0] != zlib.crc32(tag + body) & 0xFFFFFFFF:
            raise PNGError(f"has a {tag!r} chunk with a bad checksum")
        pos += 12 + length
        if tag == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif tag == b"IDAT":
            idat.append(body)
        elif tag == b"IEND":
            break
    if header is None:
        raise PNGError("has no IHDR chunk")
    w, h, depth, color_type, _, _, interlace = header
    if depth != 8 or color_type not in _CHANNELS:
        raise PNGError(f"has bit depth {depth} and colour type {color_type}: only 8-bit grey, "
                       "grey-alpha, RGB or RGBA PNGs are textures here")
    if interlace:
        raise PNGError("is interlaced (Adam7): save it non-interlaced")
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise PNGError(f"is {w}x{h} pixels: a texture has 1..{MAX_SIDE} per side")
    n = _CHANNELS[color_type]
    if w * h > MAX_PIXELS:
        raise PNGError(f"is {w}x{h} pixels: a texture here has at most {MAX_PIXELS} pixels")
    expected = h * (w * n + 1)
    try:  # never more than the header promises: a small file cannot unpack to gigabytes
        z = zlib.decompressobj()
        raw = z.decompress(b"".join(idat), expected + 1)
    except zlib.error as exc:
        raise PNGError(f"has corrupt image data ({exc})") from None
    if len(raw) > expected:
        raise PNGError(f"holds more image data than its {w}x{h} header says")
    px = _unfilter(raw, h, w, n).reshape(h, w, n)
    out = np.full((h, w, 4), 255, dtype=np.uint8)
    if n in (1, 2):
        out[..., :3] = px[..., :1]
        if n == 2:
            out[..., 3] = px[..., 1]
    else:
        out[..., :n] = px
    return np.ascontiguousarray(out[::-1])


def codes_of(texels):
    """The 8-bit codes of ``texels`` ((h, w, 4) floats, codes / 255 for a byte image):
    round(255 x), clipped to 0..255; exact for a byte image's own values. Non-finite texels
    are refused (PNGError counting them), never written as some code."""
    t = np.asarray(texels, dtype=np.float64)
    bad = int((~np.isfinite(t)).sum())
    if bad:
        raise PNGError(f"has {bad} texel value(s) that are NaN or infinite")
    return np.round(np.clip(t, 0.0, 1.0) * 255.0).astype(np.uint8)
