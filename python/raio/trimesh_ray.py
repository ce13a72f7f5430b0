"""A trimesh ray backend on raio: ``RayMeshIntersector(mesh)`` answers the queries of
``trimesh.Trimesh.ray`` (``intersects_id``, ``intersects_location``, ``intersects_first``,
``intersects_any``, ``contains_points``) with raio's watertight BVH.

Use it in place of trimesh's own::

    import trimesh, raio.trimesh_ray
    mesh = trimesh.load("model.glb", force="mesh")
    mesh.ray = raio.trimesh_ray.RayMeshIntersector(mesh)

As trimesh's intersectors do, directions are normalised first (a zero direction hits nothing),
hits lie in front of the origin, locations are float64 points on the faces (from raio's
barycentrics), and several hits of one ray at one point (a ray through an edge two faces share)
count once where locations are returned. Equal-distance hits go to the lowest face id.
"""

import numpy as np

from . import Mesh

# Three fixed, unrelated directions for the inside test: a point is inside when most of the
# rays cast along them cross the surface an odd number of times.
_INSIDE_DIRECTIONS = np.array(
    [
        [0.5360, 0.6281, 0.5641],
        [-0.7071, 0.3162, -0.6325],
        [0.2673, -0.8018, 0.5345],
    ]
)


def _unit_rays(ray_origins, ray_directions):
    """(k, 3) float64 origins and unit directions (zero directions stay zero)."""
    origins = np.asarray(ray_origins, dtype=np.float64)
    directions = np.asarray(ray_directions, dtype=np.float64)
    if origins.ndim != 2 or origins.shape[1] != 3:
        raise ValueError(f"ray_origins: expected shape (k, 3), got {origins.shape}")
    if directions.shape != origins.shape:
        raise ValueError(
            f"ray_directions: expected shape {origins.shape} (one per origin), got {directions.shape}"
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        length = np.linalg.norm(directions, axis=1, keepdims=True)
        unit = np.where(length > 0, directions / length, 0.0)
    return origins, unit


def _first_per_point(ray, t, rel=1e-6):
    """Mask keeping the first of each run of hits of one ray at the same distance (sorted by
    ray, then distance)."""
    keep = np.ones(len(ray), dtype=bool)
    if len(ray) > 1:
        same_ray = ray[1:] == ray[:-1]
        scale = np.maximum(np.abs(t[1:]), 1.0)
        same_t = np.abs(t[1:] - t[:-1]) <= rel * scale
        keep[1:] = ~(same_ray & same_t)
    return keep


class RayMeshIntersector:
    """trimesh's ray-query interface answered by raio (``threads=0``: all cores)."""

    def __init__(self, mesh, threads=0):
        self.mesh = mesh
        self._threads = threads
        self._built_for = None
        self._raio = None

    @property
    def raio_mesh(self):
        """The ``raio.Mesh`` of the trimesh mesh, rebuilt when the mesh has changed."""
        key = self.mesh.__hash__()
        if self._raio is None or key != self._built_for:
            self._raio = Mesh(self.mesh.vertices, self.mesh.faces, threads=self._threads)
            self._built_for = key
        return self._raio

    def _locations(self, face, bary):
        """Points on the faces from barycentric weights, float64."""
        corners = self.mesh.vertices[self.mesh.faces[face]]
        return np.einsum("ij,ijk->ik", bary.astype(np.float64), corners)

    def _hits(self, ray_origins, ray_directions, multiple_hits, max_hits):
        """(face, ray, t, barycentrics) of the hits, sorted by ray then distance."""
        origins, directions = _unit_rays(ray_origins, ray_directions)
        if multiple_hits:
            ray, (t, face, bary) = self.raio_mesh.intersect_all(origins, directions)
            if max_hits is not None:
                start = np.searchsorted(ray, ray)
                rank = np.arange(len(ray)) - start
                keep = rank < max_hits
                ray, t, face, bary = ray[keep], t[keep], face[keep], bary[keep]
            return face, ray, t, bary
        t, face, bary = self.raio_mesh.intersect(origins, directions)
        ray = np.flatnonzero(face >= 0)
        return face[ray], ray, t[ray], bary[ray]

    def intersects_id(
        self,
        ray_origins,
        ray_directions,
        multiple_hits=True,
        max_hits=None,
        return_locations=False,
        **kwargs,
    ):
        """Faces hit and the rays that hit them: (index_tri, index_ray), with the locations as
        a third array when ``return_locations`` (one hit per point of a ray then)."""
        face, ray, t, bary = self._hits(ray_origins, ray_directions, multiple_hits, max_hits)
        if not return_locations:
            return face, ray
        keep = _first_per_point(ray, t)
        return face[keep], ray[keep], self._locations(face[keep], bary[keep])

    def intersects_location(self, ray_origins, ray_directions, multiple_hits=True, **kwargs):
        """(locations, index_ray, index_tri) of the hits."""
        face, ray, location = self.intersects_id(
            ray_origins,
            ray_directions,
            multiple_hits=multiple_hits,
            max_hits=kwargs.get("max_hits"),
            return_locations=True,
        )
        return location, ray, face

    def intersects_first(self, ray_origins, ray_directions, **kwargs):
        """The first face each ray hits, -1 where it hits none."""
        origins, directions = _unit_rays(ray_origins, ray_directions)
        return self.raio_mesh.intersect(origins, directions)[1]

    def intersects_any(self, ray_origins, ray_directions, **kwargs):
        """True for each ray that hits any face."""
        origins, directions = _unit_rays(ray_origins, ray_directions)
        return self.raio_mesh.occluded(origins, directions)

    def contains_points(self, points):
        """True for each point inside the (closed) mesh: by the parity of surface crossings
        along three fixed directions, the majority deciding. Points on the surface are either."""
        points = np.asarray(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3:
            raise ValueError(f"points: expected shape (n, 3), got {points.shape}")
        lo, hi = self.mesh.bounds
        inside = np.zeros(len(points), dtype=bool)
        candidates = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
        if len(candidates) == 0:
            return inside
        votes = np.zeros(len(candidates), dtype=np.int64)
        for direction in _INSIDE_DIRECTIONS:
            origins = points[candidates]
            directions = np.broadcast_to(direction / np.linalg.norm(direction), origins.shape)
            ray, (t, _, _) = self.raio_mesh.intersect_all(origins, directions)
            keep = _first_per_point(ray, t)
            crossings = np.bincount(ray[keep], minlength=len(candidates))
            votes += crossings % 2
        inside[candidates] = votes >= 2
        return inside
