#!/usr/bin/env python3
"""Writes the curves comparison scene twice from one set of numbers:
benches/curves.pov for POV-Ray 3.7 and scenes/curves.toml for raio.

    python3 benches/curves_scene.py      # rewrites both files

Three sphere sweeps of varying radius on a checkered floor, one point light casting their
shadows. Both take the control points and radii as a uniform cubic B-spline (POV-Ray's
`sphere_sweep { b_spline ... }`, raio's `[[curve]] basis = "bspline"`, which converts each span
to a Bézier segment exactly; the radius follows the same spline in both). The terms map as in
benches/glass_scene.py (whose helpers this reuses); the size, light and background are the CSG
scene's.
"""

import math
import os

from csg_scene import BACKGROUND, HEIGHT, LIGHT, MAX_DEPTH, ROOT, WIDTH
from glass_scene import (arr, fmt, pov_floor, pov_preamble, scale, toml_floor_materials,
                         toml_floor_meshes, toml_twin_header, vec)

EYE, TARGET, VFOV = (0.0, 3.2, 7.5), (0.0, 0.9, 0.0), 40.0
FINISH = {"ambient": 0.1, "diffuse": 0.7, "phong": 0.5, "phong_size": 30}


def arch():
    """An arch over the floor, thick at its feet and thin at its top."""
    pts = [(-2.6, -0.3, 0.6), (-2.4, 0.0, 0.6), (-2.0, 1.6, 0.3), (-1.0, 2.2, 0.0),
           (0.0, 1.2, -0.3), (0.8, 0.0, -0.2), (1.0, -0.3, -0.2)]
    radii = [0.32, 0.3, 0.22, 0.12, 0.2, 0.28, 0.3]
    return pts, radii, (0.85, 0.35, 0.2)


def spiral():
    """A rising spiral that tapers from 0.18 to 0.04."""
    pts, radii = [], []
    for k in range(11):
        a = 0.9 * k
        pts.append((1.6 + 0.7 * math.cos(a), 0.15 + 0.2 * k, 0.4 + 0.7 * math.sin(a)))
        radii.append(0.18 - 0.014 * k)
    return pts, radii, (0.25, 0.55, 0.85)


def worm():
    """A worm lying on the floor, swelling in the middle."""
    pts, radii = [], []
    for k in range(8):
        x = -1.4 + 0.45 * k
        pts.append((x, 0.16 + 0.08 * math.sin(1.7 * k), 1.9 + 0.35 * math.sin(1.3 * k)))
        radii.append(0.1 + 0.07 * math.sin(math.pi * k / 7))
    return pts, radii, (0.3, 0.75, 0.3)


CURVES = [("arch", arch()), ("spiral", spiral()), ("worm", worm())]

MAPPING = """\
POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
  sphere_sweep { b_spline n, <p1>, r1, ... <pn>, rn tolerance 1e-6 }
                                                     -> [[curve]] basis = "bspline", kind = "round",
                                                        points = [p1 ... pn], radii = [r1 ... rn]
  finish ambient a, diffuse d, pigment c, phong p, phong_size s
                                                     -> k_a = a*c, k_d = d*c, k_s = p, n = s
  max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
  +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
"""


def write_pov(path):
    o = ["// The curves comparison scene for POV-Ray 3.7 (written by benches/curves_scene.py; raio's",
         "// twin is scenes/curves.toml). Rendered by benches/peers.sh curves with",
         f"//   povray +Ibenches/curves.pov +W{WIDTH} +H{HEIGHT} +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB"]
    o += pov_preamble(MAPPING, MAX_DEPTH, BACKGROUND, (EYE, TARGET, VFOV), (WIDTH, HEIGHT))
    o.append(f"light_source {{ {vec(LIGHT['position'])} color rgb {vec(LIGHT['color'])} }}")
    o += pov_floor()
    f = FINISH
    for _, (pts, radii, color) in CURVES:
        o.append(f"sphere_sweep {{ b_spline {len(pts)},")
        o += [f"  {vec(p)}, {fmt(r)}," for p, r in zip(pts, radii)]
        o[-1] = o[-1].rstrip(",")
        o.append("  tolerance 1e-6")
        o.append(f"  texture {{ pigment {{ rgb {vec(color)} }} finish {{ ambient {fmt(f['ambient'])} "
                 f"diffuse {fmt(f['diffuse'])} phong {fmt(f['phong'])} phong_size {f['phong_size']} }} }}")
        o.append("}")
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


def write_toml(path):
    o = ["# The curves comparison scene for raio (written by benches/curves_scene.py; POV-Ray's twin",
         "# is benches/curves.pov): three round B-spline curves (sphere sweeps) of varying radius",
         "# on a checkered floor, one point light casting their shadows.", "#"]
    o.extend(("# " + line).rstrip() for line in MAPPING.splitlines())
    o += toml_twin_header((WIDTH, HEIGHT), MAX_DEPTH, BACKGROUND, (EYE, TARGET, VFOV), LIGHT)
    o += toml_floor_materials()
    f = FINISH
    for name, (_, _, color) in CURVES:
        o += ["", "[[material]]", f'name = "{name}"', f"ambient = {arr(scale(color, f['ambient']))}",
              f"diffuse = {arr(scale(color, f['diffuse']))}", f"specular = {fmt(f['phong'])}",
              f"shininess = {f['phong_size']}"]
    for name, (pts, radii, _) in CURVES:
        o += ["", "[[curve]]", 'basis = "bspline"', 'kind = "round"',
              "points = [" + ", ".join(arr(p) for p in pts) + "]",
              "radii = " + arr(radii), f'material = "{name}"']
    o += toml_floor_meshes()
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


if __name__ == "__main__":
    write_pov(os.path.join(ROOT, "benches", "curves.pov"))
    write_toml(os.path.join(ROOT, "scenes", "curves.toml"))
