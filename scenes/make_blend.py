#!/usr/bin/env python3
"""Writes scenes/blend_shade.gltf, the scene on which path mode's shadow rays through alpha BLEND
surfaces are checked and timed (tests/blend_shadow.rs, docs/path.md):

    python3 scenes/make_blend.py          (numpy only)

A white Lambert floor and back wall, a BLEND icosphere (alpha 0.5, its 1280 triangles sharing
edges and vertices, so that shadow rays through it meet a surface twice at once) standing above
the floor, and a BLEND pane (alpha 0.3, two triangles sharing a diagonal) above the sphere, lit
by one point light above both: the floor's shadow rays pass the pane, the sphere or both.
"""
import base64
import json
import math
import os

import numpy as np

from make_cornell import lambert

HERE = os.path.dirname(os.path.abspath(__file__))

SPHERE = {"center": (0.0, 1.1, 0.0), "radius": 0.6, "subdivisions": 3, "alpha": 0.5,
          "color": (0.9, 0.45, 0.15)}
PANE = {"y": 2.3, "half": 1.2, "alpha": 0.3, "color": (0.2, 0.5, 0.9)}
LIGHT = {"position": (0.6, 4.0, 0.4), "intensity": 40.0}
CAMERA = {"position": (0.0, 3.0, 6.5), "pitch_deg": -18.0, "yfov_deg": 40.0, "aspect": 16 / 9}
FLOOR_HALF, WALL_Z, WALL_TOP = 4.0, -2.5, 4.0


def icosphere(subdivisions):
    """Unit icosphere: shared vertices (float64, n x 3) and triangles (counter-clockwise from
    outside), each subdivision splitting every triangle into four at its edge midpoints."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [np.array(v, dtype=np.float64) / np.linalg.norm(v) for v in verts]
    tris = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
            (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
            (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        midpoint = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = verts[a] + verts[b]
                verts.append(m / np.linalg.norm(m))
                midpoint[key] = len(verts) - 1
            return midpoint[key]

        finer = []
        for a, b, c in tris:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = finer
    return np.array(verts), tris


def rectangle(corners):
    """Four corners (counter-clockwise from the side they face) as two triangles sharing the
    diagonal from the first to the third."""
    return np.array(corners, dtype=np.float64), [(0, 1, 2), (0, 2, 3)]


def blend(name, color, alpha):
    return {
        "name": name,
        "alphaMode": "BLEND",
        "pbrMetallicRoughness": {"baseColorFactor": list(color) + [alpha], "metallicFactor": 0.0,
                                 "roughnessFactor": 0.6},
        "doubleSided": True,
    }


def parts():
    """(positions, triangles, material index) of each mesh, and the materials."""
    unit, tris = icosphere(SPHERE["subdivisions"])
    sphere = np.array(SPHERE["center"]) + SPHERE["radius"] * unit
    f, h, y = FLOOR_HALF, PANE["half"], PANE["y"]
    floor = rectangle([(-f, 0, f), (f, 0, f), (f, 0, -f), (-f, 0, -f)])
    wall = rectangle([(-f, 0, WALL_Z), (f, 0, WALL_Z), (f, WALL_TOP, WALL_Z), (-f, WALL_TOP, WALL_Z)])
    pane = rectangle([(-h, y, h), (h, y, h), (h, y, -h), (-h, y, -h)])
    materials = [lambert("white", (0.75, 0.75, 0.72)), blend("sphere", SPHERE["color"], SPHERE["alpha"]),
                 blend("pane", PANE["color"], PANE["alpha"])]
    return [(*floor, 0), (*wall, 0), (sphere, tris, 1), (*pane, 2)], materials


def build():
    meshes, materials = parts()
    blob, views, accessors, gltf_meshes = bytearray(), [], [], []
    for positions, tris, material in meshes:
        pos = positions.astype(np.float32)
        idx = np.array(tris, dtype=np.uint16).ravel()
        for data, target in ((pos.tobytes(), 34962), (idx.tobytes(), 34963)):
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                          "target": target})
            blob.extend(data)
            blob.extend(b"\0" * (-len(blob) % 4))
        accessors.append({"bufferView": len(views) - 2, "componentType": 5126, "count": len(pos),
                          "type": "VEC3", "min": pos.min(axis=0).tolist(),
                          "max": pos.max(axis=0).tolist()})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5123, "count": len(idx),
                          "type": "SCALAR"})
        gltf_meshes.append({"primitives": [{"attributes": {"POSITION": len(accessors) - 2},
                                            "indices": len(accessors) - 1, "material": material}]})
    half = math.radians(CAMERA["pitch_deg"]) / 2.0
    nodes = [{"mesh": m} for m in range(len(gltf_meshes))]
    nodes.append({"camera": 0, "translation": list(CAMERA["position"]),
                  "rotation": [math.sin(half), 0.0, 0.0, math.cos(half)]})
    nodes.append({"translation": list(LIGHT["position"]), "extensions": {"KHR_lights_punctual": {"light": 0}}})
    return {
        "asset": {"version": "2.0", "generator": "raio scenes/make_blend.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_specular"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 1.0, 1.0], "intensity": LIGHT["intensity"]}]}},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {
            "yfov": math.radians(CAMERA["yfov_deg"]), "aspectRatio": CAMERA["aspect"], "znear": 0.01,
            "zfar": 100.0}}],
        "meshes": gltf_meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
    }


def main():
    path = os.path.join(HERE, "blend_shade.gltf")
    text = json.dumps(build(), indent=1) + "\n"
    with open(path, "w") as f:
        f.write(text)
    print(f"{path}: {len(text)} bytes")


if __name__ == "__main__":
    main()
