"""raio.Mesh on small meshes with known answers: a ray against one triangle in closed form,
float32/float64 and C/Fortran inputs giving the same bits, intersect_all against a float64
brute force in numpy, occluded against intersect, clear errors for bad input, and 10^6 rays
of garbage (NaN, inf, zero directions) answered without a crash."""

import numpy as np
import pytest

import raio


def icosphere_like(rng, n=2000):
    """A random closed-ish triangle soup: n triangles around the origin."""
    centres = rng.normal(size=(n, 1, 3))
    vertices = (centres + 0.2 * rng.normal(size=(n, 3, 3))).reshape(-1, 3)
    faces = np.arange(3 * n).reshape(n, 3)
    return vertices, faces


def brute_force_f64(vertices, faces, origins, directions):
    """Every (ray, face, t) hit with t > 0, by Cramer's rule in float64 (no epsilon games:
    only rays far from every edge are compared)."""
    v = vertices[faces].astype(np.float64)
    a, e1, e2 = v[:, 0], v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    hits = []
    for i, (o, d) in enumerate(zip(origins.astype(np.float64), directions.astype(np.float64))):
        p = np.cross(d, e2)
        det = np.einsum("ij,ij->i", e1, p)
        s = o - a
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.einsum("ij,ij->i", s, p) / det
            q = np.cross(s, e1)
            w = (q @ d) / det
            t = np.einsum("ij,ij->i", e2, q) / det
        inside = (u > 0) & (w > 0) & (u + w < 1) & (t > 0)
        margin = np.minimum(np.minimum(u, w), 1 - u - w)
        for f in np.flatnonzero(inside):
            hits.append((i, f, t[f], margin[f]))
    return hits


def test_one_triangle_in_closed_form():
    vertices = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0]], dtype=np.float64)
    mesh = raio.Mesh(vertices, [[0, 1, 2]])
    origins = np.array([[0.5, 0.25, 3.0], [1.5, 1.5, 3.0], [0.5, 0.5, -1.0]])
    directions = np.array([[0, 0, -2.0], [0, 0, -1.0], [0, 0, -1.0]])
    t, face, bary = mesh.intersect(origins, directions)
    # t in units of the direction's length: 3 / 2.
    assert t[0] == pytest.approx(1.5, rel=1e-7)
    assert list(face) == [0, -1, -1]
    assert np.isinf(t[1:]).all()
    np.testing.assert_allclose(bary[0], [0.625, 0.25, 0.125], atol=1e-7)
    assert list(mesh.occluded(origins, directions)) == [True, False, False]
    # The interval: t_max below the hit, t_min above it.
    assert mesh.intersect(origins[:1], directions[:1], t_max=1.4)[1][0] == -1
    assert mesh.intersect(origins[:1], directions[:1], t_min=1.6)[1][0] == -1
    assert mesh.vertex_count == 3 and mesh.face_count == 1


def test_float32_float64_c_and_fortran_inputs_give_the_same_bits():
    rng = np.random.default_rng(3)
    vertices, faces = icosphere_like(rng)
    origins = rng.uniform(-3, 3, size=(5000, 3)).astype(np.float32)
    directions = rng.normal(size=(5000, 3)).astype(np.float32)
    reference = raio.Mesh(vertices.astype(np.float32), faces).intersect(origins, directions)
    variants = [
        (vertices.astype(np.float32), faces.astype(np.uint32), origins.astype(np.float64), directions),
        (np.asfortranarray(vertices.astype(np.float32)), np.asfortranarray(faces), np.asfortranarray(origins), np.asfortranarray(directions)),
        (vertices.astype(np.float32)[:, [0, 1, 2]], faces[:, :], origins[::1], directions.astype(np.float64)),
    ]
    for v, f, o, d in variants:
        got = raio.Mesh(v, f).intersect(o, d)
        for a, b in zip(got, reference):
            np.testing.assert_array_equal(a, b)
    assert (reference[1] >= 0).sum() > 1000


def test_intersect_all_matches_a_float64_brute_force():
    rng = np.random.default_rng(7)
    vertices, faces = icosphere_like(rng, 400)
    vertices = vertices.astype(np.float32)
    origins = rng.uniform(-3, 3, size=(4000, 3))
    directions = rng.normal(size=(4000, 3))
    mesh = raio.Mesh(vertices, faces)
    ray, (t, face, bary) = mesh.intersect_all(origins, directions)
    got = {(r, f): tt for r, f, tt in zip(ray, face, t)}
    expected = brute_force_f64(vertices, faces, origins.astype(np.float32), directions.astype(np.float32))
    clear = [(r, f, tt) for r, f, tt, margin in expected if margin > 1e-5]
    assert len(clear) > 500
    for r, f, tt in clear:
        assert (r, f) in got, f"ray {r} face {f} missed"
        assert got[(r, f)] == pytest.approx(tt, rel=1e-5)
    assert len(got) <= len(expected), "no hit beyond the brute force's"
    # Ordered by ray, then t; the first per ray is intersect's.
    order = np.lexsort((t, ray))
    np.testing.assert_array_equal(order, np.arange(len(ray)))
    t1, f1, _ = mesh.intersect(origins, directions)
    first = np.searchsorted(ray, np.unique(ray))
    np.testing.assert_array_equal(f1[ray[first]], face[first])
    # Locations from the barycentrics lie on the rays.
    location = np.einsum("ij,ijk->ik", bary.astype(np.float64), vertices[faces[face]].astype(np.float64))
    on_ray = origins[ray] + t[:, None].astype(np.float64) * directions[ray]
    np.testing.assert_allclose(location, on_ray, atol=1e-4)


def test_occluded_agrees_with_intersect():
    rng = np.random.default_rng(11)
    vertices, faces = icosphere_like(rng)
    mesh = raio.Mesh(vertices, faces, threads=2)
    origins = rng.uniform(-3, 3, size=(20000, 3))
    directions = rng.normal(size=(20000, 3))
    t, face, _ = mesh.intersect(origins, directions, t_max=2.0)
    blocked = mesh.occluded(origins, directions, t_max=2.0)
    np.testing.assert_array_equal(blocked, face >= 0)
    assert 2000 < blocked.sum() < 18000


TRIANGLE = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float64)


@pytest.mark.parametrize(
    "vertices, faces, words",
    [
        (TRIANGLE[:, :2], [[0, 1, 2]], ["vertices", "shape (n, 3)", "(3, 2)"]),
        (TRIANGLE.ravel(), [[0, 1, 2]], ["vertices", "(9,)"]),
        (np.where(TRIANGLE == 1, np.nan, TRIANGLE), [[0, 1, 2]], ["vertices", "row 1", "not finite"]),
        (TRIANGLE * 1e300, [[0, 1, 2]], ["vertices", "row 1", "float32"]),
        (np.zeros((0, 3)), np.zeros((0, 3), int), ["vertices", "no vertices"]),
        (TRIANGLE, np.zeros((0, 3), int), ["faces", "no faces"]),
        (TRIANGLE, [[0, 1, 3]], ["faces", "row 0", "vertex 3", "0 to 2"]),
        (TRIANGLE, [[0, -1, 2]], ["faces", "vertex -1"]),
        (TRIANGLE, [[0.0, 1.0, 2.0]], ["faces", "integer", "float64"]),
        (TRIANGLE, [[0, 1]], ["faces", "shape (n, 3)"]),
        ([["a", "b", "c"]] * 3, [[0, 1, 2]], ["vertices", "numbers", "dtype"]),
    ],
)
def test_bad_meshes_are_refused_naming_the_argument(vertices, faces, words):
    with pytest.raises(ValueError) as error:
        raio.Mesh(vertices, faces)
    for word in words:
        assert word in str(error.value), str(error.value)


def test_bad_rays_and_options_are_refused_naming_the_argument():
    mesh = raio.Mesh(TRIANGLE, [[0, 1, 2]])
    ok = np.zeros((4, 3))
    cases = [
        (dict(origins=ok[:, :2], directions=ok), "origins"),
        (dict(origins=ok, directions=ok[:3]), "directions"),
        (dict(origins=ok, directions=ok, t_min=-1.0), "t_min"),
        (dict(origins=ok, directions=ok, t_min=float("nan")), "t_min"),
        (dict(origins=ok, directions=ok, t_min=2.0, t_max=1.0), "t_max"),
        (dict(origins=ok, directions=[["x", "y", "z"]] * 4), "directions"),
    ]
    for query in (mesh.intersect, mesh.occluded, mesh.intersect_all):
        for kwargs, name in cases:
            with pytest.raises(ValueError, match=f"^{name}:"):
                query(**kwargs)
    with pytest.raises(ValueError, match="^bvh:"):
        raio.Mesh(TRIANGLE, [[0, 1, 2]], bvh="quickest")
    with pytest.raises(ValueError, match="^threads:"):
        raio.Mesh(TRIANGLE, [[0, 1, 2]], threads=10**6)


def test_a_million_rays_of_garbage_miss_without_a_crash():
    rng = np.random.default_rng(1)
    vertices, faces = icosphere_like(rng)
    mesh = raio.Mesh(vertices, faces)
    n = 1_000_000
    choices = np.array([np.nan, np.inf, -np.inf, 0.0, 1e38, -1e-38, 5e-324, 1.0])
    origins = rng.choice(choices, size=(n, 3))
    directions = rng.choice(choices, size=(n, 3))
    directions[::7] = 0.0
    t, face, bary = mesh.intersect(origins, directions)
    blocked = mesh.occluded(origins, directions)
    ray, (t_all, _, _) = mesh.intersect_all(origins[:100_000], directions[:100_000])
    invalid = ~(np.isfinite(origins.astype(np.float32)).all(1) & np.isfinite(directions.astype(np.float32)).all(1))
    invalid |= ~directions.astype(np.float32).any(1)
    assert (face[invalid] == -1).all() and np.isinf(t[invalid]).all()
    assert not blocked[invalid].any()
    assert np.isfinite(t[face >= 0]).all() and np.isfinite(bary).all()
    assert np.isfinite(t_all).all()
    assert invalid.sum() > n // 2
