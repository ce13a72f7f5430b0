"""The hard cases of tests/stability.rs, cast through raio.Mesh and through Embree 4 (embreex,
one ray at a time, `run(..., output=1)`) on the same float32 inputs: what each gets right is
reported; raio must get every case right. The expected answers are closed forms or float64
computations on the float32 inputs, independent of both."""

import numpy as np
import pytest

import raio
from conftest import report

trimesh = pytest.importorskip("trimesh")


def raio_cast(vertices, faces, origins, directions):
    t, face, _ = raio.Mesh(vertices, faces).intersect(origins, directions)
    return t, face


def embree_cast(vertices, faces, origins, directions):
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, np.ascontiguousarray(vertices, np.float32), np.ascontiguousarray(faces, np.int32))
    out = scene.run(np.ascontiguousarray(origins, np.float32), np.ascontiguousarray(directions, np.float32), output=1)
    hit = out["geomID"] >= 0
    return np.where(hit, out["tfar"], np.inf), np.where(hit, out["primID"], -1)


def exact_t(vertices, faces, origins, directions):
    """Float64 ray-plane distance of each ray to its face (one face per ray, faces[i])."""
    a, b, c = (vertices[faces[:, k]].astype(np.float64) for k in range(3))
    n = np.cross(b - a, c - a)
    o, d = origins.astype(np.float64), directions.astype(np.float64)
    return np.einsum("ij,ij->i", n, a - o) / np.einsum("ij,ij->i", n, d)


def icosphere_leaks():
    """Rays from inside closed icospheres (at the origin and 1e6 away) towards their vertices
    and edge midpoints: none may miss."""
    rng = np.random.default_rng(7)
    for centre in ([0.0, 0.0, 0.0], [148376.0, 1234.0, -223423.0], [1e6, 1e6, 1e6]):
        sphere = trimesh.creation.icosphere(subdivisions=3)
        vertices = (sphere.vertices + centre).astype(np.float32)
        edges = sphere.edges_unique
        targets = np.vstack([vertices, (vertices[edges[:, 0]] + vertices[edges[:, 1]]) / 2])
        targets = targets[np.arange(100_000) % len(targets)].astype(np.float64)
        origins = np.asarray(centre) + 0.2 * (rng.random((len(targets), 3)) - 0.5)
        yield f"closed icosphere at {centre[0]:g}", vertices, sphere.faces, origins, targets - origins, None


def quad_diagonal():
    vertices = np.array([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], np.float32)
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    origins = np.array([[0, 0, 10.0]], np.float32)
    directions = np.array([[0.30458447, 0.30458447, -0.9024725]], np.float32)
    t = 10.0 / 0.9024725
    yield "the shared diagonal of a quad", vertices, faces, origins, directions, np.array([t])


def tiny_and_huge_triangles():
    for k in range(3, 22):
        s = 10.0 ** -k
        corner = np.array([3 * s, -2 * s, 5 * s])
        vertices = np.array([corner, corner + [s, 0, 0], corner + [0, s, 0]], np.float32)
        origin = (corner + [0.25 * s, 0.3 * s, s]).astype(np.float32)[None]
        direction = np.array([[0.01, -0.02, -1.0]], np.float32)
        faces = np.array([[0, 1, 2]])
        yield f"tiny triangle, side 1e-{k}", vertices, faces, origin, direction, exact_t(vertices, faces, origin, direction)
    for k in (4, 6, 8, 10, 12):
        size = 10.0**k
        vertices = np.array([[-size, -size, -size * 1e-3], [size, -size, size * 1e-3], [0, size, 0]], np.float32)
        origin, direction = np.array([[0.3, 0.2, 1.0]], np.float32), np.array([[0.3, 0.2, -1.0]], np.float32)
        faces = np.array([[0, 1, 2]])
        yield f"huge triangle, side 1e{k}", vertices, faces, origin, direction, exact_t(vertices, faces, origin, direction)


def degenerate_triangles():
    """A point, a doubled vertex and collinear vertices: nothing may be hit."""
    a, b = np.array([0.1, 0.2, 0.3]), np.array([1.1, 0.7, -0.2])
    vertices = np.array([a, b, [2, 2, 2], [4, 4, 4], [3, 3, 3]], np.float32)
    faces = np.array([[0, 0, 0], [0, 1, 1], [2, 3, 4], [2, 4, 3]])
    rng = np.random.default_rng(5)
    targets = np.repeat([a, (a + b) / 2, b, [2.5] * 3, [3.0] * 3, [3.7] * 3], 2000, axis=0)
    directions = rng.normal(size=targets.shape)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    yield "degenerate triangles", vertices, faces, targets - 2 * directions, directions, np.full(len(targets), np.inf)


def grid_far_from_the_origin():
    """Axis-aligned rays through every vertex, edge and diagonal midpoint of a grid of 0.1
    squares at x = 1000: all hit at t = 1."""
    n = 40
    base = np.array([1000.3, -200.7, 3.1], np.float32)
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
    vertices = (base + np.stack([i.ravel() * 0.1, j.ravel() * 0.1, 0 * i.ravel()], 1)).astype(np.float32)
    index = lambda i, j: j * (n + 1) + i
    faces = np.array([f for jj in range(n) for ii in range(n) for f in (
        [index(ii, jj), index(ii + 1, jj), index(ii + 1, jj + 1)],
        [index(ii, jj), index(ii + 1, jj + 1), index(ii, jj + 1)])])
    half = np.arange(1, 2 * n)
    hi, hj = np.meshgrid(half, half)
    lo = vertices[index(hi.ravel() // 2, hj.ravel() // 2)].astype(np.float64)
    up = vertices[index((hi.ravel() + 1) // 2, (hj.ravel() + 1) // 2)].astype(np.float64)
    targets = ((lo + up) / 2).astype(np.float32)
    directions = np.vstack([np.tile([0, 0, -1.0], (len(targets), 1)), np.tile([0, 0, 1.0], (len(targets), 1))])
    origins = np.vstack([targets, targets]) - directions
    yield "axis-aligned rays on a grid at x = 1000", vertices, faces, origins, directions, np.ones(len(origins))


def tiny_direction_component():
    vertices = np.array([[0, 0, 10], [1, 0, 10], [0, 1, 10]], np.float32)
    origin, direction = np.array([[2e-7, 0.25, 0]], np.float32), np.array([[-1e-8, 0, 1]], np.float32)
    yield "a direction component of 1e-8", vertices, np.array([[0, 1, 2]]), origin, direction, np.array([10.0])


CASES = [icosphere_leaks, quad_diagonal, tiny_and_huge_triangles, degenerate_triangles,
         grid_far_from_the_origin, tiny_direction_component]


def judge(t, expected, rel=1e-5):
    """(right, detail): every ray hits (or misses, where inf is expected) with t within `rel`
    of the expected value (None: any hit will do)."""
    if expected is None:
        wrong = ~np.isfinite(t)
        return not wrong.any(), f"{wrong.sum()} of {len(t)} rays leak"
    miss_expected = np.isinf(expected)
    with np.errstate(invalid="ignore"):
        err = np.abs(t.astype(np.float64) - expected) / np.abs(np.where(miss_expected, 1.0, expected))
    false_hits = miss_expected & np.isfinite(t)
    misses = ~miss_expected & ~np.isfinite(t)
    off = ~miss_expected & np.isfinite(t) & ~(err <= rel)
    worst = np.nanmax(np.where(miss_expected | misses, np.nan, err)) if (~miss_expected & ~misses).any() else 0.0
    detail = f"{false_hits.sum()} false hits, {misses.sum()} misses, {off.sum()} t off by more than {rel:g}"
    detail += f" (worst {worst:.1e})" if np.isfinite(worst) else ""
    return not (false_hits | misses | off).any(), f"{len(t)} rays: {detail}"


def test_hard_cases_through_raio_and_embreex():
    pytest.importorskip("embreex")
    rows, raio_failures = [], []
    for case in CASES:
        for name, vertices, faces, origins, directions, expected in case():
            raio_right, raio_detail = judge(raio_cast(vertices, faces, origins, directions)[0], expected)
            embree_right, embree_detail = judge(embree_cast(vertices, faces, origins, directions)[0], expected)
            rows.append((name, raio_right, embree_right))
            report(f"{name}: raio {'right' if raio_right else 'WRONG'} ({raio_detail}); "
                   f"embreex {'right' if embree_right else 'wrong'} ({embree_detail})")
            if not raio_right:
                raio_failures.append(f"{name}: {raio_detail}")
    report(f"hard cases: raio right on {sum(r[1] for r in rows)} of {len(rows)}, "
           f"embreex on {sum(r[2] for r in rows)} of {len(rows)}")
    assert not raio_failures, raio_failures


def test_nan_and_inf_rays_miss_in_raio():
    """NaN and infinite origins or directions, and zero directions, miss (Embree's answer on
    such rays is undefined, so it is not asked)."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    bad = np.array([np.nan, np.inf, -np.inf])
    origins = np.array([[b, 0, 5.0] for b in bad] + [[0, 0, 5.0]] * 4)
    directions = np.array([[0, 0, -1.0]] * 3 + [[b, 0, -1.0] for b in bad] + [[0, 0, 0.0]])
    t, face = raio_cast(sphere.vertices, sphere.faces, origins, directions)
    assert (face == -1).all() and np.isinf(t).all()
