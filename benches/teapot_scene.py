#!/usr/bin/env python3
"""Writes the teapot comparison scene twice from one set of numbers:
benches/teapot.pov for POV-Ray 3.7 and scenes/teapot.toml for raio.

    python3 benches/teapot_scene.py      # rewrites both files and benches/teapots.toml

Newell's teapot (its 32 bicubic patches, read from src/geometry/bezier/teapot.rs and turned y up
as raio's `shape = "teapot"` does) on a checkered floor, one point light. POV-Ray gets the
patches as 32 `bicubic_patch` objects (type 1, flatness 0, u_steps and v_steps 5: each patch cut
into 32 x 32 pairs of smooth triangles, POV-Ray's own approximation); raio traces them exactly.
The terms map as in benches/glass_scene.py (whose helpers this reuses); the size, light and
background are the CSG scene's.
"""

import os
import re

from csg_scene import BACKGROUND, HEIGHT, LIGHT, MAX_DEPTH, ROOT, WIDTH
from glass_scene import (arr, fmt, pov_floor, pov_preamble, scale, toml_floor_materials,
                         toml_floor_meshes, toml_twin_header, vec)

EYE, TARGET, VFOV = (2.4, 3.6, 6.4), (0.2, 1.0, 0.0), 40.0
COLOR = (0.8, 0.3, 0.25)
FINISH = {"ambient": 0.1, "diffuse": 0.7, "phong": 0.6, "phong_size": 40}
SCALE, TRANSLATE = 0.8, (0.0, 0.0, 0.0)
STEPS = 5

MAPPING = """\
POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
  bicubic_patch { type 1 flatness 0 u_steps 5 v_steps 5 <16 points> } x 32
                                                     -> [[bezier_patch]] shape = "teapot"
  scale s translate <x, y, z> on the patches         -> scale = s, translate = [x, y, z]
  finish ambient a, diffuse d, pigment c, phong p, phong_size s
                                                     -> k_a = a*c, k_d = d*c, k_s = p, n = s
  max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
  +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
"""


def teapot_nets():
    """The 32 control nets, y up: (x, y, z) of the data -> (x, z, -y), as raio's teapot.rs."""
    text = open(os.path.join(ROOT, "src", "geometry", "bezier", "teapot.rs")).read()
    block = lambda name: text.split(f"const {name}")[1].split("];\n")[0].split("= [", 1)[1]
    verts = [tuple(float(x) for x in v.split(","))
             for v in re.findall(r"\[([-0-9., ]+)\]", block("VERTICES"))]
    patches = [[int(i) for i in p.split(",")] for p in re.findall(r"\[([0-9, ]+)\]", block("PATCHES"))]
    assert len(verts) == 306 and len(patches) == 32
    return [[(verts[i][0], verts[i][2], -verts[i][1]) for i in p] for p in patches]


def write_pov(path):
    o = ["// The teapot comparison scene for POV-Ray 3.7 (written by benches/teapot_scene.py; raio's",
         "// twin is scenes/teapot.toml). Rendered by benches/peers.sh teapot with",
         f"//   povray +Ibenches/teapot.pov +W{WIDTH} +H{HEIGHT} +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB"]
    o += pov_preamble(MAPPING, MAX_DEPTH, BACKGROUND, (EYE, TARGET, VFOV), (WIDTH, HEIGHT))
    o.append(f"light_source {{ {vec(LIGHT['position'])} color rgb {vec(LIGHT['color'])} }}")
    o += pov_floor()
    o.append("union {")
    for net in teapot_nets():
        o.append(f"  bicubic_patch {{ type 1 flatness 0 u_steps {STEPS} v_steps {STEPS}")
        for row in range(4):
            o.append("    " + ", ".join(vec(p) for p in net[4 * row:4 * row + 4]))
        o.append("  }")
    f = FINISH
    o.append(f"  texture {{ pigment {{ rgb {vec(COLOR)} }} finish {{ ambient {fmt(f['ambient'])} "
             f"diffuse {fmt(f['diffuse'])} phong {fmt(f['phong'])} phong_size {f['phong_size']} }} }}")
    o.append(f"  scale {fmt(SCALE)} translate {vec(TRANSLATE)}")
    o.append("}")
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


def write_toml(path):
    o = ["# The teapot comparison scene for raio (written by benches/teapot_scene.py; POV-Ray's twin",
         "# is benches/teapot.pov): Newell's teapot, its 32 bicubic patches traced exactly, on a",
         "# checkered floor, one point light.", "#"]
    o.extend(("# " + line).rstrip() for line in MAPPING.splitlines())
    o += toml_twin_header((WIDTH, HEIGHT), MAX_DEPTH, BACKGROUND, (EYE, TARGET, VFOV), LIGHT)
    o += toml_floor_materials()
    f = FINISH
    o += ["", "[[material]]", 'name = "porcelain"', f"ambient = {arr(scale(COLOR, f['ambient']))}",
          f"diffuse = {arr(scale(COLOR, f['diffuse']))}", f"specular = {fmt(f['phong'])}",
          f"shininess = {f['phong_size']}"]
    o += ["", "[[bezier_patch]]", 'shape = "teapot"', f"scale = {fmt(SCALE)}", f"translate = {arr(TRANSLATE)}",
          'material = "porcelain"']
    o += toml_floor_meshes()
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


def write_hundred(path):
    """The performance scene: 100 teapots (3200 patches) in a 10 x 10 grid, each turned its own
    way, on a plain floor."""
    o = ["# 100 of Newell's teapots (3200 bicubic patches, traced exactly) for the performance figures",
         "# of docs/bezier.md (written by benches/teapot_scene.py):",
         "#   raio render benches/teapots.toml --threads 2", "",
         "[render]", "width = 640", "height = 360", "spp = 1", f"background = {arr(BACKGROUND)}",
         "ambient = 1", 'attenuation = "none"', "",
         "[camera]", "eye = [0, 9, 15]", "target = [0, 0, -1]", "up = [0, 1, 0]", "fov = 45", "",
         "[[light]]", f"position = {arr(LIGHT['position'])}", f"color = {arr(LIGHT['color'])}", ""]
    f = FINISH
    o += ["[[material]]", 'name = "porcelain"', f"ambient = {arr(scale(COLOR, f['ambient']))}",
          f"diffuse = {arr(scale(COLOR, f['diffuse']))}", f"specular = {fmt(f['phong'])}",
          f"shininess = {f['phong_size']}", "", "[[plane]]", ""]
    for i in range(10):
        for k in range(10):
            o += ["[[bezier_patch]]", 'shape = "teapot"', "scale = 0.35",
                  f"rotate = [0, {(37 * (10 * i + k)) % 360}, 0]",
                  f"translate = {arr((2.2 * (k - 4.5), 0.0, 2.0 * (i - 4.5) - 1.0))}",
                  'material = "porcelain"', ""]
    with open(path, "w") as out:
        out.write("\n".join(o))


if __name__ == "__main__":
    write_pov(os.path.join(ROOT, "benches", "teapot.pov"))
    write_toml(os.path.join(ROOT, "scenes", "teapot.toml"))
    write_hundred(os.path.join(ROOT, "benches", "teapots.toml"))
