#!/usr/bin/env python3
"""Writes the Cornell boxes that raio's path integrator is checked with against Mitsuba 3 and
Cycles (benches/path_peers.py, tests/data/path_refs/):

    scenes/cornell_point.gltf   one KHR_lights_punctual point light just below the ceiling
    scenes/cornell_area.gltf    no punctual light; a small emissive quad just below the ceiling
    scenes/cornell_glass.gltf   cornell_area with the tall block of rough glass (closed, lifted
                                GLASS_LIFT off the floor so that no two faces coincide)

    python3 scenes/make_cornell.py          (numpy only)

The box is the classic one (Cornell's measured data, 555 units a side) scaled by 1/555 and
turned 180 degrees about +Y so that glTF's camera looks down -Z: the box fills x, y, z in
[0, 1], the back wall is z = 0, the open side z = 1, the red wall x = 0 (left in the image),
the green wall x = 1 (right). The walls are exact unit squares (the measured box's few-unit
irregularities are dropped); the two blocks keep the measured corners. Every face is its own
flat quad (four vertices with the face's normal), walls facing into the box, blocks outwards.

Materials are Lambertian in glTF's terms: metallicFactor 0, roughnessFactor 1,
baseColorFactor = albedo and KHR_materials_specular with specularFactor 0, so the Appendix-B
dielectric layer (1 - s*F)*base/pi + s*F*D*V is exactly base/pi. The walls are doubleSided (no
back face is ever seen, but a renderer that culls or blackens back faces cannot differ); the
emitter is single-sided and faces down (-Y), its radiance emissiveFactor x emissiveStrength.

raio reads a point light's candela I as radiant intensity (radiance f*I*cos/d^2), so a peer
given the same number I in its own radiometric units renders the same image.
"""
import base64
import json
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCALE = 1.0 / 555.0

# Albedos (linear RGB), the usual RGB stand-ins for the Cornell box's measured spectra.
WHITE = (0.73, 0.73, 0.73)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)

# The light: a warm white, the same colour for both versions.
LIGHT_COLOR = (1.0, 0.85, 0.65)
# A tenth of the box below the ceiling's centre: at 0.02 below it, the ceiling right above the
# light is ~600 times as bright as the floor (E = I*h/d^3) in a spot about one pixel wide at
# 64x64, whose fireflies (in every peer) dominated the image mean and the RMSE; at 0.1 the spot
# is ~23 times the floor and spans several pixels.
POINT_POSITION = (0.5, 0.9, 0.5)
POINT_INTENSITY = 1.0  # candela, read as W/sr by raio and given to the peers as such
# The emitter: Cornell's light (130 x 105 units), centred, 1 % of the box below the ceiling.
QUAD_HALF = (65.0 * SCALE, 52.5 * SCALE)
QUAD_Y = 0.99
EMISSIVE_STRENGTH = 75.0  # radiance = LIGHT_COLOR x 75, a power of pi*L*A, about 8 W in green

# The glass block: glTF's KHR_materials_transmission (factor 1) with KHR_materials_volume (a
# refracting medium, no attenuation) and KHR_materials_ior, roughness 0.5 (GGX alpha 0.25).
GLASS_ROUGHNESS = 0.5
GLASS_IOR = 1.5
GLASS_LIFT = 0.002

# Camera: Cornell's (278, 273, -800) looking at the box, 39.3077 degrees vertical field of view.
CAMERA_POSITION = (0.5, 273.0 * SCALE, 1.0 + 800.0 * SCALE)
YFOV_DEG = 39.3077

# The blocks' top faces, in Cornell's coordinates (x, z); heights 165 and 330.
SHORT_TOP = [(130.0, 65.0), (82.0, 225.0), (240.0, 272.0), (290.0, 114.0)]
TALL_TOP = [(423.0, 247.0), (265.0, 296.0), (314.0, 456.0), (472.0, 406.0)]


def cornell_xz(x, z):
    """Cornell's (x, z) to ours: x' = (555 - x)/555, z' = (555 - z)/555 (180 degrees about Y)."""
    return ((555.0 - x) * SCALE, (555.0 - z) * SCALE)


def quad(p0, p1, p2, p3, normal):
    """A flat quad p0..p3 with its normal; the winding is made counter-clockwise about it."""
    p = np.array([p0, p1, p2, p3], dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    if np.dot(np.cross(p[1] - p[0], p[2] - p[0]), n) < 0.0:
        p = p[::-1].copy()
    return p, n


def block(top, height, lift=None):
    """The five visible faces of a block (top and four sides) with outward normals; with `lift`,
    a closed block standing that far above the floor (its bottom face added)."""
    corners = [cornell_xz(x, z) for x, z in top]
    centre = np.mean(np.array(corners), axis=0)
    faces = []
    base = 0.0 if lift is None else lift
    t = [(x, height, z) for x, z in corners]
    faces.append(quad(*t, (0.0, 1.0, 0.0)))
    if lift is not None:
        faces.append(quad(*[(x, base, z) for x, z in corners], (0.0, -1.0, 0.0)))
    for i in range(4):
        a, b = corners[i], corners[(i + 1) % 4]
        edge = np.array([b[0] - a[0], b[1] - a[1]])
        out = np.array([edge[1], -edge[0]])
        mid = (np.array(a) + np.array(b)) / 2.0
        if np.dot(out, mid - centre) < 0.0:
            out = -out
        faces.append(
            quad(
                (a[0], base, a[1]),
                (b[0], base, b[1]),
                (b[0], height, b[1]),
                (a[0], height, a[1]),
                (out[0], 0.0, out[1]),
            )
        )
    return faces


def geometry(glass=False):
    """Faces per material: {'white': [...], 'red': [...], 'green': [...]} of (4x3 points, normal),
    and with `glass` the tall block apart as 'glass'."""
    white = [
        quad((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1), (0, 1, 0)),  # floor
        quad((0, 1, 0), (1, 1, 0), (1, 1, 1), (0, 1, 1), (0, -1, 0)),  # ceiling
        quad((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1)),  # back wall
    ]
    white += block(SHORT_TOP, 165.0 * SCALE)
    red = [quad((0, 0, 0), (0, 1, 0), (0, 1, 1), (0, 0, 1), (1, 0, 0))]  # left wall, x = 0
    green = [quad((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1), (-1, 0, 0))]  # right wall, x = 1
    if glass:
        tall = block(TALL_TOP, 330.0 * SCALE, lift=GLASS_LIFT)
        return {"white": white, "red": red, "green": green, "glass": tall}
    white += block(TALL_TOP, 330.0 * SCALE)
    return {"white": white, "red": red, "green": green}


def emitter_quad():
    """The emissive quad, facing down."""
    hx, hz = QUAD_HALF
    c = (0.5, QUAD_Y, 0.5)
    return [
        quad(
            (c[0] - hx, c[1], c[2] - hz),
            (c[0] + hx, c[1], c[2] - hz),
            (c[0] + hx, c[1], c[2] + hz),
            (c[0] - hx, c[1], c[2] + hz),
            (0.0, -1.0, 0.0),
        )
    ]


def arrays(faces):
    """Positions, normals (float32, 4 per face) and uint16 indices (2 triangles per face)."""
    pos = np.concatenate([p for p, _ in faces]).astype(np.float32)
    nrm = np.concatenate([np.tile(n, (4, 1)) for _, n in faces]).astype(np.float32)
    idx = []
    for f in range(len(faces)):
        b = 4 * f
        idx += [b, b + 1, b + 2, b, b + 2, b + 3]
    return pos, nrm, np.array(idx, dtype=np.uint16)


def lambert(name, albedo):
    return {
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": list(albedo) + [1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 1.0,
        },
        "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}},
        "doubleSided": True,
    }


def rough_glass():
    return {
        "name": "rough glass",
        "pbrMetallicRoughness": {
            "baseColorFactor": [1.0, 1.0, 1.0, 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": GLASS_ROUGHNESS,
        },
        "extensions": {
            "KHR_materials_transmission": {"transmissionFactor": 1.0},
            "KHR_materials_volume": {"thicknessFactor": 330.0 * SCALE},
            "KHR_materials_ior": {"ior": GLASS_IOR},
        },
        "doubleSided": True,
    }


def build(version):
    groups = geometry(glass=version == "glass")
    materials = [lambert("white", WHITE), lambert("red", RED), lambert("green", GREEN)]
    parts = [("white", 0), ("red", 1), ("green", 2)]
    faces = {k: v for k, v in groups.items()}
    used = ["KHR_materials_specular"]
    if version in ("area", "glass"):
        faces["light"] = emitter_quad()
        materials.append(
            {
                "name": "light",
                "pbrMetallicRoughness": {
                    "baseColorFactor": [0.0, 0.0, 0.0, 1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 1.0,
                },
                "emissiveFactor": list(LIGHT_COLOR),
                "extensions": {
                    "KHR_materials_specular": {"specularFactor": 0.0},
                    "KHR_materials_emissive_strength": {"emissiveStrength": EMISSIVE_STRENGTH},
                },
                "doubleSided": False,
            }
        )
        parts.append(("light", 3))
        used.append("KHR_materials_emissive_strength")
    if version == "glass":
        materials.append(rough_glass())
        parts.append(("glass", 4))
        used += ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_ior"]

    blob = bytearray()
    views, accessors, primitives = [], [], []

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        return len(views) - 1

    for name, material in parts:
        pos, nrm, idx = arrays(faces[name])
        vp = add_view(pos.tobytes(), 34962)
        accessors.append(
            {
                "bufferView": vp,
                "componentType": 5126,
                "count": len(pos),
                "type": "VEC3",
                "min": pos.min(axis=0).tolist(),
                "max": pos.max(axis=0).tolist(),
            }
        )
        vn = add_view(nrm.tobytes(), 34962)
        accessors.append({"bufferView": vn, "componentType": 5126, "count": len(nrm), "type": "VEC3"})
        vi = add_view(idx.tobytes(), 34963)
        accessors.append({"bufferView": vi, "componentType": 5123, "count": len(idx), "type": "SCALAR"})
        a = len(accessors)
        primitives.append(
            {"attributes": {"POSITION": a - 3, "NORMAL": a - 2}, "indices": a - 1, "material": material}
        )

    nodes = [
        {"name": "box", "mesh": 0},
        {"name": "camera", "camera": 0, "translation": list(CAMERA_POSITION)},
    ]
    doc = {
        "asset": {"version": "2.0", "generator": "raio scenes/make_cornell.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": nodes,
        "cameras": [
            {
                "type": "perspective",
                "perspective": {
                    "yfov": float(np.radians(YFOV_DEG)),
                    "aspectRatio": 1.0,
                    "znear": 0.01,
                    "zfar": 100.0,
                },
            }
        ],
        "meshes": [{"name": "cornell", "primitives": primitives}],
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [
            {
                "byteLength": len(blob),
                "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode(),
            }
        ],
    }
    if version == "point":
        used.append("KHR_lights_punctual")
        doc["extensions"] = {
            "KHR_lights_punctual": {
                "lights": [
                    {
                        "name": "point",
                        "type": "point",
                        "color": list(LIGHT_COLOR),
                        "intensity": POINT_INTENSITY,
                    }
                ]
            }
        }
        nodes.append(
            {
                "name": "light",
                "translation": list(POINT_POSITION),
                "extensions": {"KHR_lights_punctual": {"light": 0}},
            }
        )
        doc["scenes"][0]["nodes"].append(2)
    doc["extensionsUsed"] = used
    return doc


def main():
    for version in ("point", "area", "glass"):
        path = os.path.join(HERE, f"cornell_{version}.gltf")
        text = json.dumps(build(version), indent=1) + "\n"
        with open(path, "w") as f:
            f.write(text)
        print(f"{path}: {len(text)} bytes")


if __name__ == "__main__":
    main()
