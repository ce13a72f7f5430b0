#!/usr/bin/env python3
"""The 100-teapot scene and the 10^5-curve hair ball traced exactly against the same surfaces
tessellated to triangles: the cost of each at equal image error (issue 30's performance item;
the one-teapot version is benches/teapot_tessellated.py, whose helpers this reuses).

    python3 benches/hairball_scene.py                # writes benches/hairball.toml and .curves
    python3 benches/curves_tessellated.py [--raio target/release/raio] [--out /tmp/curves-tess]
                                          [--only teapots|hairball]

Teapots: for n = 2, 4, 8, 16 quads along each side of every patch, OUT/teapots_n.toml is
benches/teapots.toml with each [[bezier_patch]] replaced by a [[mesh]] of the teapot's 32
patches as n x n x 2 triangles each (vertex normals the patches' own) under the same transform
and material.

Hair ball: for k sides and m spans along each hair, OUT/hairball_k_m.toml holds every hair of
benches/hairball.curves (one round cubic Bezier segment each) as a tube of m + 1 rings of k
vertices at the curve's own radius (each ring perpendicular to the tangent, its frame carried
along by parallel transport; the ends open: the root lies inside the head, the tip's radius is
0.001), radial vertex normals, as one [[mesh]] with the hair material in place of the [[curve]] of
benches/hairball.toml.

Each scene and the exact one (twice: its own seed and seed 1, whose FLIP against the first is
the sampling noise floor) are rendered three times in turn at the scenes' settings or
--settings; the script prints triangles, the median render time and rays/s raio reports and the
mean FLIP of each against the exact render (`raio bench images`). Everything generated stays in
OUT.
"""

import argparse
import os
import re
import statistics
import subprocess

import numpy as np

from teapot_scene import ROOT
from teapot_tessellated import grid

ROUNDS = 3
TEAPOT_LEVELS = (2, 4, 8, 16)
HAIR_LEVELS = ((3, 2), (4, 4), (6, 4))


def mesh_lines(positions, normals, triangles):
    """A [[mesh]] table's geometry lines (positions, normals, triangles)."""
    def rows(array, fmt):
        return ", ".join("[" + ", ".join(fmt % x for x in row) + "]" for row in array)
    return [f"positions = [{rows(np.asarray(positions), '%.7g')}]",
            f"normals = [{rows(np.asarray(normals), '%.6g')}]",
            f"triangles = [{rows(np.asarray(triangles), '%d')}]"]


def hair_controls():
    """benches/hairball.curves as an array (hairs, 4 control points, x y z r)."""
    path = os.path.join(ROOT, "benches", "hairball.curves")
    return np.loadtxt(path, comments="#", dtype=np.float64).reshape(-1, 4, 4)


def hair_mesh(c, k, m):
    """Every hair of `c` as a tube of k sides and m spans: positions, normals, triangles."""
    u = np.linspace(0.0, 1.0, m + 1)[None, :, None]
    s = 1.0 - u
    b = [s ** 3, 3 * s * s * u, 3 * s * u * u, u ** 3]
    db = [-3 * s * s, 3 * s * s - 6 * s * u, 6 * s * u - 3 * u * u, 3 * u * u]
    p = sum(b[i] * c[:, None, i, :] for i in range(4))           # (hairs, m+1, 4)
    dp = sum(db[i] * c[:, None, i, :3] for i in range(4))
    tangent = dp / np.linalg.norm(dp, axis=-1, keepdims=True)
    # Parallel transport of a normal from the first ring along the hair.
    seed = np.where(np.abs(tangent[:, 0, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    frames = []
    x = seed
    for j in range(m + 1):
        t = tangent[:, j]
        x = x - np.sum(x * t, axis=-1, keepdims=True) * t
        x /= np.linalg.norm(x, axis=-1, keepdims=True)
        frames.append((x, np.cross(t, x)))
    x = np.stack([f[0] for f in frames], axis=1)[:, :, None, :]      # (hairs, m+1, 1, 3)
    y = np.stack([f[1] for f in frames], axis=1)[:, :, None, :]
    phi = 2 * np.pi * np.arange(k) / k
    radial = np.cos(phi)[None, None, :, None] * x + np.sin(phi)[None, None, :, None] * y
    positions = p[:, :, None, :3] + p[:, :, None, 3:] * radial       # (hairs, m+1, k, 3)
    hairs = len(c)
    ring = (np.arange(hairs)[:, None, None] * (m + 1) + np.arange(m)[None, :, None]) * k
    j = np.arange(k)[None, None, :]
    a, a1 = ring + j, ring + (j + 1) % k
    b0, b1 = a + k, a1 + k
    triangles = np.stack([np.stack([a, a1, b1], -1), np.stack([a, b1, b0], -1)], -2)
    normals = np.broadcast_to(radial, positions.shape)
    return positions.reshape(-1, 3), normals.reshape(-1, 3), triangles.reshape(-1, 3)


def placed(text, block_head, lines):
    """`text` with every `block_head` table replaced by a [[mesh]] of `lines` under the same keys
    (transform, material)."""
    pattern = re.compile(re.escape(block_head) + r"\n((?:[^\[\n].*\n?)+)")

    def swap(match):
        keep = [l for l in match.group(1).splitlines()
                if re.match(r"(translate|rotate|scale|material) =", l)]
        return "\n".join(["[[mesh]]"] + keep + lines) + "\n"
    return pattern.sub(swap, text)


def render(raio, scene, png, extra):
    """Render time and rays/s from raio's summary."""
    run = subprocess.run([raio, "render", scene, "-o", png] + extra, capture_output=True,
                         text=True, check=True, cwd=ROOT)
    seconds = float(re.search(r"([0-9.]+) s on", run.stderr).group(1))
    rate = re.search(r"([0-9.]+) (M|k)?rays/s", run.stderr)
    rays = float(rate.group(1)) * {"M": 1e6, "k": 1e3, None: 1.0}[rate.group(2)] if rate else 0.0
    return seconds, rays


def teapot_cases(out):
    text = open(os.path.join(ROOT, "benches", "teapots.toml")).read()
    exact = os.path.join(ROOT, "benches", "teapots.toml")
    cases = [("exact", exact, 0), ("exact seed 1", exact, 0)]
    for n in TEAPOT_LEVELS:
        positions, normals, triangles = grid(n)
        scene = os.path.join(out, f"teapots_{n}.toml")
        with open(scene, "w") as f:
            f.write(placed(text, "[[bezier_patch]]", mesh_lines(positions, normals, triangles)))
        cases.append((f"n={n}", scene, 100 * len(triangles)))
    return cases


def hair_cases(out):
    path = os.path.join(ROOT, "benches", "hairball.toml")
    text = open(path).read()
    c = hair_controls()
    cases = [("exact", path, 0), ("exact seed 1", path, 0)]
    for k, m in HAIR_LEVELS:
        positions, normals, triangles = hair_mesh(c, k, m)
        scene = os.path.join(out, f"hairball_{k}_{m}.toml")
        with open(scene, "w") as f:
            f.write(placed(text.replace("[[curve]]\nfile = \"hairball.curves\"\n", "[[curve]]\n"),
                           "[[curve]]", mesh_lines(positions, normals, triangles)))
        cases.append((f"k={k} m={m}", scene, len(triangles)))
    return cases


def bench(raio, out, name, cases, settings):
    """Renders the cases in ROUNDS interleaved rounds at `settings` (raio options); "exact seed
    1" is the exact scene at another sample pattern: its FLIP is the sampling noise floor."""
    times = {label: [] for label, _, _ in cases}
    for _ in range(ROUNDS):
        for label, scene, _ in cases:
            png = os.path.join(out, f"{name} {label}.png".replace(" ", "_").replace("=", ""))
            seed = ["--seed", "1"] if label.endswith("seed 1") else []
            times[label].append(render(raio, scene, png, settings + seed))
    print(f"{name}: {'surface':>10} {'triangles':>11} {'render s':>9} {'Mrays/s':>8}  "
          "mean FLIP against the exact render")
    exact = os.path.join(out, f"{name}_exact.png")
    for label, _, count in cases:
        png = os.path.join(out, f"{name} {label}.png".replace(" ", "_").replace("=", ""))
        flip = "-"
        if label != "exact":
            line = subprocess.run([raio, "bench", "images", exact, png], capture_output=True,
                                  text=True, check=True).stdout.strip()
            flip = re.search(r"mean FLIP [0-9.e-]+, PSNR \S+( dB)?", line).group(0)
        seconds = statistics.median(t for t, _ in times[label])
        rate = statistics.median(r for _, r in times[label]) / 1e6
        print(f"{name}: {label:>10} {count:>11} {seconds:>9.3f} {rate:>8.3f}  {flip}", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raio", default=os.path.join(ROOT, "target", "release", "raio"))
    ap.add_argument("--out", default="/tmp/curves-tess")
    ap.add_argument("--only", choices=("teapots", "hairball"))
    ap.add_argument("--settings", default="", help="raio render options for every render, "
                    "e.g. '--width 320 --height 180 --spp 16' (default: the scenes' own)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    settings = a.settings.split()
    if a.only != "hairball":
        bench(a.raio, a.out, "teapots", teapot_cases(a.out), settings)
    if a.only != "teapots":
        bench(a.raio, a.out, "hairball", hair_cases(a.out), settings)


if __name__ == "__main__":
    main()
