#!/usr/bin/env python3
"""Renders raio's path-tracing scenes with the peers, Mitsuba 3 and Blender Cycles, for issue 27.

Scenes (the same geometry, camera, materials and light in every renderer):
  cornell_point   scenes/cornell_point.gltf (scenes/make_cornell.py): Lambertian box, one point light
  cornell_area    scenes/cornell_area.gltf: the same box lit by a small one-sided emissive quad
  suzanne_sky     ../shared/scenes/khronos/Suzanne (CC0) with a camera added, lit by scenes/sky.hdr

Modes:
  refs          the test references in tests/data/path_refs/ (Mitsuba path and Cycles path at
                --refs-spp, Mitsuba direct-only, per Cornell scene) and their README.md
  equal-error   per scene and peer: a --spp render (timed) and a long own reference at --ref-spp,
                RMSE between them; JSON to --json
  check         direct-only (one bounce) and full path means per channel, Mitsuba against Cycles
                (and raio with --raio): the check of the unit conversions; JSON to --json
  envcheck      the environment map's orientation: each renderer looks at sky.hdr's sun through a
                narrow camera (and at three wrong candidates) and reports the radiance it sees

Setup (once): python3 -m venv /work/venv-peers && /work/venv-peers/bin/pip install numpy mitsuba
bpy==5.0.1; llvm_ad_rgb needs Debian's libllvm19 (apt-get install libllvm19), found through
DRJIT_LIBLLVM_PATH (set here by default to /lib/x86_64-linux-gnu/libLLVM.so.19.1 when it exists;
Debian's LLVM 15 and 16 abort in the JIT on 'fminimum', 14 is refused as too old).

    nice -n 10 /work/venv-peers/bin/python benches/path_peers.py refs
    nice -n 10 /work/venv-peers/bin/python benches/path_peers.py equal-error --reps 3 --json /tmp/path_peers.json
    /work/venv-peers/bin/python benches/path_peers.py check --raio /tmp/raio_before --json /tmp/check.json
    /work/venv-peers/bin/python benches/path_peers.py equal-error --raio target/release/raio \
        --raio-arg=--integrator --raio-arg=path --work /tmp/pp_ee --reuse-refs --json /tmp/pp.json

Each render runs in its own child process (`_worker`), so Mitsuba and Blender never share one, and
its time is the render call alone: scene loading and the glTF import are outside it; Mitsuba's
LLVM variant first renders once to compile its kernels (warmup_s), untimed; Cycles' time is its
render call minus that of a 1-spp render of the same scene (its per-render scene sync, BVH and
texture loading; both figures are in the JSON). raio is timed by the wall clock of its process. Images are linear float RGB OpenEXR (read and written with
Mitsuba's Bitmap). See tests/data/path_refs/README.md for the conventions, conversions and
approximations.
"""
import argparse
import base64
import json
import math
import os
import platform
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared"))
if not os.path.isdir(os.path.join(SHARED, "scenes")):
    SHARED = "/work/shared"
SKY = os.path.join(ROOT, "scenes", "sky.hdr")
SUZANNE = os.path.join(SHARED, "scenes", "khronos", "Suzanne", "glTF", "Suzanne.gltf")
REFS = os.path.join(ROOT, "tests", "data", "path_refs")
LLVM19 = "/lib/x86_64-linux-gnu/libLLVM.so.19.1"
ENV_UPSAMPLE = 8  # nearest-neighbour upsampling of sky.hdr for the peers (raio looks up nearest)
CORNELL = ("cornell_point", "cornell_area", "cornell_glass")

# --------------------------------------------------------------------------------------------
# glTF reading (numpy only): world-space triangles per primitive, the camera, the point lights.
# --------------------------------------------------------------------------------------------

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_gltf(path):
    """The JSON document and its buffers (bytes) of a .gltf (data: or file URIs) or .glb."""
    base = os.path.dirname(os.path.abspath(path))
    with open(path, "rb") as f:
        raw = f.read()
    bin_chunk = None
    if raw[:4] == b"glTF":
        length = struct.unpack_from("<I", raw, 12)[0]
        doc = json.loads(raw[20 : 20 + length])
        off = 20 + length
        if off < len(raw):
            blen = struct.unpack_from("<I", raw, off)[0]
            bin_chunk = raw[off + 8 : off + 8 + blen]
    else:
        doc = json.loads(raw)
    buffers = []
    for b in doc.get("buffers", []):
        uri = b.get("uri")
        if uri is None:
            buffers.append(bin_chunk)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(base, uri), "rb") as f:
                buffers.append(f.read())
    return doc, buffers, base


def accessor(doc, buffers, index):
    a = doc["accessors"][index]
    if "sparse" in a:
        raise SystemExit("sparse accessors are not supported by this script")
    dtype = np.dtype(COMPONENTS[a["componentType"]])
    width = WIDTHS[a["type"]]
    count = a["count"]
    view = doc["bufferViews"][a["bufferView"]]
    data = buffers[view["buffer"]]
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    stride = view.get("byteStride", dtype.itemsize * width)
    rows = np.ndarray((count, width), dtype=dtype, buffer=data, offset=start, strides=(stride, dtype.itemsize))
    out = np.array(rows)
    if a.get("normalized") and dtype.kind in "iu":
        out = np.maximum(out / float(np.iinfo(dtype).max), -1.0)
    return out


def quat_matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def local_matrix(node):
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    s = np.diag(node.get("scale", [1.0, 1.0, 1.0]))
    m[:3, :3] = quat_matrix(node.get("rotation", [0.0, 0.0, 0.0, 1.0])) @ s
    m[:3, 3] = node.get("translation", [0.0, 0.0, 0.0])
    return m


def flatten(path):
    """Everything a peer needs from a glTF file, in world space."""
    doc, buffers, base = read_gltf(path)
    scene = doc.get("scenes", [{}])[doc.get("scene", 0)]
    prims, cameras, lights = [], [], []
    light_defs = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])

    def visit(i, parent):
        node = doc["nodes"][i]
        world = parent @ local_matrix(node)
        if "mesh" in node:
            normal_matrix = np.linalg.inv(world[:3, :3]).T
            for p in doc["meshes"][node["mesh"]]["primitives"]:
                if p.get("mode", 4) != 4:
                    continue
                pos = accessor(doc, buffers, p["attributes"]["POSITION"]).astype(np.float64)
                pos = pos @ world[:3, :3].T + world[:3, 3]
                nrm = None
                if "NORMAL" in p["attributes"]:
                    nrm = accessor(doc, buffers, p["attributes"]["NORMAL"]).astype(np.float64) @ normal_matrix.T
                    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-30)
                uv = None
                if "TEXCOORD_0" in p["attributes"]:
                    uv = accessor(doc, buffers, p["attributes"]["TEXCOORD_0"]).astype(np.float64)
                if "indices" in p:
                    idx = accessor(doc, buffers, p["indices"]).reshape(-1).astype(np.int64)
                else:
                    idx = np.arange(len(pos))
                faces = idx.reshape(-1, 3)
                if np.linalg.det(world[:3, :3]) < 0:
                    faces = faces[:, ::-1]
                prims.append({"pos": pos, "nrm": nrm, "uv": uv, "faces": faces, "material": p.get("material")})
        if "camera" in node:
            cam = doc["cameras"][node["camera"]]
            if cam["type"] != "perspective":
                raise SystemExit("only perspective cameras are supported by this script")
            cameras.append({"world": world, "yfov": cam["perspective"]["yfov"], "aspect": cam["perspective"].get("aspectRatio")})
        ext = node.get("extensions", {}).get("KHR_lights_punctual")
        if ext is not None:
            light = light_defs[ext["light"]]
            if light["type"] != "point":
                raise SystemExit("only point lights are supported by this script")
            color = np.array(light.get("color", [1.0, 1.0, 1.0]))
            lights.append({"position": world[:3, 3].copy(), "intensity": color * light.get("intensity", 1.0)})
        for c in node.get("children", []):
            visit(c, world)

    for i in scene.get("nodes", []):
        visit(i, np.eye(4))
    return {"doc": doc, "base": base, "prims": prims, "cameras": cameras, "lights": lights}


def camera_frame(cam):
    """Origin, target and up of a glTF camera (which looks down its -Z with +Y up)."""
    w = cam["world"]
    origin = w[:3, 3]
    forward = -w[:3, 2] / np.linalg.norm(w[:3, 2])
    up = w[:3, 1] / np.linalg.norm(w[:3, 1])
    return origin, origin + forward, up


# --------------------------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------------------------


def look_at_quaternion(eye, target, up=(0.0, 1.0, 0.0)):
    """The glTF node rotation (x, y, z, w) of a camera at eye looking at target."""
    f = np.asarray(target, float) - np.asarray(eye, float)
    f /= np.linalg.norm(f)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    m = np.column_stack([r, u, -f])
    t = np.trace(m)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    i = int(np.argmax(np.diag(m)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = math.sqrt(1.0 + m[i, i] - m[j, j] - m[k, k]) * 2
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    q[3] = (m[k, j] - m[j, k]) / s
    return q


def suzanne_scene(work):
    """Suzanne.gltf (CC0) as found, with three nodes added: a root turning it half a turn about +Y
    so that its face looks towards -Z and sky.hdr's sun (azimuth 40 degrees from -Z, elevation
    35) lights it from the front; a camera facing it from 17 degrees above; and a point light of
    intensity 0, so that no renderer adds a light of its own (raio gives a file without lights
    its default light): the sky lights it alone. Written to work/ beside links to the original
    .bin and textures (nothing is copied into the repository)."""
    src = os.path.dirname(SUZANNE)
    out = os.path.join(work, "suzanne")
    os.makedirs(out, exist_ok=True)
    for name in os.listdir(src):
        if not name.endswith(".gltf") and not os.path.exists(os.path.join(out, name)):
            os.symlink(os.path.join(src, name), os.path.join(out, name))
    with open(SUZANNE) as f:
        doc = json.load(f)
    flat = flatten(SUZANNE)
    pts = np.concatenate([p["pos"] for p in flat["prims"]])
    pts = pts * [-1.0, 1.0, -1.0]  # after the half turn
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    radius = np.linalg.norm(hi - lo) / 2
    yfov = math.radians(40.0)
    dist = radius / math.sin(yfov / 2) * 0.85
    el = math.radians(17.0)
    eye = centre + dist * np.array([0.0, math.sin(el), -math.cos(el)])
    sc = doc["scenes"][doc.get("scene", 0)]
    n = len(doc["nodes"])
    doc["nodes"].append({"name": "turn", "rotation": [0.0, 1.0, 0.0, 0.0], "children": sc["nodes"]})
    doc["nodes"].append({"name": "camera", "camera": len(doc.get("cameras", [])), "translation": eye.tolist(), "rotation": look_at_quaternion(eye, centre)})
    doc.setdefault("cameras", []).append({"type": "perspective", "perspective": {"yfov": yfov, "aspectRatio": 1.0, "znear": 0.01, "zfar": 1000.0}})
    doc["nodes"].append({"name": "no_light", "translation": (centre + [0.0, 100.0 * radius, 0.0]).tolist(), "extensions": {"KHR_lights_punctual": {"light": 0}}})
    doc.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": [{"name": "none", "type": "point", "intensity": 0.0}]}
    doc.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    sc["nodes"] = [n, n + 1, n + 2]
    path = os.path.join(out, "suzanne_sky.gltf")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
    return path


def scene_path(name, work):
    if name in CORNELL:
        return os.path.join(ROOT, "scenes", name + ".gltf")
    if name == "suzanne_sky":
        return suzanne_scene(work)
    raise SystemExit(f"unknown scene {name}")


def scene_env(name):
    return SKY if name == "suzanne_sky" else None


def upsampled_sky(work):
    """sky.hdr upsampled ENV_UPSAMPLE times by nearest neighbour as float EXR: the peers filter
    their maps bilinearly (Mitsuba's envmap cannot do otherwise), raio looks up the nearest
    texel; on the upsampled map the two agree except within 1/16 of a texel of its edges."""
    out = os.path.join(work, f"sky_x{ENV_UPSAMPLE}.exr")
    if not os.path.exists(out):
        img = read_image(SKY)
        big = np.repeat(np.repeat(img, ENV_UPSAMPLE, axis=0), ENV_UPSAMPLE, axis=1)
        write_image(out, big)
    return out


# --------------------------------------------------------------------------------------------
# Images (Mitsuba's Bitmap reads and writes OpenEXR and Radiance HDR)
# --------------------------------------------------------------------------------------------

_mi_io = None


def _mitsuba_io():
    global _mi_io
    if _mi_io is None:
        import mitsuba as mi

        if mi.variant() is None:
            mi.set_variant("scalar_rgb")
        _mi_io = mi
    return _mi_io


def read_image(path):
    mi = _mitsuba_io()
    bmp = mi.Bitmap(path)
    arr = np.array(bmp, copy=True).astype(np.float64)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.shape[2] == 1:
        arr = np.repeat(arr, 3, axis=2)
    return arr[:, :, :3]


def write_image(path, arr):
    mi = _mitsuba_io()
    bmp = mi.Bitmap(np.ascontiguousarray(arr, dtype=np.float32), mi.Bitmap.PixelFormat.RGB)
    bmp.write(path)


def channel_means(img):
    return [float(v) for v in img.reshape(-1, 3).mean(axis=0)]


def rmse(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)))


def bright_mask(ref, threshold=5.0):
    """Pixels away from the brightest: those whose reference exceeds `threshold` in some channel,
    grown by one pixel, are left out. In cornell_area that is the emitter seen directly (radiance
    75) and its edge pixels, whose variance is pixel coverage, not light transport, and dominates
    the whole image's RMSE at 256 spp with independent samples; in cornell_point, the ceiling's
    hot spot right above the light (up to ~23)."""
    hot = ref.max(axis=2) > threshold
    grown = hot.copy()
    grown[1:] |= hot[:-1]
    grown[:-1] |= hot[1:]
    grown[:, 1:] |= hot[:, :-1]
    grown[:, :-1] |= hot[:, 1:]
    grown[1:, 1:] |= hot[:-1, :-1]
    grown[:-1, :-1] |= hot[1:, 1:]
    grown[1:, :-1] |= hot[:-1, 1:]
    grown[:-1, 1:] |= hot[1:, :-1]
    return ~grown


def rmse_masked(a, b, mask):
    return float(np.sqrt(np.mean((a[mask] - b[mask]) ** 2)))


def block_median_rel(a, b, block=8):
    """Median over block x block pixel blocks (and channels) of |mean_a - mean_b| / mean_b, blocks
    whose mean_b is below 1e-3 left out: the issue's 8x8-block criterion."""
    h, w = (a.shape[0] // block) * block, (a.shape[1] // block) * block

    def blocks(x):
        return x[:h, :w].reshape(h // block, block, w // block, block, 3).mean(axis=(1, 3))

    ba, bb = blocks(a), blocks(b)
    ok = bb > 1e-3
    return float(np.median(np.abs(ba[ok] - bb[ok]) / bb[ok]))


# --------------------------------------------------------------------------------------------
# Workers (run in a child process: `path_peers.py _worker JSON`)
# --------------------------------------------------------------------------------------------


def write_ply(path, pos, nrm, uv, faces):
    cols = [pos.astype(np.float32)]
    header = ["ply", "format binary_little_endian 1.0", f"element vertex {len(pos)}", "property float x", "property float y", "property float z"]
    if nrm is not None:
        cols.append(nrm.astype(np.float32))
        header += ["property float nx", "property float ny", "property float nz"]
    if uv is not None:
        cols.append(uv.astype(np.float32))
        header += ["property float u", "property float v"]
    header += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    verts = np.concatenate(cols, axis=1).astype("<f4")
    tri = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    tri["n"] = 3
    tri["i"] = faces
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode())
        f.write(verts.tobytes())
        f.write(tri.tobytes())


def mitsuba_material(mi, flat, index, work, k):
    """A glTF material as a Mitsuba BSDF, and its emitted radiance (or None).

    Lambertian (metallic 0, roughness 1, specularFactor 0, no textures): `diffuse`, exact.
    Anything else: `principled` with base colour (sRGB texture x factor), roughness (G) and metallic
    (B) of the metallicRoughness texture x factors, specular 0.5 (F0 = 0.04, ior 1.5) x
    specularFactor; an approximation of Appendix B (Disney diffuse and GGX, not Lambert + the
    spec's Fresnel mix). doubleSided wraps it in `twosided`."""
    doc = flat["doc"]
    if index is None:
        m = {}
    else:
        m = doc["materials"][index]
    pbr = m.get("pbrMetallicRoughness", {})
    ext = m.get("extensions", {})
    base = np.array(pbr.get("baseColorFactor", [1, 1, 1, 1])[:3], dtype=float)
    metallic = pbr.get("metallicFactor", 1.0)
    rough = pbr.get("roughnessFactor", 1.0)
    spec = ext.get("KHR_materials_specular", {}).get("specularFactor", 1.0)
    textured = "baseColorTexture" in pbr or "metallicRoughnessTexture" in pbr
    if "KHR_materials_transmission" in ext:
        return glass_material(m, base, metallic, rough, textured), None
    if metallic == 0.0 and rough == 1.0 and spec == 0.0 and not textured:
        bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": base.tolist()}}
    else:
        bsdf = {"type": "principled", "specular": 0.5 * spec, "spec_tint": 0.0, "anisotropic": 0.0, "sheen": 0.0, "clearcoat": 0.0}
        if "baseColorTexture" in pbr:
            if not np.allclose(base, 1.0):
                raise SystemExit("baseColorFactor times a texture is not supported by this script")
            # An 8-bit PNG read with raw = False is decoded from sRGB to linear, as glTF says.
            img = image_path(flat, pbr["baseColorTexture"]["index"])
            bsdf["base_color"] = {"type": "bitmap", "filename": img, "raw": False}
        else:
            bsdf["base_color"] = {"type": "rgb", "value": base.tolist()}
        if "metallicRoughnessTexture" in pbr:
            img = image_path(flat, pbr["metallicRoughnessTexture"]["index"])
            bmp = mi.Bitmap(img)
            arr = np.array(bmp.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False), copy=True)
            for name, ch, factor in (("roughness", 1, rough), ("metallic", 2, metallic)):
                out = os.path.join(work, f"mat{k}_{name}.exr")
                mono = np.ascontiguousarray(arr[:, :, ch : ch + 1] * factor, dtype=np.float32)
                mi.Bitmap(mono, mi.Bitmap.PixelFormat.Y).write(out)
                bsdf[name] = {"type": "bitmap", "filename": out, "raw": True}
        else:
            bsdf["roughness"] = rough
            bsdf["metallic"] = metallic
    if m.get("doubleSided", False):
        bsdf = {"type": "twosided", "bsdf": bsdf}
    emissive = np.array(m.get("emissiveFactor", [0, 0, 0]), dtype=float)
    emissive *= ext.get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
    if "emissiveTexture" in m:
        raise SystemExit("emissive textures are not supported by this script")
    return bsdf, (emissive.tolist() if emissive.max() > 0 else None)


def glass_material(m, base, metallic, rough, textured):
    """KHR_materials_transmission (factor 1, metallic 0, untextured) with KHR_materials_volume as
    Mitsuba's `roughdielectric` (GGX of alpha = roughness^2, visible normals, separable Smith
    masking: what raio's rough glass is) or `dielectric` at roughness <= 0.05 (raio's smooth
    limit); int_ior = KHR_materials_ior (1.5 by default), ext_ior 1; baseColor as the
    transmittance. Thin walls (no volume) have no Mitsuba counterpart here."""
    ext = m["extensions"]
    factor = ext["KHR_materials_transmission"].get("transmissionFactor", 0.0)
    if factor != 1.0 or metallic != 0.0 or textured or "KHR_materials_volume" not in ext:
        raise SystemExit("only untextured, fully transmitting dielectric volumes are supported by this script")
    ior = ext.get("KHR_materials_ior", {}).get("ior", 1.5)
    bsdf = {"type": "dielectric", "int_ior": ior, "ext_ior": 1.0}
    if rough > 0.05:
        bsdf = {**bsdf, "type": "roughdielectric", "distribution": "ggx", "alpha": rough * rough, "sample_visible": True}
    if not np.allclose(base, 1.0):
        bsdf["specular_transmittance"] = {"type": "rgb", "value": base.tolist()}
    return bsdf


def image_path(flat, texture_index):
    doc = flat["doc"]
    src = doc["textures"][texture_index]["source"]
    uri = doc["images"][src]["uri"]
    return os.path.join(flat["base"], uri)


def mitsuba_worker(job):
    variant = job["variant"]
    if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM19):
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM19
    import drjit as dr
    import mitsuba as mi

    mi.set_variant(variant)
    dr.set_thread_count(job["threads"])
    t_load = time.perf_counter()
    work = job["work"]
    flat = flatten(job["scene"])
    scene = {"type": "scene"}
    for k, p in enumerate(flat["prims"]):
        ply = os.path.join(work, f"mesh{k}.ply")
        write_ply(ply, p["pos"], p["nrm"], p["uv"], p["faces"])
        bsdf, emission = mitsuba_material(mi, flat, p["material"], work, k)
        shape = {"type": "ply", "filename": ply, "bsdf": bsdf, "face_normals": p["nrm"] is None}
        if emission is not None:
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": emission}}
        scene[f"mesh{k}"] = shape
    for k, l in enumerate(flat["lights"]):
        if np.max(l["intensity"]) > 0:
            scene[f"light{k}"] = {"type": "point", "position": l["position"].tolist(), "intensity": {"type": "rgb", "value": l["intensity"].tolist()}}
    if job.get("env"):
        # raio: u = atan2(x, -z)/2pi + 1/2 (the centre column looks down -Z); Mitsuba's envmap:
        # u = atan2(x, -z)/2pi (its left edge looks down -Z); half a turn about +Y maps one onto
        # the other (checked by `envcheck`).
        scene["env"] = {"type": "envmap", "filename": job["env"], "to_world": mi.ScalarTransform4f().rotate([0, 1, 0], 180.0)}
    cam = flat["cameras"][job.get("camera", 0)] if "camera_override" not in job else job["camera_override"]
    if isinstance(cam, dict) and "world" in cam:
        origin, target, up = camera_frame(cam)
        yfov = cam["yfov"]
    else:
        origin, target, up, yfov = (np.array(cam[0]), np.array(cam[1]), np.array(cam[2]), cam[3])
    scene["sensor"] = {
        "type": "perspective",
        "fov": math.degrees(yfov),
        "fov_axis": "y",
        "near_clip": 1e-3,
        "to_world": mi.ScalarTransform4f().look_at(origin=origin.tolist(), target=target.tolist(), up=up.tolist()),
        "film": {"type": "hdrfilm", "width": job["width"], "height": job["height"], "rfilter": {"type": "box"}, "pixel_format": "rgb", "component_format": "float32"},
        "sampler": {"type": job.get("sampler", "independent"), "sample_count": job["spp"]},
    }
    depth = job["max_depth"]
    scene["integrator"] = {"type": "path", "max_depth": depth}
    s = mi.load_dict(scene)
    load_s = time.perf_counter() - t_load
    # Passes of at most `chunk` spp, seeded apart, averaged: the LLVM variant's wavefront holds
    # width x height x spp lanes at once.
    total = job["spp"]
    chunk = min(total, job.get("chunk", total))
    passes = (total + chunk - 1) // chunk
    acc = None
    compile_s = 0.0
    if job.get("warmup"):
        tw = time.perf_counter()
        img = mi.render(s, spp=chunk, seed=10**6)
        np.array(img)
        compile_s = time.perf_counter() - tw
    t0 = time.perf_counter()
    done = 0
    for i in range(passes):
        n = min(chunk, total - done)
        img = np.array(mi.render(s, spp=n, seed=job.get("seed", 0) * 100003 + i), dtype=np.float64)
        acc = img * n if acc is None else acc + img * n
        done += n
    render_s = time.perf_counter() - t0
    # Writing an EXR through Bitmap hangs in a pool of one thread (Mitsuba 3.9.1, scalar_rgb,
    # --threads 1): give the pool its default size back first.
    dr.set_thread_count(max(os.cpu_count() or 2, 2))
    write_image(job["out"], acc / total)
    return {"load_s": load_s, "render_s": render_s, "warmup_s": compile_s, "passes": passes, "version": mi.__version__, "variant": variant, "llvm": os.environ.get("DRJIT_LIBLLVM_PATH") if variant.startswith("llvm") else None}


def cycles_worker(job):
    import bpy

    t_load = time.perf_counter()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    if job.get("scene"):
        # Blender's own glTF importer. COMPAT: a point light of I candela becomes 4*pi*I W
        # (SPEC would divide by 683 lm/W, reading the candela as photometric); Cycles gives a
        # point light of P W the radiant intensity P/(4 pi) W/sr, so COMPAT hands Cycles I W/sr,
        # which is what raio and Mitsuba use (verified by `check` on direct-only renders).
        bpy.ops.import_scene.gltf(filepath=job["scene"], export_import_convert_lighting_mode=job.get("lighting_mode", "COMPAT"))
    cams = [o for o in sc.objects if o.type == "CAMERA"]
    if job.get("camera_override"):
        origin, target, up, yfov = job["camera_override"]
        cam_data = bpy.data.cameras.new("check")
        cam = bpy.data.objects.new("check", cam_data)
        sc.collection.objects.link(cam)
        import mathutils

        # glTF (x, y, z) is Blender (x, -z, y)
        def b(v):
            return mathutils.Vector((v[0], -v[2], v[1]))

        d = b(np.array(target) - np.array(origin))
        cam.location = b(origin)
        cam.rotation_euler = d.to_track_quat("-Z", "Y").to_euler()
        cam_data.sensor_fit = "VERTICAL"
        cam_data.angle_y = yfov
        sc.camera = cam
    else:
        sc.camera = cams[job.get("camera", 0)]
    notes = []
    for light in bpy.data.lights:
        if light.type == "POINT" and light.shadow_soft_size != 0.0:
            notes.append(f"point light {light.name}: radius {light.shadow_soft_size} -> 0 (glTF lights are punctual)")
            light.shadow_soft_size = 0.0
    for mat in bpy.data.materials:
        if not mat.use_nodes:
            continue
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        for p in [n for n in nodes if n.bl_idname == "ShaderNodeBsdfPrincipled"]:
            if p.inputs["Transmission Weight"].default_value > 0.0 and p.distribution != "GGX":
                # Single-scattering GGX, as raio's and Mitsuba's rough glass (Blender's default,
                # multiple-scattering GGX, keeps the energy that single scattering loses).
                p.distribution = "GGX"
                notes.append(f"material {mat.name}: Principled distribution GGX (was multiscatter)")
            strength = p.inputs["Emission Strength"]
            if strength.is_linked or strength.default_value == 0.0 or mat.use_backface_culling is False or job.get("two_sided_emission"):
                continue
            # A single-sided glTF emitter (doubleSided false: the importer sets backface culling,
            # which only the viewport honours) emits on its front alone, as in Mitsuba and raio;
            # Cycles' emission is two-sided, so its strength is multiplied by 1 - Backfacing.
            geo = nodes.new("ShaderNodeNewGeometry")
            inv = nodes.new("ShaderNodeMath")
            inv.operation = "SUBTRACT"
            inv.inputs[0].default_value = 1.0
            links.new(geo.outputs["Backfacing"], inv.inputs[1])
            mul = nodes.new("ShaderNodeMath")
            mul.operation = "MULTIPLY"
            mul.inputs[1].default_value = strength.default_value
            links.new(inv.outputs[0], mul.inputs[0])
            links.new(mul.outputs[0], strength)
            mat.cycles.emission_sampling = "FRONT"
            notes.append(f"material {mat.name}: emission front side only (strength {mul.inputs[1].default_value})")
    world = bpy.data.worlds.new("world")
    sc.world = world
    world.use_nodes = True
    wn, wl = world.node_tree.nodes, world.node_tree.links
    bg = wn["Background"]
    if job.get("env"):
        tex = wn.new("ShaderNodeTexEnvironment")
        tex.image = bpy.data.images.load(job["env"])
        tex.image.colorspace_settings.name = "Linear Rec.709"
        tex.interpolation = "Closest"
        tex.projection = "EQUIRECTANGULAR"
        coord = wn.new("ShaderNodeTexCoord")
        mapping = wn.new("ShaderNodeMapping")
        mapping.vector_type = "VECTOR"
        # Blender: u = -atan2(y, x)/2pi + 1/2 in its Z-up frame; raio's u in Blender's axes is
        # atan2(x, y)/2pi + 1/2 = Blender's u + 1/4: turn the direction -90 degrees about Z.
        mapping.inputs["Rotation"].default_value = (0.0, 0.0, -math.pi / 2)
        wl.new(coord.outputs["Generated"], mapping.inputs["Vector"])
        wl.new(mapping.outputs["Vector"], tex.inputs["Vector"])
        wl.new(tex.outputs["Color"], bg.inputs["Color"])
        bg.inputs["Strength"].default_value = 1.0
    else:
        bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        bg.inputs["Strength"].default_value = 0.0
    r = sc.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = job["width"], job["height"], 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.threads_mode = "FIXED"
    r.threads = job["threads"]
    # Persistent data off: with it on, a second render after a change of samples came back at once
    # with the first one's image (Blender 5.0.1 bpy), so each render syncs the scene anew.
    r.use_persistent_data = False
    r.film_transparent = False
    c = sc.cycles
    c.device = "CPU"
    c.samples = job["spp"]
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0
    c.use_light_tree = False
    c.blur_glossy = 0.0
    c.caustics_reflective = True
    c.caustics_refractive = True
    depth = job["max_bounces"]
    c.max_bounces = depth
    c.diffuse_bounces = depth
    c.glossy_bounces = depth
    c.transmission_bounces = depth
    c.transparent_max_bounces = depth
    c.volume_bounces = 0
    c.min_light_bounces = 0
    c.min_transparent_bounces = 0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.seed = job.get("seed", 0)
    c.use_animated_seed = False
    if hasattr(c, "use_guiding"):
        c.use_guiding = False
    c.film_exposure = 1.0
    sc.view_settings.view_transform = "Standard"
    sc.view_settings.look = "None"
    sc.view_settings.exposure = 0.0
    sc.view_settings.gamma = 1.0
    im = r.image_settings
    im.file_format = "OPEN_EXR"
    im.color_mode = "RGB"
    im.color_depth = "32"
    im.exr_codec = "ZIP"
    r.filepath = job["out"]
    load_s = time.perf_counter() - t_load
    warmup_s = 0.0
    if job.get("warmup"):
        # A 1-spp render first: nearly all of its time is the per-render overhead (scene sync, BVH,
        # textures, shaders) that the timed render pays again; trace_s = render_s - that is the
        # path tracing alone to within 1/spp of it, comparable with Mitsuba's render call.
        c.samples = 1
        t0 = time.perf_counter()
        bpy.ops.render.render(write_still=False)
        warmup_s = time.perf_counter() - t0
        c.samples = job["spp"]
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    render_s = time.perf_counter() - t0
    res = {"load_s": load_s, "render_s": render_s, "warmup_1spp_s": warmup_s, "version": bpy.app.version_string, "notes": notes, "sampling_pattern": c.sampling_pattern}
    if job.get("warmup"):
        res["trace_s"] = max(render_s - warmup_s, 0.0)
    return res


def worker_main(argv):
    job = json.loads(argv[0])
    fn = mitsuba_worker if job["peer"] == "mitsuba" else cycles_worker
    res = fn(job)
    with open(job["result"], "w") as f:
        json.dump(res, f)


# --------------------------------------------------------------------------------------------
# Driver
# --------------------------------------------------------------------------------------------


class Runner:
    def __init__(self, args, work):
        self.args = args
        self.work = work
        self.n = 0

    def render(self, peer, scene, spp, width, out, direct=False, variant=None, sampler=None, seed=0, camera_override=None, env=None, warmup=False):
        """Renders in a child process; returns the worker's result with the job's settings."""
        self.n += 1
        jobdir = os.path.join(self.work, f"job{self.n}")
        os.makedirs(jobdir, exist_ok=True)
        job = {
            "peer": peer,
            "scene": scene,
            "spp": spp,
            "width": width,
            "height": width,
            "threads": self.args.threads,
            "out": os.path.abspath(out),
            "result": os.path.join(jobdir, "result.json"),
            "work": jobdir,
            "seed": seed,
            "env": env,
        }
        if camera_override is not None:
            job["camera_override"] = camera_override
        if peer == "mitsuba":
            job["variant"] = variant or self.args.variant
            job["max_depth"] = 2 if direct else -1
            job["sampler"] = sampler or self.args.mi_sampler
            job["chunk"] = self.args.chunk if job["variant"].startswith("llvm") else spp
            job["warmup"] = warmup and job["variant"].startswith("llvm")
        else:
            job["max_bounces"] = 0 if direct else self.args.bounces
            job["warmup"] = warmup
            job["lighting_mode"] = self.args.cycles_lighting_mode
            job["two_sided_emission"] = self.args.cycles_two_sided_emission
        cmd = [sys.executable, os.path.abspath(__file__), "_worker", json.dumps(job)]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0 or not os.path.exists(job["result"]):
            sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-5000:])
            raise RuntimeError(f"{peer} render failed (exit {proc.returncode})")
        with open(job["result"]) as f:
            res = json.load(f)
        res.update({"peer": peer, "spp": spp, "width": width, "height": width, "threads": self.args.threads, "process_wall_s": wall, "direct_only": direct})
        if peer == "mitsuba":
            res["sampler"] = job["sampler"]
            res["integrator"] = f"path max_depth={job['max_depth']}"
        else:
            res["max_bounces"] = job["max_bounces"]
        label = res.get("variant", "cycles")
        print(f"  {peer:8s} {label:12s} {os.path.basename(scene or '-'):22s} {width}x{width} {spp:6d} spp {'direct' if direct else 'path  '} render {res['render_s']:8.2f} s -> {out}", flush=True)
        return res

    def raio(self, scene, spp, width, out, env=None):
        cmd = [self.args.raio, "render", scene, "--width", str(width), "--height", str(width), "--spp", str(spp), "--threads", str(self.args.threads), "-o", out, "-q"]
        if env:
            cmd += ["--environment", env]
        elif self.args.raio_background == "black":
            # raio gives a glTF file a 0.05 grey background (src/scene/gltf/mod.rs) where the
            # peers' is black: the Cornell boxes' open side and the pixels past their edges.
            # A uniform environment of 0 makes it black and adds no light (in Whitted mode it
            # costs 16 occlusion rays a hit; --raio-background default leaves raio's own).
            cmd += ["--environment", "0"]
        cmd += ["--filter", "box"] + self.args.raio_arg
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True)
        wall = time.perf_counter() - t0
        print(f"  raio     {' '.join(self.args.raio_arg) or 'whitted':12s} {os.path.basename(scene):22s} {width}x{width} {spp:6d} spp wall {wall:8.2f} s -> {out}", flush=True)
        return {"peer": "raio", "command": " ".join(cmd), "wall_s": wall, "spp": spp, "width": width, "height": width, "threads": self.args.threads}


def mitsuba_configs(args):
    """(variant, sampler) pairs of --mi-configs."""
    out = []
    for item in args.mi_configs.split(","):
        if item.strip():
            variant, _, sampler = item.strip().partition(":")
            out.append((variant, sampler or args.mi_sampler))
    return out


def env_for(runner, name):
    return upsampled_sky(runner.work) if scene_env(name) else None


def mode_refs(args, runner):
    """The references of --scenes (default: every Cornell box); refs.json keeps the rows of the
    scenes not rendered this time."""
    os.makedirs(REFS, exist_ok=True)
    rows, commands = [], []
    try:
        with open(os.path.join(REFS, "refs.json")) as f:
            old = json.load(f)
        rows = [r for r in old["renders"] if r["scene"] not in args.scenes]
        commands = old.get("commands", [old["command"]] if "command" in old else [])
    except FileNotFoundError:
        pass
    command = " ".join(a for a in sys.argv[1:] if not a.startswith("--work") and not a.startswith("/tmp"))
    commands = [c for c in commands if c != command] + [command]
    for name in args.scenes:
        scene = scene_path(name, runner.work)
        w = args.refs_width
        for peer, direct, tag, spp in (("mitsuba", False, "mitsuba_path", args.refs_spp), ("cycles", False, "cycles_path", args.refs_spp), ("mitsuba", True, "mitsuba_direct", args.refs_direct_spp)):
            out = os.path.join(REFS, f"{name}_{tag}.exr")
            res = runner.render(peer, scene, spp, w, out, direct=direct, seed=1)
            res["file"] = os.path.relpath(out, ROOT)
            res["scene"] = name
            res["means"] = channel_means(read_image(out))
            rows.append(res)
    rows.sort(key=lambda r: (CORNELL.index(r["scene"]), r["file"]))
    for r in rows:
        print(f"  {r['file']}: mean {['%.5f' % v for v in r['means']]}")
    with open(os.path.join(REFS, "refs.json"), "w") as f:
        json.dump({"machine": machine_info(args), "commands": commands, "renders": rows}, f, indent=1)
    write_refs_readme(args)


def machine_info(args):
    import importlib.metadata as md

    info = {"python": platform.python_version(), "platform": platform.platform(), "cpus": os.cpu_count(), "load_average": os.getloadavg(), "threads": args.threads}
    for pkg in ("mitsuba", "drjit", "bpy", "numpy"):
        try:
            info[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            info[pkg] = None
    return info


def write_refs_readme(args):
    """tests/data/path_refs/README.md from refs.json and the images (also: refs --readme-only)."""
    with open(os.path.join(REFS, "refs.json")) as f:
        meta = json.load(f)
    rows, info = meta["renders"], meta["machine"]
    lines = [
        "# Path-tracing references (issue 27)",
        "",
        "Rendered by `benches/path_peers.py refs` (do not edit by hand; rerun it to regenerate), in this order:",
        "",
        *["    nice -n 10 /work/venv-peers/bin/python benches/path_peers.py " + c for c in meta.get("commands", ["refs"])],
        "",
        f"Peers: Mitsuba {info['mitsuba']} (Dr.Jit {info['drjit']}), Blender {info['bpy']} (the `bpy` wheel) on Python {info['python']}, "
        f"{info['threads']} threads, {info['platform']}, load average {', '.join('%.1f' % x for x in info['load_average'])} at the end "
        "(another build shared the 2 cores, so the times are indicative only).",
        "",
        f"Scenes: `scenes/cornell_point.gltf`, `scenes/cornell_area.gltf` and `scenes/cornell_glass.gltf` (`scenes/make_cornell.py`), {args.refs_width}x{args.refs_width} px, "
        "linear float RGB OpenEXR, row 0 at the top, box reconstruction filter (each sample counts for its pixel alone), no denoising, no clamping.",
        "",
        "| file | renderer | integrator | spp | render s | mean R | mean G | mean B |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        who = f"Mitsuba {r.get('variant')}" if r["peer"] == "mitsuba" else f"Cycles {r.get('version')} CPU"
        integ = r.get("integrator") if r["peer"] == "mitsuba" else f"path, max bounces {r['max_bounces']}"
        lines.append(f"| `{os.path.basename(r['file'])}` | {who} | {integ} | {r['spp']} | {r['render_s']:.1f} | " + " | ".join(f"{v:.5f}" for v in r["means"]) + " |")
    lines += ["", "The peers against each other (mean ratio per channel; median over 8x8-pixel blocks and channels of the blocks' relative difference):", "",
              "| scene | compared | mean ratio R | G | B | 8x8-block median rel. diff |", "|---|---|---|---|---|---|"]
    for name in CORNELL:
        imgs = {r["file"].rsplit("/", 1)[1][len(name) + 1 : -4]: read_image(os.path.join(ROOT, r["file"])) for r in rows if r["scene"] == name}
        for a, b in (("cycles_path", "mitsuba_path"), ("mitsuba_direct", "mitsuba_path")):
            if a in imgs and b in imgs:
                ratio = [x / y for x, y in zip(channel_means(imgs[a]), channel_means(imgs[b]))]
                lines.append(f"| {name} | {a} / {b} | " + " | ".join(f"{v:.4f}" for v in ratio) + f" | {block_median_rel(imgs[a], imgs[b]):.4f} |")
    lines += [
        "",
        "How each peer reads the scene (the same glTF file in both):",
        "",
        "* **Mitsuba 3**: the script reads the glTF itself (numpy) and builds the scene from its arrays: every primitive a PLY mesh with its "
        "normals, the Lambertian materials (metallic 0, roughness 1, specularFactor 0) as `diffuse` with reflectance = baseColorFactor "
        "(inside `twosided`: the walls are doubleSided), the point light as `point` with intensity = colour x candela (read as W/sr, "
        "as raio does), the emitter as a one-sided `area` emitter of radiance emissiveFactor x emissiveStrength, the glTF camera as "
        "`perspective` (fov = yfov on the y axis), `hdrfilm` with `rfilter: box`, the `independent` sampler, `path` with max_depth -1 "
        "(unbounded, Russian roulette from depth 5, Mitsuba's default) or 2 (direct light only). cornell_glass's rough glass "
        "(KHR_materials_transmission 1 with a volume, ior 1.5, roughness 0.5) as `roughdielectric` (GGX, alpha = roughness^2 = 0.25, "
        "visible-normal sampling, int_ior 1.5, ext_ior 1).",
        "* **Cycles**: Blender's own importer `bpy.ops.import_scene.gltf(..., export_import_convert_lighting_mode='COMPAT')`. "
        "COMPAT turns I candela into a point light of 4*pi*I W, which Cycles emits as I W/sr: the same radiant intensity "
        "(the default SPEC mode divides by 683 lm/W and renders 683 times darker). The importer's point light has radius 0 "
        "(a true point). Emission: the importer gives the Principled BSDF emission colour = emissiveFactor and strength = "
        "emissiveStrength, which Cycles emits as that radiance; Cycles' emission is two-sided, so the script multiplies the "
        "strength by (1 - Backfacing) for single-sided (doubleSided false) emitters and sets the material's emission sampling to "
        "FRONT. Materials stay the importer's Principled BSDF (Specular IOR Level = 0.5 x specularFactor = 0, metallic 0, "
        "Diffuse Roughness 0: Lambertian; the rough glass: Transmission Weight 1, IOR 1.5, roughness 0.5, its distribution set to "
        "single-scattering GGX as raio's and Mitsuba's, where Blender's default multiple-scattering GGX keeps the energy that "
        "single scattering loses). Settings: CPU, samples fixed (adaptive sampling off), no denoiser, "
        "sample_clamp_direct = sample_clamp_indirect = 0, light_sampling_threshold 0, light tree off, pixel filter BOX width 1, "
        "max/diffuse/glossy/transmission bounces " + str(args.bounces) + ", min light bounces 0, path guiding off, "
        "fixed threads, a black world, view transform Standard, EXR written linear.",
        "",
        "cornell_glass: Cycles is 0.5 % above Mitsuba (and raio): its GGX masking is Smith's height-correlated G2 = 1/(1 + "
        "Lambda(wo) + Lambda(wi)), which loses less light at the rough glass than the separable G1(wo) G1(wi) that Mitsuba's "
        "`roughdielectric` and raio use.",
        "",
        "The conversions were checked on direct-only renders (`benches/path_peers.py check`: Mitsuba `path` max_depth 2 against "
        "Cycles max bounces 0 and raio's Whitted image, which is direct light alone with one point light).",
        "",
        "raio's own renders need a black background to compare: raio gives a glTF file a 0.05 grey background where the peers' "
        "is black, seen past the box's edges in the top row and the outer columns (`--environment 0` makes raio's black).",
        "",
        "`refs.json` holds every render's settings, times and means, and the machine.",
    ]
    check = os.path.join(REFS, "check.json")
    if os.path.exists(check):
        with open(check) as f:
            c = json.load(f)
        first = next(iter(c["scenes"].values()))
        spp, width = first["mitsuba_direct"]["spp"], first["mitsuba_direct"]["width"]
        lines += ["", "## The check of the conversions (`check.json`)", "",
                  "    /work/venv-peers/bin/python benches/path_peers.py " + c.get("command", "check"), "",
                  f"{width}x{width} px, {spp} spp each; mean radiance per channel, and ratios to Mitsuba's image of the same kind:", "",
                  "| scene | image | mean R | G | B | / Mitsuba R | G | B |", "|---|---|---|---|---|---|---|---|"]
        for name, rec in c["scenes"].items():
            for tag, base in (("mitsuba_direct", "mitsuba_direct"), ("cycles_direct", "mitsuba_direct"), ("raio", "mitsuba_direct"), ("mitsuba_path", "mitsuba_path"), ("cycles_path", "mitsuba_path")):
                if tag in rec:
                    m, b = rec[tag]["means"], rec[base]["means"]
                    label = tag if tag != "raio" else "raio (" + (re.sub(r"/\S*/(scenes/)", r"\1", rec[tag].get("command", "").split(" -q")[-1]).strip() or "whitted") + ")"
                    lines.append(f"| {name} | {label} | " + " | ".join(f"{v:.5f}" for v in m) + " | " + " | ".join(f"{x / y:.4f}" for x, y in zip(m, b)) + " |")
        lines += ["", "raio's image here is its Whitted tracer, which is direct light alone where the scene has one point light: it is "
                  "comparable with the direct-only images on cornell_point only (cornell_area has no punctual light, so raio adds its "
                  "default light and ambient term, and emission lights nothing in Whitted mode).",
                  "",
                  "What the conversions do, measured the same way (32x32, 256 spp, `check --cycles-lighting-mode ...` and "
                  "`--cycles-two-sided-emission`): the importer's SPEC mode renders cornell_point at 0.00147 = 1/683 of Mitsuba, RAW "
                  "(P = I W) at 0.0797 = 1/(4 pi), COMPAT at 1.0000; Cycles' two-sided emission makes cornell_area 12 % (direct) and "
                  "14 % (path) brighter than the one-sided emitter of glTF, Mitsuba and raio.",
                  "",
                  "suzanne_sky (`../shared/scenes/khronos/Suzanne`, CC0; only for `equal-error`, no reference is kept): a rough "
                  "(0.31) grey metal, so Mitsuba's `principled` (Schlick Fresnel on the base colour, its own diffuse) and Cycles' "
                  "Principled BSDF (multiple-scattering GGX, F82-tinted Schlick) are both approximations of glTF's Appendix B; over "
                  "the 1,366 pixels of the monkey Cycles is 0.7-0.8 % below Mitsuba (raio's Whitted image likewise), the sky "
                  "behind it is equal to the last bit in all three.",
                  "",
                  "The environment map's orientation was checked with `envcheck`: a 2-degree camera aimed at sky.hdr's sun "
                  "(azimuth 40 degrees from -Z towards +X, elevation 35) sees (18, 16, 12) in raio, Mitsuba (envmap turned 180 "
                  "degrees about +Y) and Cycles (mapping node turned -90 degrees about Z, after the importer's Y-up to Z-up), and "
                  "the mirrored and half-turned directions see sky in all three. The peers get sky.hdr upsampled 8x by nearest "
                  "neighbour, so that their bilinear lookups match raio's nearest-texel one (Cycles: Closest interpolation)."]
    with open(os.path.join(REFS, "README.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def mode_check(args, runner):
    out = {"machine": machine_info(args), "scenes": {}}
    for name in args.scenes:
        scene = scene_path(name, runner.work)
        env = env_for(runner, name)
        w, spp = args.width, args.spp
        d = os.path.join(runner.work, "check")
        os.makedirs(d, exist_ok=True)
        rec = {}
        for tag, peer, direct in (("mitsuba_direct", "mitsuba", True), ("cycles_direct", "cycles", True), ("mitsuba_path", "mitsuba", False), ("cycles_path", "cycles", False)):
            path = os.path.join(d, f"{name}_{tag}.exr")
            res = runner.render(peer, scene, spp, w, path, direct=direct, seed=2, env=env)
            img = read_image(path)
            res["means"] = channel_means(img)
            rec[tag] = res
        if args.raio:
            path = os.path.join(d, f"{name}_raio.exr")
            res = runner.raio(scene, spp, w, path, env=scene_env(name))
            res["means"] = channel_means(read_image(path))
            rec["raio"] = res
            md = read_image(os.path.join(d, f"{name}_mitsuba_direct.exr"))
            ri = read_image(path)
            rel = np.abs(ri - md) / np.maximum(md, 1e-3)
            rec["raio_vs_mitsuba_direct"] = {"mean_ratio": [a / b for a, b in zip(res["means"], rec["mitsuba_direct"]["means"])], "median_rel_diff": float(np.median(rel))}
        for a, b in (("cycles_direct", "mitsuba_direct"), ("cycles_path", "mitsuba_path")):
            rec[f"{a}/{b}"] = [x / y for x, y in zip(rec[a]["means"], rec[b]["means"])]
        out["scenes"][name] = rec
        out["command"] = " ".join(sys.argv[1:])
        print(f"{name}:")
        for k, v in rec.items():
            if isinstance(v, dict) and "means" in v:
                print(f"  {k:16s} mean {['%.5f' % x for x in v['means']]}")
            elif isinstance(v, list):
                print(f"  {k:30s} ratio {['%.5f' % x for x in v]}")
            else:
                print(f"  {k}: {v}")
    dump(args, out)


def mode_equal_error(args, runner):
    out = {"machine": machine_info(args), "settings": {"width": args.width, "spp": args.spp, "ref_spp": args.ref_spp, "threads": args.threads}, "scenes": {}}
    d = os.path.join(runner.work, "equal_error")
    os.makedirs(d, exist_ok=True)
    for name in args.scenes:
        scene = scene_path(name, runner.work)
        env = env_for(runner, name)
        w = args.width
        rec = {}
        peers = [("mitsuba", v, smp) for v, smp in mitsuba_configs(args)] + [("cycles", None, None)]
        refs = {}
        for peer, variant, sampler in peers:
            key = f"mitsuba_{variant}_{sampler}" if peer == "mitsuba" else "cycles"
            fast = os.path.join(d, f"{name}_{key}_{args.spp}.exr")
            try:
                res = runner.render(peer, scene, args.spp, w, fast, variant=variant, sampler=sampler, seed=3, env=env, warmup=True)
            except RuntimeError as e:
                rec[key] = {"error": str(e)}
                continue
            # --reps: the same render again (other seeds); the time reported is the fastest.
            times = [res.get("trace_s", res["render_s"])]
            for rep in range(1, args.reps):
                again = runner.render(peer, scene, args.spp, w, fast + f".rep{rep}.exr", variant=variant, sampler=sampler, seed=3 + 1000 * rep, env=env, warmup=True)
                times.append(again.get("trace_s", again["render_s"]))
            res["times_s"] = times
            ref_owner = "mitsuba" if peer == "mitsuba" else "cycles"
            if ref_owner not in refs:
                ref = os.path.join(d, f"{name}_{key}_{args.ref_spp}.exr")
                side = ref + ".json"
                if args.reuse_refs and os.path.exists(ref) and os.path.exists(side):
                    with open(side) as f:
                        rres = json.load(f)
                    print(f"  reusing {ref} ({rres['spp']} spp, rendered in {rres['render_s']:.0f} s)")
                else:
                    rres = runner.render(peer, scene, args.ref_spp, w, ref, variant=variant, seed=4, env=env)
                    with open(side, "w") as f:
                        json.dump(rres, f)
                refs[ref_owner] = (ref, rres)
            ref, rres = refs[ref_owner]
            a, b = read_image(fast), read_image(ref)
            res["rmse_vs_own_reference"] = rmse(a, b)
            # The reference's own noise adds spp/ref_spp of the variance: the RMSE against the
            # true image is about rmse / sqrt(1 + spp/ref_spp).
            res["rmse_corrected"] = res["rmse_vs_own_reference"] / math.sqrt(1.0 + args.spp / args.ref_spp)
            mask = bright_mask(b)
            res["rmse_without_bright_pixels"] = rmse_masked(a, b, mask)
            res["bright_pixels_left_out"] = int((~mask).sum())
            res["reference"] = {"spp": args.ref_spp, "render_s": rres["render_s"], "variant": rres.get("variant"), "means": channel_means(b), "file": ref}
            res["means"] = channel_means(a)
            rec[key] = res
            res["time_s"] = min(res["times_s"])
            print(f"  -> {name} {key}: RMSE {res['rmse_vs_own_reference']:.5f} at {args.spp} spp in {res['time_s']:.2f} s", flush=True)
        if args.raio:
            path = os.path.join(d, f"{name}_raio_{args.spp}.exr")
            res = runner.raio(scene, args.spp, w, path, env=scene_env(name))
            img = read_image(path)
            res["means"] = channel_means(img)
            if "mitsuba" in refs:
                mref = read_image(refs["mitsuba"][0])
                res["rmse_vs_mitsuba_reference"] = rmse(img, mref)
                res["rmse_vs_mitsuba_reference_without_bright_pixels"] = rmse_masked(img, mref, bright_mask(mref))
            rec["raio"] = res
        out["scenes"][name] = rec
        dump(args, out)
    dump(args, out)
    print("\nscene          peer                               spp   time s     RMSE  RMSE w/o pixels > 5  (vs own ref at %d spp; Cycles: minus its 1-spp render)" % args.ref_spp)
    for name, rec in out["scenes"].items():
        for k, v in rec.items():
            if "rmse_vs_own_reference" in v:
                print(f"{name:14s} {k:32s} {v['spp']:5d} {v['time_s']:8.2f} {v['rmse_vs_own_reference']:.5f} {v['rmse_without_bright_pixels']:.5f}")


def mode_envcheck(args, runner):
    """Looks at sky.hdr's sun (azimuth 40 degrees from -Z towards +X, elevation 35, radius 4,
    radiance (18, 16, 12): scenes/make_sky.py) and at its three mirror images with a 2-degree
    camera in each renderer; only the first may see the sun."""
    env = upsampled_sky(runner.work)
    az, el = math.radians(40.0), math.radians(35.0)
    cands = {"sun": az, "mirrored_x": -az, "mirrored_z": math.pi - az, "half_turn": math.pi + az}
    out = {}
    empty = os.path.join(runner.work, "empty.gltf")
    with open(empty, "w") as f:
        json.dump({"asset": {"version": "2.0"}, "scenes": [{"nodes": []}], "scene": 0, "nodes": []}, f)
    for tag, a in cands.items():
        d = [math.cos(el) * math.sin(a), math.sin(el), -math.cos(el) * math.cos(a)]
        cam = ([0.0, 0.0, 0.0], d, [0.0, 1.0, 0.0], math.radians(2.0))
        rec = {}
        for peer in ("mitsuba", "cycles"):
            path = os.path.join(runner.work, f"env_{tag}_{peer}.exr")
            runner.render(peer, empty if peer == "mitsuba" else None, 4, 8, path, camera_override=cam, env=env)
            rec[peer] = channel_means(read_image(path))
        if args.raio:
            path = os.path.join(runner.work, f"env_{tag}_raio.exr")
            q = look_at_quaternion([0, 0, 0], d)
            g = os.path.join(runner.work, f"env_{tag}.gltf")
            with open(g, "w") as f:
                json.dump(
                    {
                        "asset": {"version": "2.0"},
                        "scene": 0,
                        "scenes": [{"nodes": [0, 1]}],
                        "nodes": [{"camera": 0, "rotation": q}, {"translation": [0, 50, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
                        "cameras": [{"type": "perspective", "perspective": {"yfov": math.radians(2.0), "aspectRatio": 1.0, "znear": 0.01}}],
                        "extensionsUsed": ["KHR_lights_punctual"],
                        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 0.0}]}},
                    },
                    f,
                )
            subprocess.run([args.raio, "render", g, "--width", "8", "--height", "8", "--spp", "4", "--environment", SKY, "-o", path, "-q"], check=True)
            rec["raio"] = channel_means(read_image(path))
        out[tag] = rec
        print(f"  {tag:11s} " + "  ".join(f"{k} {['%.2f' % x for x in v]}" for k, v in rec.items()))
    dump(args, {"envcheck": out})


def dump(args, obj):
    if args.json:
        with open(args.json, "w") as f:
            json.dump(obj, f, indent=1)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "_worker":
        worker_main(sys.argv[2:])
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["refs", "equal-error", "check", "envcheck"])
    ap.add_argument("--json", help="write the results here (equal-error, check, envcheck)")
    ap.add_argument("--scenes", nargs="+", default=None, help="cornell_point cornell_area suzanne_sky (default: all; refs: the Cornell boxes)")
    ap.add_argument("--width", type=int, default=128, help="image width = height (equal-error, check; default 128)")
    ap.add_argument("--spp", type=int, default=256, help="samples per pixel of the timed render (equal-error) or of each check render")
    ap.add_argument("--ref-spp", type=int, default=8192, help="the long own reference of equal-error (default 8192)")
    ap.add_argument("--reps", type=int, default=1, help="equal-error: timed renders per peer (the fastest is reported)")
    ap.add_argument("--reuse-refs", action="store_true", help="equal-error: reuse the long references already in --work (with their .json)")
    ap.add_argument("--refs-width", type=int, default=64, help="refs: image width = height (default 64)")
    ap.add_argument("--refs-spp", type=int, default=16384, help="refs: spp of the path references (default 16384)")
    ap.add_argument("--refs-direct-spp", type=int, default=4096, help="refs: spp of the Mitsuba direct-only reference")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--variant", default=None, help="Mitsuba variant for refs and check (default: llvm_ad_rgb if it runs, else scalar_rgb)")
    ap.add_argument("--mi-configs", default="llvm_ad_rgb:independent,scalar_rgb:independent,llvm_ad_rgb:multijitter", help="equal-error: the Mitsuba VARIANT:SAMPLER pairs timed at --spp; the first that runs renders Mitsuba's reference (with --mi-sampler)")
    ap.add_argument("--mi-sampler", default="independent", help="Mitsuba sampler (independent, stratified, multijitter, ldsampler, orthogonal)")
    ap.add_argument("--chunk", type=int, default=256, help="LLVM variant: spp per render pass")
    ap.add_argument("--bounces", type=int, default=64, help="Cycles max bounces of the path renders")
    ap.add_argument("--cycles-lighting-mode", choices=["COMPAT", "SPEC", "RAW"], default="COMPAT", help="the glTF importer's lighting mode (COMPAT matches raio's and Mitsuba's units; the others are for showing that)")
    ap.add_argument("--cycles-two-sided-emission", action="store_true", help="leave Cycles' emission two-sided (for showing what the one-sided fix changes)")
    ap.add_argument("--raio", help="a raio binary: also render its image of each scene (BINARY render SCENE --width W --height W --spp N --threads T -o OUT -q [--environment 0|sky.hdr] --filter box RAIO_ARGS)")
    ap.add_argument("--raio-arg", action="append", default=[], help="an extra raio render argument (repeat): --raio-arg=--integrator --raio-arg=path")
    ap.add_argument("--raio-background", choices=["black", "default"], default="black", help="raio on the Cornell boxes: black (--environment 0, as the peers) or raio's own 0.05 grey")
    ap.add_argument("--readme-only", action="store_true", help="refs: rewrite tests/data/path_refs/README.md from refs.json and the images, render nothing")
    ap.add_argument("--work", help="working folder (default: a temporary one, removed afterwards)")
    args = ap.parse_args()
    if args.scenes is None:
        args.scenes = list(CORNELL) if args.mode == "refs" else list(CORNELL) + ["suzanne_sky"]
    work = args.work or tempfile.mkdtemp(prefix="path_peers_")
    os.makedirs(work, exist_ok=True)
    runner = Runner(args, work)
    if args.mode == "refs" and args.readme_only:
        write_refs_readme(args)
        return
    if args.variant is None:
        args.variant = pick_variant(runner)
        print(f"Mitsuba variant: {args.variant}")
    try:
        {"refs": mode_refs, "equal-error": mode_equal_error, "check": mode_check, "envcheck": mode_envcheck}[args.mode](args, runner)
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)


def pick_variant(runner):
    """llvm_ad_rgb when a tiny render with it succeeds (in a child: its JIT may abort), else scalar_rgb."""
    out = os.path.join(runner.work, "probe.exr")
    try:
        runner.render("mitsuba", os.path.join(ROOT, "scenes", "cornell_point.gltf"), 4, 16, out, variant="llvm_ad_rgb")
        return "llvm_ad_rgb"
    except RuntimeError:
        return "scalar_rgb"


if __name__ == "__main__":
    main()
