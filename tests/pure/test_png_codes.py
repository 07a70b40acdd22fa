"""addon/lighting/png_codes.py: 8-bit PNGs to texel codes and back, exactly, against an
encoder written here from the PNG specification (every row filter), and hostile files."""

import struct
import zlib

import numpy as np
import pytest

from classic_shading.addon.lighting import png_codes as pc


def _chunk(tag, body):
    return struct.pack(">I", len(body)) + tag + body + \
        struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)


def _png(w, h, color_type, raw, depth=8, interlace=0):
    return (pc.SIGNATURE + _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, color_type, 0,
                                                       0, interlace))
            + _chunk(b"IDAT", zlib.compress(raw)) + _chunk(b"IEND", b""))


def encode_filtered(codes, kinds):
    """PNG (RGBA) of ``codes`` (row 0 at the bottom) with row filter kinds[y % len]: the
    PNG specification's filters 0-4, applied to the raw bytes of the previous row."""
    h, w, n = codes.shape
    top = codes[::-1].astype(np.int64)
    rows, prev = [], np.zeros(w * n, np.int64)
    for y in range(h):
        line, k = top[y].reshape(-1), kinds[y % len(kinds)]
        left = np.concatenate([np.zeros(n, np.int64), line[:-n]])
        upleft = np.concatenate([np.zeros(n, np.int64), prev[:-n]])
        if k == 0:
            f = line
        elif k == 1:
            f = line - left
        elif k == 2:
            f = line - prev
        elif k == 3:
            f = line - (left + prev) // 2
        else:
            p = left + prev - upleft
            pa, pb, pcc = abs(p - left), abs(p - prev), abs(p - upleft)
            f = line - np.where((pa <= pb) & (pa <= pcc), left, np.where(pb <= pcc, prev,
                                                                         upleft))
        rows.append(bytes([k]) + (f % 256).astype(np.uint8).tobytes())
        prev = line
    return _png(w, h, 6, b"".join(rows))


CODES = np.random.default_rng(7).integers(0, 256, (9, 7, 4), dtype=np.uint8)


@pytest.mark.parametrize("kinds", [[0], [1], [2], [3], [4], [0, 1, 2, 3, 4]],
                         ids=["none", "sub", "up", "average", "paeth", "mixed"])
def test_every_row_filter_decodes_exactly(kinds):
    assert (pc.decode(encode_filtered(CODES, kinds)) == CODES).all()


def test_encode_decode_is_exact_and_rows_flip():
    assert (pc.decode(pc.encode(CODES)) == CODES).all()
    raw = zlib.decompress(pc.encode(CODES)[33 + 8:-12 - 4])  # IDAT body after IHDR
    assert raw[1:1 + 7 * 4] == CODES[-1].tobytes()  # the PNG's first row is the top one


@pytest.mark.parametrize("color_type, channels", [(0, 1), (4, 2), (2, 3)])
def test_grey_grey_alpha_and_rgb(color_type, channels):
    px = CODES[..., :channels]
    raw = b"".join(b"\x00" + px[::-1][y].tobytes() for y in range(px.shape[0]))
    got = pc.decode(_png(7, 9, color_type, raw))
    want = np.full_like(CODES, 255)
    want[..., :3] = px[..., :1] if channels < 3 else px
    if channels == 2:
        want[..., 3] = px[..., 1]
    assert (got == want).all()


@pytest.mark.parametrize("data, fragment", [
    (b"GIF89a", "no PNG signature"),
    (_png(2, 2, 6, b"\x00" * 18, depth=16), "bit depth 16"),
    (_png(2, 2, 3, b"\x00" * 6), "colour type 3"),
    (_png(2, 2, 6, b"\x00" * 18, interlace=1), "interlaced"),
    (_png(0, 2, 6, b""), "is 0x2 pixels"),
    (_png(2, 2, 6, b"\x00" * 10**7), "more image data than its 2x2 header says"),
    (_png(2, 2, 6, b"\x07" + b"\x00" * 17), "filter type 7"),
    (_png(2, 2, 6, b"\x00" * 5), "holds 5 bytes, not 18"),
    (pc.encode(CODES)[:50], "truncated"),
    (pc.encode(CODES)[:-5] + b"\x00" * 5, "bad checksum"),
])
def test_hostile_pngs_are_refused_saying_why(data, fragment):
    with pytest.raises(pc.PNGError, match=fragment):
        pc.decode(data)


def test_codes_of_refuses_non_finite_texels():
    with pytest.raises(pc.PNGError, match="2 texel value"):
        pc.codes_of(np.array([[[0.5, np.nan, np.inf, 1.0]]]))
    assert (pc.codes_of(np.array([[[0.5, 1.5, -1.0, 1.0]]])) == [128, 255, 0, 255]).all()
