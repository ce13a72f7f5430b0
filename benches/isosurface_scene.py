#!/usr/bin/env python3
"""Writes the implicit-surface comparison scene twice from one set of numbers:
benches/isosurface.pov for POV-Ray 3.7 and scenes/isosurface.toml for raio.

    python3 benches/isosurface_scene.py      # rewrites both files (deterministic)

A wobbly ball (an isosurface of f_sphere plus a product of sines, with max_gradient), a ring
(an isosurface of f_torus), a glass blob of three components, a checkered floor and one point
light. The settings, light, floor and materials are the CSG scene's (benches/csg_scene.py, whose
helpers this reuses); the mapping of terms is in both files' header.
"""
import os

from csg_scene import MAPPING as CSG_MAPPING
from csg_scene import HEIGHT, WIDTH, pov_head, pov_texture, toml_head
from glass_scene import toml_floor_meshes
from glass_scene import arr, fmt, vec

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

VIEW = ((0.0, 2.4, 6.5), (0.0, 0.7, 0.0), 40.0)
# POV-Ray's isosurface accuracy (its root tolerance along the ray): tight, so that both
# renderers put the surface at the same place.
ACCURACY = 1e-5
ISOSURFACES = [
    {"name": "wobbly ball", "material": "copper",
     "function": "f_sphere(x, y, z, 0.75) + 0.06*sin(9*x)*sin(9*y)*sin(9*z)",
     "max_gradient": 2.0, "min": (-1.0, -1.0, -1.0), "max": (1.0, 1.0, 1.0),
     "translate": (-1.35, 0.85, 0.0)},
    {"name": "ring", "material": "gold", "function": "f_torus(x, y, z, 0.55, 0.18)",
     "max_gradient": 1.1, "min": (-0.8, -0.25, -0.8), "max": (0.8, 0.25, 0.8),
     "translate": (0.2, 0.18, -1.6)},
]
BLOB = {"name": "glass blob", "threshold": 0.5, "translate": (1.3, 0.62, 0.3),
        "components": [((0.0, 0.0, 0.0), 0.8, 1.0), ((0.5, 0.3, 0.0), 0.6, 1.0),
                       ((-0.25, 0.45, 0.35), 0.5, 1.0)]}

# The mapping of terms: the CSG scene's first line, these lines in place of its CSG ones, then
# its lines on finishes, glass and settings.
MAPPING = "\n".join([CSG_MAPPING.splitlines()[0], """\
  isosurface { function { F } contained_by { box { A, B } } max_gradient G }
                                                     -> [[isosurface]] function = "F",
                                                        contained_by = { min = A, max = B },
                                                        max_gradient = G (accuracy: POV-Ray only)
  blob { threshold T sphere { C, R, strength S } }   -> [[blob]] threshold = T,
                                                        [[blob.component]] center, radius, strength"""]
                    + CSG_MAPPING.splitlines()[4:]) + "\n"


def pov_lines():
    o = pov_head(["// The implicit-surface comparison scene for POV-Ray 3.7 (written by",
                  "// benches/isosurface_scene.py; raio's twin is scenes/isosurface.toml). Rendered by",
                  "// benches/peers.sh isosurface with",
                  f"//   povray +Ibenches/isosurface.pov +W{WIDTH} +H{HEIGHT} +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB"],
                 MAPPING, VIEW)
    o.append('#include "functions.inc"')
    for s in ISOSURFACES:
        o.append(f"isosurface {{ // {s['name']}")
        o.append(f"  function {{ {s['function']} }}")
        o.append(f"  contained_by {{ box {{ {vec(s['min'])}, {vec(s['max'])} }} }}")
        o.append(f"  threshold 0 max_gradient {fmt(s['max_gradient'])} accuracy {ACCURACY:g}")
        o.append(f"  {pov_texture(s['material'])}")
        o.append(f"  translate {vec(s['translate'])}")
        o.append("}")
    o.append(f"blob {{ // {BLOB['name']}")
    o.append(f"  threshold {fmt(BLOB['threshold'])}")
    for c, r, k in BLOB["components"]:
        o.append(f"  sphere {{ {vec(c)}, {fmt(r)}, strength {fmt(k)} }}")
    o.append(f"  {pov_texture('glass')}")
    o.append(f"  translate {vec(BLOB['translate'])}")
    o.append("}")
    return o


def toml_lines():
    o = toml_head(["# The implicit-surface comparison scene for raio (written by benches/isosurface_scene.py;",
                   "# POV-Ray's twin is benches/isosurface.pov): a wobbly ball and a ring (isosurfaces with",
                   "# max_gradient), a glass blob of three components, a checkered floor, one point light.",
                   "#"], MAPPING, VIEW)
    for s in ISOSURFACES:
        o += ["", "[[isosurface]]", f'name = "{s["name"]}"', f'function = "{s["function"]}"',
              f"max_gradient = {fmt(s['max_gradient'])}",
              f"contained_by = {{ min = {arr(s['min'])}, max = {arr(s['max'])} }}",
              f"translate = {arr(s['translate'])}", f'material = "{s["material"]}"']
    o += ["", "[[blob]]", f'name = "{BLOB["name"]}"', f"threshold = {fmt(BLOB['threshold'])}",
          f"translate = {arr(BLOB['translate'])}", 'material = "glass"']
    for c, r, k in BLOB["components"]:
        o += ["", "[[blob.component]]", f"center = {arr(c)}", f"radius = {fmt(r)}", f"strength = {fmt(k)}"]
    return o + toml_floor_meshes()


if __name__ == "__main__":
    for lines, folder, name in [(pov_lines(), "benches", "isosurface.pov"),
                                (toml_lines(), "scenes", "isosurface.toml")]:
        with open(os.path.join(ROOT, folder, name), "w") as out:
            out.write("\n".join(lines) + "\n")
