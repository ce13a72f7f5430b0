#!/usr/bin/env python3
"""Ray casting from Python on the shared 1M-triangle knot: Mrays/s of raio.Mesh.intersect
against embreex's scene.run(..., output=1) and trimesh's default intersector
(mesh.ray.intersects_first), on the peers' primary and incoherent rays, at 1 and 2 threads.

Every timed call starts from numpy arrays and ends with numpy arrays (the Python call's
overhead included): raio gets the whole ray set in one call on a pool of N threads; embreex and
trimesh trace one ray at a time per calling thread, so N Python threads take 64 chunks in turn
(embreex releases the GIL while it traces), as ../shared/peers/bench_embree.py does. The rounds
are interleaved (each round runs every peer once on every ray set and thread count) and the
median of the rounds is reported, with the range.

    python3 benches/python.py [--rounds 5] [--data DIR] [--json FILE]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

PEERS = Path(__file__).resolve().parents[2] / "shared" / "peers"
CHUNKS = 64


def knot_and_rays(data):
    """The knot and its two ray sets, generated into `data` by the peers' scripts if missing."""
    data.mkdir(parents=True, exist_ok=True)
    glb = data / "knot_1m.glb"
    if not glb.exists():
        subprocess.run([sys.executable, PEERS / "gen_mesh.py", "--preset", "1m", "-o", glb], check=True)
    if not (data / "rays_primary.bin").exists():
        subprocess.run([sys.executable, PEERS / "dump_rays.py", "--mesh", glb, "--outdir", data], check=True)
    sys.path.insert(0, str(PEERS))
    from common import load_glb

    vertices, faces = load_glb(str(glb))
    rays = {}
    for name, file in (("primary", "rays_primary.bin"), ("incoherent", "rays_incoherent_knot_1m.bin")):
        floats = np.fromfile(data / file, dtype="<f4", offset=4)
        n = len(floats) // 6
        rays[name] = (floats[: 3 * n].reshape(n, 3), floats[3 * n :].reshape(n, 3))
    return vertices, faces, rays


def chunked(origins, directions):
    edges = np.linspace(0, len(origins), CHUNKS + 1).astype(int)
    return [(origins[a:b], directions[a:b]) for a, b in zip(edges[:-1], edges[1:])]


def peers(vertices, faces):
    """name -> threads -> function(origins, directions) -> hit count."""
    import raio
    import trimesh
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    meshes = {n: raio.Mesh(vertices, faces, threads=n) for n in (1, 2)}
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene, vertices, faces.astype(np.int32))
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))  # commits the BVH
    tri = trimesh.Trimesh(vertices, faces, process=False)
    tri.ray.intersects_first(np.zeros((1, 3)), np.ones((1, 3)))  # builds its scene
    pools = {n: ThreadPoolExecutor(max_workers=n) for n in (1, 2)}

    def raio_cast(n):
        return lambda o, d: int((meshes[n].intersect(o, d)[1] >= 0).sum())

    def in_chunks(n, one):
        def cast(o, d):
            parts = chunked(o, d)
            if n == 1:
                return sum(one(*p) for p in parts)
            return sum(pools[n].map(lambda p: one(*p), parts))

        return cast

    embree_one = lambda o, d: int((scene.run(o, d, output=1)["geomID"] >= 0).sum())
    trimesh_one = lambda o, d: int((tri.ray.intersects_first(o, d) >= 0).sum())
    return {
        "raio.Mesh.intersect": {n: raio_cast(n) for n in (1, 2)},
        "embreex run(output=1)": {n: in_chunks(n, embree_one) for n in (1, 2)},
        f"trimesh default ({type(tri.ray).__module__.split('.')[-1]}) intersects_first": {
            n: in_chunks(n, trimesh_one) for n in (1, 2)
        },
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--data", type=Path, default=Path(tempfile.gettempdir()) / "raio-python-bench")
    ap.add_argument("--json", type=Path)
    a = ap.parse_args()
    vertices, faces, rays = knot_and_rays(a.data)
    casts = peers(vertices, faces)
    times = {(p, r, n): [] for p in casts for r in rays for n in (1, 2)}
    hits = {}
    for _ in range(a.rounds):
        for (peer, ray_set, threads), record in times.items():
            o, d = rays[ray_set]
            start = time.perf_counter()
            hits[(peer, ray_set)] = casts[peer][threads](o, d)
            record.append(time.perf_counter() - start)
    rows = []
    print(f"{len(faces)} triangles, {a.rounds} interleaved rounds, load {os.getloadavg()[0]:.2f}")
    print("| rays | peer | threads | Mrays/s (median) | range | hits |")
    print("|---|---|---:|---:|---:|---:|")
    for (peer, ray_set, threads), record in times.items():
        n = len(rays[ray_set][0])
        rate = n / statistics.median(record) / 1e6
        lo, hi = n / max(record) / 1e6, n / min(record) / 1e6
        rows.append(dict(rays=ray_set, peer=peer, threads=threads, mrays_per_s=rate, range=[lo, hi],
                         hits=hits[(peer, ray_set)], seconds=record))
        print(f"| {ray_set} | {peer} | {threads} | {rate:.2f} | {lo:.2f}–{hi:.2f} | {hits[(peer, ray_set)]} |")
    raio_name, embree_name = list(casts)[:2]
    for ray_set in rays:
        for threads in (1, 2):
            rate = {r["peer"]: r["mrays_per_s"] for r in rows if r["rays"] == ray_set and r["threads"] == threads}
            print(f"raio / embreex, {ray_set}, {threads} thread(s): {rate[raio_name] / rate[embree_name]:.2f}x")
    if a.json:
        a.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
