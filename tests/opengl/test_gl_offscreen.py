"""gl_offscreen: real fixed-function OpenGL (Mesa, headless), checked against values worked
out by hand from the OpenGL 2.1 lighting equation (section 2.14.1), not against our code.

For a directional light, no ambient, no specular, no emission, the colour of a vertex is
    material_diffuse * light_diffuse * max(dot(n, L), 0)
clamped to [0, 1] unless the colour clamps are off (hdr=True).
"""

import math

import gl_offscreen  # before anything else imports OpenGL (conftest puts scripts/ on sys.path)

import numpy as np
import pytest

import needs

OK, WHY = gl_offscreen.available()
pytestmark = needs.mark(OK, needs.MESA, WHY)  # in CI a missing Mesa fails

W = H = 32
TOL = 1.0 / 255.0

# A triangle facing the camera (+Z towards the viewer), counter-clockwise, in clip space.
TRI = np.array([[-0.8, -0.8, 0.0], [0.8, -0.8, 0.0], [0.0, 0.8, 0.0]], dtype=np.float32)
UP = np.tile([0.0, 0.0, 1.0], (3, 1))


def lit(gl, diffuse, light_diffuse=(1.0, 1.0, 1.0, 1.0)):
    """GL_LIGHT0 directional along +Z, no ambient anywhere, no specular; material diffuse."""
    gl.run([
        ("glEnable", ("GL_LIGHTING",)),
        ("glEnable", ("GL_LIGHT0",)),
        ("glLightModelfv", ("GL_LIGHT_MODEL_AMBIENT", (0.0, 0.0, 0.0, 1.0))),
        ("glLightfv", ("GL_LIGHT0", "GL_POSITION", (0.0, 0.0, 1.0, 0.0))),
        ("glLightfv", ("GL_LIGHT0", "GL_DIFFUSE", light_diffuse)),
        ("glLightfv", ("GL_LIGHT0", "GL_AMBIENT", (0.0, 0.0, 0.0, 1.0))),
        ("glLightfv", ("GL_LIGHT0", "GL_SPECULAR", (0.0, 0.0, 0.0, 1.0))),
        ("glMaterialfv", ("GL_FRONT_AND_BACK", "GL_AMBIENT", (0.0, 0.0, 0.0, 1.0))),
        ("glMaterialfv", ("GL_FRONT_AND_BACK", "GL_DIFFUSE", diffuse)),
        ("glMaterialfv", ("GL_FRONT_AND_BACK", "GL_SPECULAR", (0.0, 0.0, 0.0, 1.0))),
        ("glMaterialfv", ("GL_FRONT_AND_BACK", "GL_EMISSION", (0.0, 0.0, 0.0, 1.0))),
    ])


def coverage(tri, w=W, h=H, margin=0.0):
    """Pixels (row 0 = top) whose centre lies inside the clip-space triangle, by ``margin``
    pixels at least (negative: outside by at most that much)."""
    cols = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    rows = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    x, y = np.meshgrid(cols, rows)
    px = 2.0 / w  # one pixel in clip units
    inside = np.ones((h, w), dtype=bool)
    for i in range(3):
        a, b = tri[i, :2], tri[(i + 1) % 3, :2]
        edge = b - a
        length = math.hypot(*edge)
        # counter-clockwise: the inside is on the left of each edge
        dist = (edge[0] * (y - a[1]) - edge[1] * (x - a[0])) / length
        inside &= dist >= margin * px
    return inside


def test_info_and_platform():
    with gl_offscreen.Offscreen(4, 4) as gl:
        info = gl.info()
    assert info["platform"] == "egl"
    assert info["PyOpenGL"].split(".")[:2] in (["3", "1"], ["4", "0"])
    for key in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION"):
        assert isinstance(info[key], str) and info[key]
    assert "OpenGL ES" not in info["GL_VERSION"]


def test_facing_triangle_diffuse_and_coverage():
    color = (0.5, 0.25, 0.125)
    with gl_offscreen.Offscreen(W, H) as gl:
        lit(gl, color + (1.0,))
        gl.draw_triangles(TRI, UP)
        image = gl.read()
    assert image.shape == (H, W, 4) and image.dtype == np.float32
    covered = image[..., 3] > 0
    # every pixel well inside is covered, none well outside
    assert covered[coverage(TRI, margin=1.0)].all()
    assert not covered[~coverage(TRI, margin=-1.0)].any()
    assert abs(int(covered.sum()) - int(coverage(TRI).sum())) <= 2 * (W + H)
    assert np.allclose(image[covered][:, :3], color, atol=TOL, rtol=0)
    assert np.allclose(image[covered][:, 3], 1.0, atol=TOL, rtol=0)
    assert np.all(image[~covered] == 0.0)


def test_normal_at_60_degrees_halves_the_diffuse():
    color = np.array([0.8, 0.6, 0.4])
    n = (math.sin(math.radians(60)), 0.0, math.cos(math.radians(60)))
    with gl_offscreen.Offscreen(W, H) as gl:
        lit(gl, tuple(color) + (1.0,))
        gl.draw_triangles(TRI, np.tile(n, (3, 1)))
        image = gl.read()
    covered = image[..., 3] > 0
    assert covered.sum() > 100
    assert np.allclose(image[covered][:, :3], 0.5 * color, atol=TOL, rtol=0)


@pytest.mark.parametrize("hdr, expected", [(False, 1.0), (True, 2.0)])
def test_clamping(hdr, expected):
    # diffuse product 2.0 (light 2.0 x material 1.0, facing the light)
    with gl_offscreen.Offscreen(W, H, hdr=hdr) as gl:
        lit(gl, (1.0, 0.5, 0.25, 1.0), light_diffuse=(2.0, 2.0, 2.0, 1.0))
        gl.draw_triangles(TRI, UP)
        image = gl.read()
    covered = image[..., 3] > 0
    assert covered.sum() > 100
    red, green, blue = (image[covered][:, k] for k in range(3))
    assert np.allclose(red, expected, atol=TOL, rtol=0)
    assert np.allclose(green, 1.0, atol=TOL, rtol=0)  # 2 x 0.5: not over 1 either way
    assert np.allclose(blue, 0.5, atol=TOL, rtol=0)


def test_flat_shading_uses_the_last_vertex():
    color = np.array([1.0, 0.5, 0.25])
    cos = (1.0, 0.8, 0.5)  # each vertex's dot(n, L)
    normals = np.array([[0.0, 0.0, 1.0], [0.6, 0.0, 0.8],
                        [math.sin(math.radians(60)), 0.0, 0.5]])
    with gl_offscreen.Offscreen(W, H) as gl:
        lit(gl, tuple(color) + (1.0,))
        gl.call("glShadeModel", "GL_FLAT")
        gl.draw_triangles(TRI, normals)
        flat = gl.read()
    with gl_offscreen.Offscreen(W, H) as gl:
        lit(gl, tuple(color) + (1.0,))
        gl.call("glShadeModel", "GL_SMOOTH")
        gl.draw_triangles(TRI, normals)
        smooth = gl.read()
    covered = flat[..., 3] > 0
    assert covered.sum() > 100
    assert np.allclose(flat[covered][:, :3], cos[2] * color, atol=TOL, rtol=0)
    # smooth shading, for contrast, varies between the corners' values
    values = smooth[smooth[..., 3] > 0][:, 0]
    assert values.max() - values.min() > 0.2
    assert values.min() >= cos[2] - TOL and values.max() <= cos[0] + TOL


def test_read_row_zero_is_the_top():
    top = np.array([[-0.5, 0.2, 0.0], [0.5, 0.2, 0.0], [0.0, 0.9, 0.0]])
    with gl_offscreen.Offscreen(W, H) as gl:
        gl.call("glColor4f", 1.0, 1.0, 1.0, 1.0)
        gl.draw_triangles(top, UP)
        image = gl.read()
    rows = np.nonzero(image[..., 3].max(axis=1) > 0)[0]
    assert rows.size > 0
    assert rows.max() < H // 2  # only the top half of the array
    assert rows.min() < H * 0.1  # near the top: y = 0.9 is row ~1.6


def test_load_matrix_and_immediate_mode():
    # glOrtho-like matrix by hand (column-major): maps x, y in [0, 2] to [-1, 1]
    ortho = (1.0, 0.0, 0.0, 0.0,
             0.0, 1.0, 0.0, 0.0,
             0.0, 0.0, 1.0, 0.0,
             -1.0, -1.0, 0.0, 1.0)
    with gl_offscreen.Offscreen(W, H) as gl:
        lit(gl, (0.5, 0.5, 0.5, 1.0))
        gl.run([
            ("glMatrixMode", ("GL_PROJECTION",)),
            ("glLoadMatrixf", (ortho,)),
            ("glMatrixMode", ("GL_MODELVIEW",)),
            ("glBegin", ("GL_TRIANGLES",)),
            ("glNormal3f", (0.0, 0.0, 1.0)),
            ("glVertex3f", (0.0, 0.0, 0.0)),
            ("glVertex3f", (1.0, 0.0, 0.0)),
            ("glVertex3f", (0.0, 1.0, 0.0)),
            ("glEnd", ()),
        ])
        image = gl.read()
    covered = image[..., 3] > 0
    # the triangle is in the bottom-left quarter of the image
    rows, cols = np.nonzero(covered)
    assert rows.size > 20 and rows.min() >= H // 2 - 1 and cols.max() <= W // 2
    assert np.allclose(image[covered][:, :3], 0.5, atol=TOL, rtol=0)


def test_bad_call_raises_naming_the_call():
    with gl_offscreen.Offscreen(4, 4) as gl:
        with pytest.raises(gl_offscreen.GLError, match=r"glLightfv.*GL_INVALID_ENUM"):
            gl.call("glLightfv", "GL_LIGHT0", "GL_TEXTURE_2D", (1.0, 0.0, 0.0, 0.0))
        with pytest.raises(gl_offscreen.GLError, match="glEnable"):
            gl.run([("glEnable", ("GL_LIGHTING",)), ("glEnable", ("GL_NOT_AN_ENUM",))])
        # the context is still usable afterwards
        gl.call("glEnable", "GL_LIGHT0")
        assert gl.call("glIsEnabled", "GL_LIGHT0")
