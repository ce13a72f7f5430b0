#!/usr/bin/env python3
"""Writes the CSG comparison scene twice from one set of numbers:
benches/csg.pov for POV-Ray 3.7 and scenes/csg.toml for raio.

    python3 benches/csg_scene.py      # rewrites both files (deterministic)

A glass sphere with a box bitten out of it (difference), a glass lens (the intersection of two
spheres), an opaque box drilled by a cylinder (difference) with a red sphere merged on top,
an opaque union of a torus and a cone, a checkered floor and one point light. The terms map
as in benches/glass_scene.py (whose helpers this reuses); the mapping is in both files' header.
"""
import os

from glass_scene import (arr, fmt, pov_floor, pov_preamble, scale, toml_floor_materials, toml_floor_meshes,
                         toml_twin_header, vec)

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

WIDTH, HEIGHT = 640, 360
MAX_DEPTH = 10
BACKGROUND = (0.35, 0.45, 0.6)
EYE, TARGET, VFOV = (0.0, 2.6, 7.5), (0.0, 0.8, 0.0), 40.0
LIGHT = {"position": (-4.0, 7.0, 5.0), "color": (1.0, 1.0, 1.0)}
GLASS_PHONG, GLASS_PHONG_SIZE, IOR = 0.8, 200, 1.5
TINT = (0.85, 0.95, 1.0)
OPAQUE_FINISH = {"ambient": 0.1, "diffuse": 0.7, "phong": 0.6, "phong_size": 40}
COLORS = {"copper": (0.85, 0.45, 0.25), "red": (0.9, 0.2, 0.2), "gold": (0.95, 0.75, 0.2),
          "teal": (0.2, 0.6, 0.6)}
# Each solid: (csg operation, material, operands); an operand is (kind, numbers, own material).
BITE = ("difference", "glass", [
    ("sphere", {"center": (-1.5, 0.85, 0.5), "radius": 0.85}, None),
    ("box", {"min": (-1.5, 0.85, 0.5), "max": (-0.4, 2.0, 1.6)}, None),
])
LENS = ("intersection", "glass", [
    ("sphere", {"center": (1.35, 0.8, 0.9), "radius": 0.9}, None),
    ("sphere", {"center": (1.35, 0.8, 0.1), "radius": 0.9}, None),
])
DRILLED = ("merge", "copper", [
    ("difference", None, [
        ("box", {"min": (-0.55, 0.0, -1.7), "max": (0.55, 1.1, -0.6)}, None),
        ("cylinder", {"base": (0.0, 0.55, -2.0), "cap": (0.0, 0.55, -0.3), "radius": 0.35}, None),
    ]),
    ("sphere", {"center": (0.0, 1.1, -1.15), "radius": 0.4}, "red"),
])
RING = ("union", "gold", [
    ("torus", {"center": (2.4, 0.25, -1.6), "major": 0.6, "minor": 0.2}, None),
    ("cone", {"base": (2.4, 0.0, -1.6), "cap": (2.4, 1.4, -1.6), "radius": 0.45}, "teal"),
])
SOLIDS = [BITE, LENS, DRILLED, RING]

MAPPING = """\
POV-Ray term -> raio term (the same numbers in both files; as in benches/glass_scene.py):
  union / merge / intersection / difference { A B }  -> [[csg]] operation, [[csg.operand]]s
  texture on the CSG, texture on an operand          -> the csg's material, the operand's own
  box { min, max }, sphere, cylinder, cone, torus    -> box, sphere, cylinder, cone, torus
  finish ambient a, diffuse d, pigment c, phong p, phong_size s
                                                     -> k_a = a*c, k_d = d*c, k_s = p, n = s
  pigment rgbf <r,g,b,1>, interior ior n, reflection { 0, 1 fresnel on }, conserve_energy
                                                     -> transmission = [r,g,b], ior = n
  max_trace_level N+1, adc_bailout 1e-3              -> max_depth = N
  +AM1 +A0.0 +R2 -J                                  -> spp = 5, pattern = "center-grid"
"""


def pov_operand(kind, p):
    if kind == "sphere":
        return f"sphere {{ {vec(p['center'])}, {fmt(p['radius'])} }}"
    if kind == "box":
        return f"box {{ {vec(p['min'])}, {vec(p['max'])} }}"
    if kind == "cylinder":
        return f"cylinder {{ {vec(p['base'])}, {vec(p['cap'])}, {fmt(p['radius'])} }}"
    if kind == "cone":
        return f"cone {{ {vec(p['base'])}, {fmt(p['radius'])}, {vec(p['cap'])}, 0 }}"
    # POV-Ray's torus lies in its xz plane around y, like raio's.
    return f"torus {{ {fmt(p['major'])}, {fmt(p['minor'])} translate {vec(p['center'])} }}"


def pov_texture(material):
    if material == "glass":
        return (f"texture {{ pigment {{ rgbf <{', '.join(fmt(x) for x in TINT)}, 1> }} "
                f"finish {{ ambient 0 diffuse 0 phong {fmt(GLASS_PHONG)} phong_size {GLASS_PHONG_SIZE} "
                f"reflection {{ 0, 1 fresnel on }} conserve_energy }} }} interior {{ ior {fmt(IOR)} }}")
    f = OPAQUE_FINISH
    return (f"texture {{ pigment {{ rgb {vec(COLORS[material])} }} finish {{ ambient {fmt(f['ambient'])} "
            f"diffuse {fmt(f['diffuse'])} phong {fmt(f['phong'])} phong_size {f['phong_size']} }} }}")


def pov_solid(op, material, operands, depth=0):
    pad = "  " * depth
    lines = [f"{pad}{op} {{"]
    for kind, p, own in operands:
        if kind in ("union", "merge", "intersection", "difference"):
            lines += pov_solid(kind, p, own, depth + 1)  # (operation, material, operands)
        else:
            texture = f" {pov_texture(own)}" if own else ""
            lines.append(f"{pad}  {pov_operand(kind, p)[:-2]}{texture} }}")
    if material:
        lines.append(f"{pad}  {pov_texture(material)}")
    lines.append(f"{pad}}}")
    return lines


def pov_head(comment, mapping, view):
    """A twin scene's POV-Ray lines before its objects: the `comment` lines, the preamble with the
    `mapping`, the light and the checkered floor."""
    o = list(comment)
    o += pov_preamble(mapping, MAX_DEPTH, BACKGROUND, view, (WIDTH, HEIGHT))
    o.append(f"light_source {{ {vec(LIGHT['position'])} color rgb {vec(LIGHT['color'])} }}")
    return o + pov_floor()


def write_pov(path):
    o = pov_head(["// The CSG comparison scene for POV-Ray 3.7 (written by benches/csg_scene.py; raio's twin",
                  "// is scenes/csg.toml). Rendered by benches/peers.sh csg with",
                  f"//   povray +Ibenches/csg.pov +W{WIDTH} +H{HEIGHT} +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB"],
                 MAPPING, (EYE, TARGET, VFOV))
    for op, material, operands in SOLIDS:
        o += pov_solid(op, material, operands)
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


def toml_operands(operands, prefix):
    o = []
    for kind, p, own in operands:
        o.append("")
        o.append(f"[[{prefix}operand]]")
        if kind in ("union", "merge", "intersection", "difference"):
            # (operation, material, operands), as in SOLIDS.
            o.append(f'csg = {{ operation = "{kind}", operand = [')
            for k, q, m in own:
                mat = f', material = "{m}"' if m else ""
                o.append(f"    {{ {toml_shape(k, q)}{mat} }},")
            o.append("] }")
            if p:
                o.append(f'material = "{p}"')
            continue
        o.append(toml_shape(kind, p))
        if own:
            o.append(f'material = "{own}"')
    return o


def toml_shape(kind, p):
    if kind == "sphere":
        return f"sphere = {{ center = {arr(p['center'])}, radius = {fmt(p['radius'])} }}"
    if kind == "box":
        return f"box = {{ min = {arr(p['min'])}, max = {arr(p['max'])} }}"
    if kind == "cylinder":
        return (f"cylinder = {{ base = {arr(p['base'])}, cap = {arr(p['cap'])}, "
                f"radius = {fmt(p['radius'])} }}")
    if kind == "cone":
        return (f"cone = {{ base = {arr(p['base'])}, cap = {arr(p['cap'])}, "
                f"base_radius = {fmt(p['radius'])}, cap_radius = 0 }}")
    return (f"torus = {{ center = {arr(p['center'])}, major_radius = {fmt(p['major'])}, "
            f"minor_radius = {fmt(p['minor'])} }}")


def toml_head(comment, mapping, view):
    """A twin scene's TOML lines before its objects: the `comment` lines and the `mapping` as
    comments, the settings, camera and light, the floor's, glass's and COLORS' materials."""
    o = list(comment)
    o.extend(("# " + line).rstrip() for line in mapping.splitlines())
    o += toml_twin_header((WIDTH, HEIGHT), MAX_DEPTH, BACKGROUND, view, LIGHT)
    o += toml_floor_materials()
    o += ["", "[[material]]", 'name = "glass"', "ambient = 0", "diffuse = 0", f"specular = {fmt(GLASS_PHONG)}",
          f"shininess = {GLASS_PHONG_SIZE}", f"transmission = {arr(TINT)}", f"ior = {fmt(IOR)}"]
    f = OPAQUE_FINISH
    for name, c in COLORS.items():
        o += ["", "[[material]]", f'name = "{name}"', f"ambient = {arr(scale(c, f['ambient']))}",
              f"diffuse = {arr(scale(c, f['diffuse']))}", f"specular = {fmt(f['phong'])}",
              f"shininess = {f['phong_size']}"]
    return o


def write_toml(path):
    o = toml_head(["# The CSG comparison scene for raio (written by benches/csg_scene.py; POV-Ray's twin is",
                   "# benches/csg.pov): a glass sphere with a box bitten out, a glass lens, a drilled copper",
                   "# box merged with a red ball, a torus and cone union, a checkered floor, one point light.",
                   "#"], MAPPING, (EYE, TARGET, VFOV))
    for op, material, operands in SOLIDS:
        o += ["", "[[csg]]", f'operation = "{op}"', f'material = "{material}"']
        o += toml_operands(operands, "csg.")
    o += toml_floor_meshes()
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


if __name__ == "__main__":
    write_pov(os.path.join(ROOT, "benches", "csg.pov"))
    write_toml(os.path.join(ROOT, "scenes", "csg.toml"))
