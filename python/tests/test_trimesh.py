"""raio.trimesh_ray.RayMeshIntersector against trimesh's own numpy intersector
(trimesh.ray.ray_triangle) and embreex (trimesh.ray.ray_pyembree) on the same random rays:
first faces, every hit's face and location, any-hit answers and inside tests. Hits that the
numpy intersector places within 1e-6 (barycentric) of an edge are left out of the face
comparison: there either face is right, and the intersectors break the tie differently."""

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
from trimesh.ray import ray_triangle  # noqa: E402

from raio.trimesh_ray import RayMeshIntersector  # noqa: E402
from conftest import report  # noqa: E402

EDGE = 1e-6


@pytest.fixture(scope="module")
def torus():
    return trimesh.creation.torus(major_radius=1.0, minor_radius=0.35, major_sections=48, minor_sections=24)


@pytest.fixture(scope="module")
def rays():
    rng = np.random.default_rng(2024)
    origins = rng.uniform(-1.6, 1.6, size=(3000, 3))
    directions = rng.normal(size=(3000, 3))
    directions[:5] = [[1, 0, 0], [0, 1, 0], [0, 0, -1], [1, 1, 0], [0, 0, 0]]
    return origins, directions


def edge_margin(mesh, face, location):
    bary = trimesh.triangles.points_to_barycentric(mesh.triangles[face], location)
    return bary.min(axis=1)


def test_first_hits_equal_trimesh_numpy_intersector(torus, rays):
    origins, directions = rays
    ours = RayMeshIntersector(torus)
    theirs = ray_triangle.RayMeshIntersector(torus)
    first = ours.intersects_first(origins, directions)
    expected = theirs.intersects_first(origins, directions)
    face, ray, location = theirs.intersects_id(origins, directions, multiple_hits=False, return_locations=True)
    near_edge = np.zeros(len(origins), dtype=bool)
    near_edge[ray[edge_margin(torus, face, location) <= EDGE]] = True
    differ = first != expected
    report(f"trimesh numpy vs raio, first hits of {len(first)} rays: {differ.sum()} differ, {near_edge.sum()} near an edge")
    assert not (differ & ~near_edge).any(), np.flatnonzero(differ & ~near_edge)
    assert (expected >= 0).sum() > 500
    assert first[4] == -1, "a zero direction hits nothing"
    np.testing.assert_array_equal(ours.intersects_any(origins, directions), theirs.intersects_any(origins, directions))


def test_every_hit_and_its_location_equal_trimesh_numpy_intersector(torus, rays):
    origins, directions = rays
    ours = RayMeshIntersector(torus)
    theirs = ray_triangle.RayMeshIntersector(torus)
    loc, ray, face = ours.intersects_location(origins, directions, multiple_hits=True)
    loc_ref, ray_ref, face_ref = theirs.intersects_location(origins, directions, multiple_hits=True)
    clear = edge_margin(torus, face_ref, loc_ref) > EDGE
    got = {(r, f): p for r, f, p in zip(ray, face, loc)}
    for r, f, p in zip(ray_ref[clear], face_ref[clear], loc_ref[clear]):
        assert (r, f) in got, f"ray {r} face {f}"
        np.testing.assert_allclose(got[(r, f)], p, atol=1e-5)
    # Per ray, as many points as trimesh finds (it too counts a point on an edge once).
    counts = np.bincount(ray, minlength=len(origins))
    counts_ref = np.bincount(ray_ref, minlength=len(origins))
    rays_near_edge = np.unique(ray_ref[~clear])
    same = counts == counts_ref
    same[rays_near_edge] = True
    report(f"trimesh numpy vs raio, every hit: {len(ray)} hits against {len(ray_ref)}, {(~clear).sum()} near an edge")
    assert same.all(), np.flatnonzero(~same)
    assert counts.max() >= 4, "some rays cross the torus four times"
    face_id, ray_id = ours.intersects_id(origins, directions, multiple_hits=False)
    np.testing.assert_array_equal(face_id, ours.intersects_first(origins, directions)[ray_id])
    face_cap, ray_cap = ours.intersects_id(origins, directions, max_hits=1)
    assert np.bincount(ray_cap).max() == 1


def test_rays_through_vertices_take_one_of_the_faces_that_meet_there(torus):
    """Ties: a ray aimed head-on at a vertex (from 0.1 along its normal) meets all its faces at
    one point; raio's first face is one that trimesh's numpy intersector also finds there
    (within 1e-6 of its nearest distance), and the point is listed once."""
    rng = np.random.default_rng(5)
    chosen = rng.choice(len(torus.vertices), 300, replace=False)
    targets = torus.vertices[chosen]
    origins = targets + 0.1 * torus.vertex_normals[chosen]
    directions = targets - origins
    first = RayMeshIntersector(torus).intersects_first(origins, directions)
    unit = directions / np.linalg.norm(directions, axis=1, keepdims=True)
    # trimesh's own function, before its intersector keeps one face per point.
    face_ref, ray_ref, loc_ref = ray_triangle.ray_triangle_id(
        triangles=torus.triangles,
        ray_origins=origins,
        ray_directions=unit,
        tree=torus.triangles_tree,
        multiple_hits=True,
        triangles_normal=torus.face_normals,
    )
    distance = np.einsum("ij,ij->i", loc_ref - origins[ray_ref], unit[ray_ref])
    for r in range(len(origins)):
        mine = ray_ref == r
        nearest = distance[mine].min()
        tied = set(face_ref[mine][distance[mine] <= nearest + 1e-6 * max(1.0, nearest)])
        assert first[r] in tied, (r, first[r], tied)
    loc, ray, _ = RayMeshIntersector(torus).intersects_location(origins, directions)
    ahead = np.linalg.norm(loc - targets[ray], axis=1) < 1e-9 + 1e-6
    assert np.bincount(ray[ahead], minlength=len(origins)).max() == 1


def test_embreex_on_the_same_rays(torus, rays):
    pytest.importorskip("embreex")
    from trimesh.ray import ray_pyembree

    origins, directions = rays
    ours = RayMeshIntersector(torus).intersects_first(origins, directions)
    embree = ray_pyembree.RayMeshIntersector(torus).intersects_first(origins, directions)
    numpy_first = ray_triangle.RayMeshIntersector(torus).intersects_first(origins, directions)
    report(
        f"first hits on {len(ours)} rays: raio and trimesh numpy differ on {(ours != numpy_first).sum()}, "
        f"embreex and trimesh numpy on {(embree != numpy_first).sum()}"
    )
    assert (ours != numpy_first).sum() <= (embree != numpy_first).sum() + 2


def test_contains_points_against_the_torus_and_trimesh(torus):
    rng = np.random.default_rng(9)
    points = rng.uniform(-1.5, 1.5, size=(20000, 3))
    points[:, 2] *= 0.3
    inside = RayMeshIntersector(torus).contains_points(points)
    numpy_inside = ray_triangle.RayMeshIntersector(torus).contains_points(points)
    # The exact torus, away from the polygonal surface's 0.02 deviation from it.
    d = (np.hypot(points[:, 0], points[:, 1]) - 1.0) ** 2 + points[:, 2] ** 2
    clear = np.abs(np.sqrt(d) - 0.35) > 0.03
    np.testing.assert_array_equal(inside[clear], np.sqrt(d[clear]) < 0.35)
    report(f"contains_points on {len(points)} points: {(inside != numpy_inside).sum()} differ from trimesh numpy")
    assert (inside != numpy_inside).sum() <= 2
    assert 2000 < inside.sum() < 18000


def test_the_backend_plugs_into_trimesh(torus):
    mesh = torus.copy()
    mesh.ray = RayMeshIntersector(mesh)
    location, index_ray, index_tri = mesh.ray.intersects_location([[0, 0, 2.0]], [[0, 0.2, -1.0]])
    assert len(index_ray) == 0 or index_tri.min() >= 0
    assert mesh.contains([[1.0, 0, 0], [0, 0, 0]]).tolist() == [True, False]
    mesh.vertices += [10.0, 0, 0]
    assert mesh.contains([[11.0, 0, 0], [1.0, 0, 0]]).tolist() == [True, False], "rebuilt after the move"
