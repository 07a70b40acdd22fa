"""The course's three vertex normals, against values worked out by hand."""

import math

import numpy as np
import pytest

from classic_shading.addon.lighting import mesh_geometry as mg

# Vertex 0 at the origin is shared by two triangles:
#   A = (0, (2,0,0), (0,2,0)): facet normal +Z, area 2, angle at the origin 90 degrees;
#   B = (0, (1,0,1), (1,0,0)): facet normal +Y, area 1/2, angle at the origin 45 degrees.
POSITIONS = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [1, 0, 1], [1, 0, 0]], float)
TENT = mg.PolyMesh(POSITIONS, np.array([0, 3]), np.array([3, 3]), np.array([0, 1, 2, 0, 3, 4]))


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("method, expected", [
    ("AVERAGE", unit([0, 1, 1])),  # (0,0,1) + (0,1,0)
    ("AREA", unit([0, 0.5, 2])),  # 2 (0,0,1) + 1/2 (0,1,0)
    ("ANGLE", unit([0, math.pi / 4, math.pi / 2])),  # pi/2 (0,0,1) + pi/4 (0,1,0)
])
def test_three_methods_by_hand(method, expected):
    n = mg.vertex_normals(TENT, method)
    assert np.allclose(n[0], expected, atol=1e-12, rtol=0), (method, n[0])
    assert np.allclose(n[1], [0, 0, 1], rtol=0, atol=1e-12) and np.allclose(n[3], [0, 1, 0],
                       rtol=0, atol=1e-12)


def test_the_three_differ():
    a, b, c = (mg.vertex_normals(TENT, m)[0] for m in ("AVERAGE", "AREA", "ANGLE"))
    assert min(np.linalg.norm(a - b), np.linalg.norm(b - c), np.linalg.norm(a - c)) > 0.1


def test_facet_normal_area_and_centre_of_a_quad():
    quad = mg.PolyMesh(np.array([[0, 0, 0], [3, 0, 0], [3, 2, 0], [0, 2, 0]], float),
                       np.array([0]), np.array([4]), np.array([0, 1, 2, 3]))
    assert np.allclose(mg.face_normals(quad), [[0, 0, 1]], rtol=0, atol=1e-12)
    assert np.allclose(mg.face_areas(quad), [6.0], rtol=0, atol=1e-12)
    assert np.allclose(mg.face_centers(quad), [[1.5, 1.0, 0.0]], rtol=0, atol=1e-12)
    assert np.allclose(mg.corner_angles(quad), [math.pi / 2] * 4, rtol=0, atol=1e-12)
    assert list(mg.last_corner(quad)) == [3]


def test_degenerate_faces_and_loose_vertices_give_no_nan():
    # a zero-area triangle (collinear), and vertex 4 used by no face
    mesh = mg.PolyMesh(np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0], [5, 5, 5]], float),
                       np.array([0, 3]), np.array([3, 3]), np.array([0, 1, 2, 0, 1, 3]))
    for method in ("AVERAGE", "AREA", "ANGLE"):
        n = mg.vertex_normals(mesh, method)
        assert np.isfinite(n).all()
        assert np.allclose(n[4], 0.0, rtol=0, atol=1e-12)  # loose: no normal
        assert np.allclose(n[3], [0, 0, 1], rtol=0, atol=1e-12)
    assert np.allclose(mg.face_normals(mesh)[0], 0.0, rtol=0, atol=1e-12)


def test_normals_follow_the_normal_matrix():
    M = np.diag([2.0, 1.0, 1.0, 1.0])  # stretching x halves a normal's x component
    n = mg.transform_normals(M, np.array([unit([1, 0, 1])]))
    assert np.allclose(n[0], unit([0.5, 0, 1]), rtol=0, atol=1e-12)


def test_interpolable_normals_interpolate_as_unit_world_normals():
    """Stored normals divided by their world length: interpolated, transformed (linear) and
    normalized, they point where OpenGL's interpolated unit world normals point, whatever
    the (non-uniform, mirroring) scale. Checked against the per-vertex transform itself."""
    rng = np.random.default_rng(7)
    for scale in ((1.0, 3.0, 0.2), (-1.0, 2.0, 0.5), (2.0, 2.0, 2.0)):
        M = np.diag(scale + (1.0,))
        M[:3, :3] = M[:3, :3] @ np.linalg.qr(rng.normal(size=(3, 3)))[0]
        n = rng.normal(size=(3, 3))
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        b = rng.dirichlet((1.0, 1.0, 1.0), size=50)
        world = mg.transform_normals(M, n)  # per vertex: normal matrix, unit
        want = b @ world
        want /= np.linalg.norm(want, axis=1, keepdims=True)
        got = mg.transform_normals(M, b @ mg.interpolable_normals(M, n))
        assert np.allclose(got, want, rtol=0, atol=1e-12), scale
        plain = mg.transform_normals(M, b @ n)  # (object-space interpolation: not the same)
        if len(set(map(abs, scale))) > 1:
            assert np.abs(plain - want).max() > 1e-3
    # a 0 normal stays 0 (no NaN); any shape of normals (a triangle soup's (T, 3, 3)); float32
    # input (Blender's) computed in float64
    with np.errstate(all="raise"):
        assert np.all(mg.interpolable_normals(np.eye(4), np.zeros((2, 3))) == 0.0)
    M = np.diag((1.0, 3.0, 0.2, 1.0))
    soup = rng.normal(size=(2, 3, 3))
    flat = mg.interpolable_normals(M, soup.reshape(-1, 3)).reshape(2, 3, 3)
    assert np.allclose(mg.interpolable_normals(M, soup), flat, rtol=0, atol=1e-15)
    n32, M32 = soup.reshape(-1, 3).astype(np.float32), M.astype(np.float32)
    want = n32.astype(np.float64) / np.linalg.norm(
        n32.astype(np.float64) @ np.linalg.inv(M32[:3, :3].astype(np.float64)), axis=1,
        keepdims=True)
    got = mg.interpolable_normals(M32, n32)
    assert got.dtype == np.float64 and np.allclose(got, want, rtol=0, atol=1e-15)
