#!/usr/bin/env python3
"""Newell's teapot traced exactly against the same patches tessellated to triangles: the cost of
each at equal image error (issue 30's "cost against the same surfaces tessellated").

    python3 benches/teapot_tessellated.py [--raio target/release/raio] [--out /tmp/teapot-tess]

For n = 2, 4, 8, 16, 32 quads along each side of every patch, writes OUT/teapot_n.toml:
scenes/teapot.toml with its [[bezier_patch]] replaced by one [[mesh]] of 32 x n x n x 2
triangles whose vertex normals are the patches' own (Pu x Pv, a step inside at the poles). Each
scene and the exact one are rendered three times in turn at the scene's settings; the script
prints triangles, the median render time raio reports and the mean FLIP of each tessellation
against the exact render (`raio bench images`), so a row's time can be read against the exact
surface's at the error it reaches.
"""

import argparse
import os
import re
import statistics
import subprocess

from teapot_scene import ROOT, SCALE, TRANSLATE, teapot_nets

LEVELS = (2, 4, 8, 16, 32)
ROUNDS = 3


def bernstein(t):
    s = 1.0 - t
    return (s * s * s, 3 * t * s * s, 3 * t * t * s, t * t * t)


def d_bernstein(t):
    s = 1.0 - t
    return (-3 * s * s, 3 * s * s - 6 * t * s, 6 * t * s - 3 * t * t, 3 * t * t)


def patch_point(net, u, v, du=False, dv=False):
    """P(u, v) (or its u or v derivative): u along a row of the net, v across the rows."""
    bu = d_bernstein(u) if du else bernstein(u)
    bv = d_bernstein(v) if dv else bernstein(v)
    return tuple(sum(bv[i] * bu[j] * net[4 * i + j][k] for i in range(4) for j in range(4))
                 for k in range(3))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def normal(net, u, v):
    """Pu x Pv normalised; where it vanishes (a pole), the normal a step inside the patch."""
    for step in (0.0, 1e-4, 1e-3):
        uu = min(max(u, step), 1.0 - step)
        vv = min(max(v, step), 1.0 - step)
        n = cross(patch_point(net, uu, vv, du=True), patch_point(net, uu, vv, dv=True))
        length = sum(c * c for c in n) ** 0.5
        if length > 1e-12:
            return tuple(c / length for c in n)
    return (0.0, 1.0, 0.0)


def grid(n, place=lambda p: p):
    """The teapot's patches with n x n quads a patch, each point moved by `place`: positions,
    normals and triangles."""
    positions, normals, triangles = [], [], []
    for net in teapot_nets():
        base = len(positions)
        for i in range(n + 1):
            for j in range(n + 1):
                u, v = j / n, i / n
                positions.append(place(patch_point(net, u, v)))
                normals.append(normal(net, u, v))
        for i in range(n):
            for j in range(n):
                a = base + i * (n + 1) + j
                b, c, d = a + 1, a + n + 2, a + n + 1
                triangles += [(a, b, c), (a, c, d)]
    return positions, normals, triangles


def mesh(n):
    """The teapot's patches as one mesh with n x n quads a patch: TOML lines."""
    positions, normals, triangles = grid(
        n, lambda p: tuple(SCALE * c + t for c, t in zip(p, TRANSLATE)))
    fmt = lambda v: "[" + ", ".join(f"{x:.7g}" for x in v) + "]"
    return ["[[mesh]]", 'name = "teapot"', 'material = "porcelain"',
            "positions = [" + ", ".join(fmt(p) for p in positions) + "]",
            "normals = [" + ", ".join(fmt(p) for p in normals) + "]",
            "triangles = [" + ", ".join(fmt(t) for t in triangles) + "]"], len(triangles)


def tessellated_scene(n, out):
    text = open(os.path.join(ROOT, "scenes", "teapot.toml")).read()
    block = re.search(r"\[\[bezier_patch\]\]\n(?:[^\[\n].*\n)+", text)
    lines, count = mesh(n)
    path = os.path.join(out, f"teapot_{n}.toml")
    with open(path, "w") as f:
        f.write(text[:block.start()] + "\n".join(lines) + "\n\n" + text[block.end():])
    return path, count


def render(raio, scene, png):
    run = subprocess.run([raio, "render", scene, "-o", png], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    return float(re.search(r"([0-9.]+) s on", run.stderr).group(1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raio", default=os.path.join(ROOT, "target", "release", "raio"))
    ap.add_argument("--out", default="/tmp/teapot-tess")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    exact = os.path.join(ROOT, "scenes", "teapot.toml")
    cases = [("exact", exact, 0)] + [(f"n={n}", *tessellated_scene(n, a.out)) for n in LEVELS]
    times = {name: [] for name, _, _ in cases}
    for _ in range(ROUNDS):
        for name, scene, _ in cases:
            times[name].append(render(a.raio, scene, os.path.join(a.out, f"{name}.png")))
    print(f"{'surface':>8} {'triangles':>10} {'render s':>9}  mean FLIP against the exact render")
    for name, _, count in cases:
        flip = "-"
        if name != "exact":
            line = subprocess.run([a.raio, "bench", "images", os.path.join(a.out, "exact.png"),
                                   os.path.join(a.out, f"{name}.png")], capture_output=True,
                                  text=True, check=True).stdout.strip()
            flip = re.search(r"mean FLIP [0-9.e-]+, PSNR [0-9.]+ dB", line).group(0)
        print(f"{name:>8} {count:>10} {statistics.median(times[name]):>9.3f}  {flip}")


if __name__ == "__main__":
    main()
