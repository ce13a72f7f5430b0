#!/usr/bin/env python3
"""Posed vertices, raio against Blender's own glTF importer, for issue 31 (skins and morph targets).

For each file and time: Blender (bpy 5.0.1) imports the file, goes to frame time * fps (the
importer puts t = 0 at frame 0), and the depsgraph-evaluated meshes' vertices are taken in world
space and turned back into glTF's Y-up axes ((x, y, z) in Blender is (x, -z, y) in glTF). raio
writes its posed vertices with `raio bench pose FILE --time T`. The importer splits and merges
vertices differently from raio, so the two point clouds are compared by their symmetric
Hausdorff distance (the largest nearest-neighbour distance either way), relative to the diagonal
of raio's bounding box.

    /work/venv-peers/bin/python benches/pose_peers.py RAIO_BINARY [--data tests/data/pose_peers.json]

prints one line per (file, time) and a Markdown table; with --data it writes what
tests/pose_peers.rs reads: per case the Hausdorff figures and a deterministic subset of
Blender's points (every k-th of the points sorted by x, y, z), so CI needs no Blender.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

CORPUS = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "gltf-corpus", "anim-materials")

# (file under the corpus, times in seconds, edit): skins, then morph targets. An edit changes a
# copy of the file first (see `edited`): "first" keeps only the file's first animation (raio plays
# every animation of a file together, Blender's importer the first), "weights" drops the
# animations and sets the first mesh's morph weights to WEIGHTS.
#
# Blender blends quaternion keys component by component and renormalises, glTF (and raio)
# slerps: the two agree on keys and half-way between them, and drift apart in between where keys
# turn far. The times are chosen on keys or half-way; off them, SimpleSkin at t = 3.1 (keys 0.5 s
# apart) differs by 9.2e-4 of the diagonal and BrainStem at t = 1.3 by 1.5e-4 (docs/animation.md).
CASES = [
    ("SimpleSkin/SimpleSkin.gltf", [0.5, 1.25, 3.25], None),
    ("CesiumMan/CesiumMan.gltf", [0.3, 0.77, 1.5], None),
    ("BrainStem/BrainStem.glb", [0.4, 1.32, 2.9], None),
    ("QuadSkinMultiJointSets/quad_skin.glb", [0.0, 0.5, 1.0], None),
    ("AnimatedMorphCube/AnimatedMorphCube.gltf", [0.4, 1.1, 2.3], None),
    ("MorphStressTest/MorphStressTest.gltf", [0.2, 0.9, 1.7], "first"),
    # Its one key holds the weight at 0: the edit shows the sparse target.
    ("SparseMorphCube/singleBlendshapeCube_sparse.glb", [0.0, 1.0, 2.0], "weights"),
    ("MorphPrimitivesTest/MorphPrimitivesTest.gltf", [0.0, 1.0, 2.0], None),
]

SUBSET = 96
WEIGHTS = [0.75]


def edit_document(document, edit):
    if edit == "first":
        document["animations"] = document["animations"][:1]
    elif edit == "weights":
        document.pop("animations", None)
        document["meshes"][0]["weights"] = WEIGHTS


def edited(path, edit, work):
    """A copy of the file's folder in `work` with the entry file's JSON edited."""
    shutil.rmtree(work, ignore_errors=True)
    shutil.copytree(os.path.dirname(path), work)
    out = os.path.join(work, os.path.basename(path))
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(b"glTF"):
        document = json.loads(data)
        edit_document(document, edit)
        with open(out, "w") as f:
            json.dump(document, f)
        return out
    length = int.from_bytes(data[12:16], "little")
    document = json.loads(data[20 : 20 + length])
    edit_document(document, edit)
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    body = len(text).to_bytes(4, "little") + b"JSON" + text + data[20 + length :]
    with open(out, "wb") as f:
        f.write(data[:8] + (12 + len(body)).to_bytes(4, "little") + body)
    return out


def blender_points(path, times):
    """Blender's evaluated world-space vertices at each time, in glTF axes (run in a child)."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    out = []
    for t in times:
        frame = t * fps
        scene.frame_set(int(frame), subframe=frame - int(frame))
        graph = bpy.context.evaluated_depsgraph_get()
        # The importer draws bones with a shape mesh of its own (an icosphere): not the file's.
        shapes = {
            bone.custom_shape.name
            for obj in scene.objects
            if obj.type == "ARMATURE"
            for bone in obj.pose.bones
            if bone.custom_shape is not None
        }
        points = []
        for obj in scene.objects:
            if obj.type != "MESH" or obj.name in shapes:
                continue
            evaluated = obj.evaluated_get(graph)
            mesh = evaluated.to_mesh()
            world = evaluated.matrix_world
            for v in mesh.vertices:
                p = world @ v.co
                points.append((p.x, p.z, -p.y))
            evaluated.to_mesh_clear()
        out.append(points)
    return out


def raio_points(raio, path, t):
    text = subprocess.run(
        [raio, "bench", "pose", path, "--time", repr(t)], check=True, capture_output=True, text=True
    ).stdout
    return np.array([[float(x) for x in line.split()] for line in text.splitlines()])


def nearest(a, b):
    """For each point of a, the distance to the nearest point of b."""
    out = np.empty(len(a))
    b2 = (b * b).sum(1)
    for start in range(0, len(a), 256):
        chunk = a[start : start + 256]
        d2 = (chunk * chunk).sum(1)[:, None] + b2[None, :] - 2.0 * chunk @ b.T
        out[start : start + 256] = np.sqrt(np.maximum(d2.min(1), 0.0))
    return out


def subset(points):
    order = np.lexsort((points[:, 2], points[:, 1], points[:, 0]))
    step = max(1, len(points) // SUBSET)
    return points[order][::step][:SUBSET]


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "_worker":
        json.dump(blender_points(sys.argv[2], json.loads(sys.argv[3])), sys.stdout)
        return
    parser = argparse.ArgumentParser()
    parser.add_argument("raio")
    parser.add_argument("--data", help="write the test data here (JSON)")
    args = parser.parse_args()
    rows, data = [], []
    only = os.environ.get("POSE_PEERS_ONLY")
    for relative, times, edit in CASES:
        if only and only not in relative:
            continue
        path = os.path.normpath(os.path.join(CORPUS, relative))
        if edit:
            path = edited(path, edit, os.path.join(tempfile.gettempdir(), "pose_peers_edit"))
        worker = subprocess.run(
            [sys.executable, __file__, "_worker", path, json.dumps(times)],
            check=True, capture_output=True, text=True,
        )
        peers = json.loads(worker.stdout[worker.stdout.index("[[") :])
        for t, peer in zip(times, peers):
            peer = np.array(peer)
            ours = raio_points(args.raio, path, t)
            diagonal = float(np.linalg.norm(ours.max(0) - ours.min(0)))
            to_ours, to_peer = nearest(peer, ours).max(), nearest(ours, peer).max()
            relative_distance = max(to_ours, to_peer) / diagonal
            rows.append((relative, t, len(ours), len(peer), relative_distance))
            print(f"{relative} t={t}: raio {len(ours)} vertices, Blender {len(peer)}, "
                  f"max distance / diagonal {relative_distance:.2e}", flush=True)
            data.append({
                "file": relative, "edit": edit, "time": t, "diagonal": diagonal,
                "hausdorff_over_diagonal": relative_distance,
                "blender_points": [[round(float(c), 6) for c in p] for p in subset(peer)],
            })
    print("\n| file | time (s) | raio vertices | Blender vertices | max distance / diagonal |")
    print("|---|---|---|---|---|")
    for relative, t, n, m, r in rows:
        print(f"| {relative.split('/')[-1]} | {t} | {n} | {m} | {r:.1e} |")
    if args.data:
        with open(args.data, "w") as f:
            json.dump({"note": "written by benches/pose_peers.py (Blender 5.0.1's glTF importer)",
                       "cases": data}, f, indent=0)


if __name__ == "__main__":
    main()
