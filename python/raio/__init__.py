"""raio from Python: watertight ray casting on numpy arrays, scene renders as arrays.

``raio.Mesh(vertices, faces)`` builds raio's BVH over a triangle mesh; its ``intersect``,
``occluded``, ``intersect_all`` and ``intersect_reference`` cast (k, 3) arrays of rays with the
GIL released. ``render``, ``raster`` and ``compare`` render a scene (a file, a ``raio.Scene``
loaded once for many renders, or a ``raio.Mesh``) with the command line's options and return
numpy arrays. ``raio.trimesh_ray.RayMeshIntersector`` lets trimesh cast its
rays through raio.
"""

import json

from ._raio import Mesh, Scene, raster, render
from ._raio import compare as _compare

__all__ = ["Mesh", "Scene", "render", "raster", "compare"]


def compare(scene=None, width=None, height=None, spp=None, **options):
    """Ray traces and rasterizes a scene at the same settings, as ``raio compare`` does.

    Returns a dict: the metrics of ``raio compare --json`` (coverage_agreement, mean_flip,
    psnr_db, depth errors, timings...) and the images, ``trace`` and ``raster`` as (h, w, 3)
    float32 linear RGB and ``heat_map`` as FLIP's (h, w, 3) uint8 error map. Options are
    ``raster``'s (method, cull_back_faces, sphere_error, and ``render``'s).
    """
    metrics, trace, rasterized, heat_map = _compare(scene, width, height, spp, **options)
    result = json.loads(metrics)
    result.update(trace=trace, raster=rasterized, heat_map=heat_map)
    return result
