"""The headless-Chromium instrument (scripts/harness/chromium.py) reads back exactly what a
WebGL2 page drew into a float framebuffer, rows top first, and reports a page's error."""

import numpy as np
import pytest

import needs
from harness import chromium

pytestmark = needs.mark(needs.has_chromium(), needs.CHROMIUM)

PAGE = """<!doctype html><html><body><script>{report}
const c = document.createElement("canvas"); c.width = 3; c.height = 2;
const gl = c.getContext("webgl2", {{antialias: false}});
if (!gl.getExtension("EXT_color_buffer_float")) throw new Error("no EXT_color_buffer_float");
const t = gl.createTexture(); gl.bindTexture(gl.TEXTURE_2D, t);
gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, 3, 2);
const fb = gl.createFramebuffer(); gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, t, 0);
gl.clearColor(0.125, 1.5, -0.25, 1); gl.clear(gl.COLOR_BUFFER_BIT);
gl.enable(gl.SCISSOR_TEST); gl.scissor(2, 0, 1, 1);
gl.clearColor(0.1, 0.2, 0.3, 0.4); gl.clear(gl.COLOR_BUFFER_BIT);
const px = new Float32Array(24); gl.readPixels(0, 0, 3, 2, gl.RGBA, gl.FLOAT, px);
{tail}
classicReport({{width: 3, height: 2, pixels: classicFloats(px)}});
</script></body></html>"""


def test_a_float_framebuffer_comes_back_exactly(tmp_path):
    page = tmp_path / "page.html"
    page.write_text(PAGE.format(report=chromium.REPORT_JS, tail=""))
    result = chromium.page_result(page, budget_ms=5000)
    image = chromium.pixels(result["pixels"], result["width"], result["height"])
    expected = np.tile(np.float32([0.125, 1.5, -0.25, 1]), (2, 3, 1))
    expected[1, 2] = np.float32([0.1, 0.2, 0.3, 0.4])  # window (2, 0): bottom row, right
    assert image.dtype == np.float32 and np.array_equal(image, expected), image


def test_a_page_error_is_reported(tmp_path):
    page = tmp_path / "page.html"
    page.write_text(PAGE.format(report=chromium.REPORT_JS,
                                tail='throw new Error("planted failure");'))
    with pytest.raises(chromium.PageError, match="planted failure"):
        chromium.page_result(page, budget_ms=5000)
