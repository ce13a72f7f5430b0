#!/usr/bin/env python3
"""Writes the hair ball performance scene: benches/hairball.toml and the 10^5 curves it reads,
benches/hairball.curves (about 9 MB of text, not kept in git: run this first).

    python3 benches/hairball_scene.py [COUNT]      # default 100000 hairs
    raio render benches/hairball.toml --threads 2   # rays/s in its last line (docs/curves.md)

Each hair is one round cubic Bezier segment rooted on a unit sphere, 0.35 long, bending down
under gravity, tapering from radius 0.004 to 0.001; the roots are a Fibonacci lattice, the bends
a fixed pseudo-random sequence, so the file is the same on every run.
"""

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def hairs(count):
    golden = math.pi * (3.0 - math.sqrt(5.0))
    seed = 12345
    for i in range(count):
        seed = (1103515245 * seed + 12345) % 2**31
        jitter = seed / 2**31 - 0.5
        y = 1.0 - 2.0 * (i + 0.5) / count
        r = math.sqrt(1.0 - y * y)
        n = (r * math.cos(golden * i), y, r * math.sin(golden * i))
        pts = []
        for k, (out, drop) in enumerate([(1.0, 0.0), (1.12, 0.02), (1.22, 0.08), (1.3, 0.18)]):
            s = out + 0.03 * jitter * k
            pts.append((n[0] * s, n[1] * s - drop, n[2] * s))
        radii = [0.004, 0.003, 0.002, 0.001]
        yield " ".join(f"{p[0]:.5f} {p[1]:.5f} {p[2]:.5f} {rad}" for p, rad in zip(pts, radii))


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    with open(os.path.join(HERE, "hairball.curves"), "w") as out:
        out.write(f"# {count} hairs, one round cubic Bezier segment a line: x y z r for 4 points\n")
        for line in hairs(count):
            out.write(line + "\n")
    with open(os.path.join(HERE, "hairball.toml"), "w") as out:
        out.write(f"""# A hair ball of {count} round curves (written by benches/hairball_scene.py, which also writes
# benches/hairball.curves) for the performance figures of docs/curves.md:
#   raio render benches/hairball.toml --threads 2

[render]
width = 640
height = 360
spp = 1
background = [0.35, 0.45, 0.6]
ambient = 1
attenuation = "none"

[camera]
eye = [0, 0.6, 4.2]
target = [0, 0, 0]
up = [0, 1, 0]
fov = 40

[[light]]
position = [-4, 7, 5]
color = [1, 1, 1]

[[material]]
name = "hair"
ambient = [0.06, 0.04, 0.02]
diffuse = [0.5, 0.33, 0.15]
specular = 0.4
shininess = 30

[[material]]
name = "skin"
ambient = [0.08, 0.06, 0.05]
diffuse = [0.6, 0.45, 0.4]
specular = 0

[[sphere]]
center = [0, 0, 0]
radius = 1
material = "skin"

[[curve]]
file = "hairball.curves"
material = "hair"
""")


if __name__ == "__main__":
    main()
