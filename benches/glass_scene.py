#!/usr/bin/env python3
"""Writes the glass comparison scene twice from one set of numbers:
benches/glass.pov for POV-Ray 3.7 and scenes/glass_peers.toml for raio.

    python3 benches/glass_scene.py      # rewrites both files (deterministic)

Two glass spheres (a solid, slightly tinted one and a hollow shell with an air core), three
Phong spheres, a mirror standing behind them, a checkered floor and one rectangular area light
sampled on a regular grid. The mapping of each POV-Ray term onto raio's is written into the
header of both files.
"""
import math
import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

WIDTH, HEIGHT = 640, 360
MAX_DEPTH = 10  # raio's bounces; POV-Ray's max_trace_level counts the primary ray too
BACKGROUND = (0.35, 0.45, 0.6)
EYE, TARGET, VFOV = (0.0, 2.2, 7.5), (0.0, 0.7, 0.0), 40.0
LIGHT = {"center": (-3.0, 6.0, 4.0), "axis1": (2.0, 0.0, 0.0), "axis2": (0.0, 0.0, 2.0),
         "color": (1.0, 1.0, 1.0), "grid": (4, 4)}
# The floor: unit squares over [X0, X1] x [Z0, Z1] at y = 0; square (i, k) (its corner at x = i,
# z = k) has colour CHECKER[(i + k) % 2], as POV-Ray's checker pigment.
X0, X1, Z0, Z1 = -10, 10, -12, 14
CHECKER = ((0.85, 0.85, 0.8), (0.12, 0.16, 0.3))
FLOOR_FINISH = {"ambient": 0.1, "diffuse": 0.7}
# The mirror: a rectangle in the plane z = MIRROR_Z facing +z.
MIRROR = {"x": (-4.0, 4.0), "y": (0.0, 3.0), "z": -3.5, "reflection": 0.9}
GLASS_PHONG, GLASS_PHONG_SIZE = 0.8, 200
SOLID = {"center": (-1.25, 0.8, 0.6), "radius": 0.8, "ior": 1.5, "filter": (0.75, 0.9, 1.0)}
HOLLOW = {"center": (1.25, 0.8, 0.9), "radius": 0.8, "inner": 0.68, "ior": 1.5}
SPHERES = [  # centre, radius, pigment; finish ambient 0.1 diffuse 0.7 phong 0.6 phong_size 40
    ((-0.4, 0.5, -1.6), 0.5, (0.9, 0.25, 0.2)),
    ((1.6, 0.6, -1.9), 0.6, (0.25, 0.7, 0.3)),
    ((-2.6, 0.45, -1.2), 0.45, (0.95, 0.75, 0.2)),
]
SPHERE_FINISH = {"ambient": 0.1, "diffuse": 0.7, "phong": 0.6, "phong_size": 40}

MAPPING = """\
POV-Ray term -> raio term (the same numbers in both files):
  global_settings ambient_light 1     -> [render] ambient = 1
  finish ambient a, pigment c         -> k_a = a*c (material ambient)
  finish diffuse d, pigment c         -> k_d = d*c (material diffuse)
  finish phong p, phong_size s        -> k_s = p (white), n = s (specular, shininess)
  finish reflection { r }             -> k_r = r (reflectivity), angle-independent
  no fade_distance/fade_power         -> [render] attenuation = "none"
  checker c0, c1 (unit cubes)         -> floor squares of two materials (two meshes)
  pigment rgbf <r,g,b,1>, interior ior n, reflection { 0, 1 fresnel on }, conserve_energy
                                      -> transmission = [r,g,b], ior = n: exact unpolarised
                                         Fresnel R, R*reflected + (1-R)*colour*refracted
                                         at every surface, total internal reflection
  difference { sphere R, sphere r }   -> sphere R of glass + sphere r of air (ior 1,
                                         transmission 1, the glass's phong): nested media
  shadow through filter pigment       -> filtered shadow (product of transmission colours)
  area_light a1, a2, n1, n2 (no jitter, no adaptive, area_illumination on)
                                      -> [[light]] type = "rect", axis1, axis2, grid = [n1, n2]
                                         (n1, n2 powers of two: only then does POV-Ray's
                                         recursive 4-corner averaging weigh every point alike)
  max_trace_level N+1, adc_bailout 1e-3 -> max_depth = N, contribution cut-off 1e-3
  +AM1 +A0.0 +R2 -J                   -> spp = 5, pattern = "center-grid"
"""


def fmt(v):
    return f"{v:.6g}"


def vec(v):
    return "<" + ", ".join(fmt(x) for x in v) + ">"


def arr(v):
    return "[" + ", ".join(fmt(x) for x in v) + "]"


def scale(c, k):
    return tuple(x * k for x in c)


def pov_preamble(mapping, max_depth, background, view, size):
    """The mapping as comments, the version, global settings, background and camera (the
    horizontal angle POV-Ray takes from raio's vertical field of view) of a twin scene."""
    (eye, target, vfov), (width, height) = view, size
    hfov = 2 * math.degrees(math.atan(math.tan(math.radians(vfov / 2)) * width / height))
    o = ["// " + line for line in mapping.splitlines()]
    o.append("#version 3.7;")
    o.append(f"global_settings {{ assumed_gamma 1.0 max_trace_level {max_depth + 1} adc_bailout 0.001 "
             "ambient_light rgb 1 }")
    o.append(f"background {{ rgb {vec(background)} }}")
    o.append("camera { perspective")
    o.append(f"  location {vec(eye)}")
    o.append("  up y  right -x*image_width/image_height  sky y")
    o.append(f"  angle {hfov:.6f}   // horizontal; = vertical {fmt(vfov)} deg at {width}:{height}")
    o.append(f"  look_at {vec(target)}")
    o.append("}")
    return o


def write_pov(path):
    o = []
    o.append("// The glass comparison scene for POV-Ray 3.7 (written by benches/glass_scene.py;")
    o.append("// raio's twin is scenes/glass_peers.toml). Rendered by benches/peers.sh with")
    o.append(f"//   povray +Ibenches/glass.pov +W{WIDTH} +H{HEIGHT} +AM1 +A0.0 +R2 -J +WT2 File_Gamma=sRGB")
    o.extend(pov_preamble(MAPPING, MAX_DEPTH, BACKGROUND, (EYE, TARGET, VFOV), (WIDTH, HEIGHT)))
    n1, n2 = LIGHT["grid"]
    o.append(f"light_source {{ {vec(LIGHT['center'])} color rgb {vec(LIGHT['color'])}")
    o.append(f"  area_light {vec(LIGHT['axis1'])}, {vec(LIGHT['axis2'])}, {n1}, {n2}  area_illumination on")
    o.append("}")
    # checker's colour is the parity of floor(x) + floor(y) + floor(z); moving it down by 0.5 keeps
    # the floor (y = 0) inside one layer of cubes, so square (i, k) takes colour (i + k) % 2. (An
    # x and z offset of 0.001, against the Small_Tolerance of POV-Ray 3.6's checker, made the
    # images differ along the square edges: 3.7 has no such offset.)
    o.append("plane { y, 0")
    o.append(f"  clipped_by {{ box {{ <{X0}, -1, {Z0}>, <{X1}, 1, {Z1}> }} }}")
    o.append(f"  texture {{ pigment {{ checker rgb {vec(CHECKER[0])}, rgb {vec(CHECKER[1])} "
             "translate <0, -0.5, 0> }")
    o.append(f"    finish {{ ambient {fmt(FLOOR_FINISH['ambient'])} diffuse {fmt(FLOOR_FINISH['diffuse'])} }} }}")
    o.append("}")
    (xa, xb), (ya, yb), z = MIRROR["x"], MIRROR["y"], MIRROR["z"]
    a, b, c, d = (xa, ya, z), (xb, ya, z), (xb, yb, z), (xa, yb, z)
    o.append(f"mesh {{ triangle {{ {vec(a)}, {vec(b)}, {vec(c)} }} triangle {{ {vec(a)}, {vec(c)}, {vec(d)} }}")
    o.append(f"  texture {{ pigment {{ rgb 1 }} finish {{ ambient 0 diffuse 0 reflection {{ {fmt(MIRROR['reflection'])} }} }} }}")
    o.append("}")
    glass_finish = (f"finish {{ ambient 0 diffuse 0 phong {fmt(GLASS_PHONG)} phong_size {GLASS_PHONG_SIZE} "
                    "reflection { 0, 1 fresnel on } conserve_energy }")
    o.append(f"sphere {{ {vec(SOLID['center'])}, {fmt(SOLID['radius'])}")
    o.append(f"  texture {{ pigment {{ rgbf <{', '.join(fmt(x) for x in SOLID['filter'])}, 1> }} {glass_finish} }}")
    o.append(f"  interior {{ ior {fmt(SOLID['ior'])} }}")
    o.append("}")
    o.append("difference {")
    o.append(f"  sphere {{ {vec(HOLLOW['center'])}, {fmt(HOLLOW['radius'])} }}")
    o.append(f"  sphere {{ {vec(HOLLOW['center'])}, {fmt(HOLLOW['inner'])} }}")
    o.append(f"  texture {{ pigment {{ rgbf <1, 1, 1, 1> }} {glass_finish} }}")
    o.append(f"  interior {{ ior {fmt(HOLLOW['ior'])} }}")
    o.append("}")
    f = SPHERE_FINISH
    for center, radius, color in SPHERES:
        o.append(f"sphere {{ {vec(center)}, {fmt(radius)} texture {{ pigment {{ rgb {vec(color)} }} "
                 f"finish {{ ambient {fmt(f['ambient'])} diffuse {fmt(f['diffuse'])} phong {fmt(f['phong'])} "
                 f"phong_size {f['phong_size']} }} }} }}")
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


def floor_mesh(parity):
    positions, triangles = [], []
    for i in range(X0, X1):
        for k in range(Z0, Z1):
            if (i + k) % 2 != parity:
                continue
            base = len(positions)
            positions += [(i, 0, k), (i, 0, k + 1), (i + 1, 0, k + 1), (i + 1, 0, k)]
            triangles += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return positions, triangles


def pov_floor():
    """The checkered floor of the twin scenes as POV-Ray lines (see write_pov for the checker's
    offset)."""
    return ["plane { y, 0",
            f"  clipped_by {{ box {{ <{X0}, -1, {Z0}>, <{X1}, 1, {Z1}> }} }}",
            f"  texture {{ pigment {{ checker rgb {vec(CHECKER[0])}, rgb {vec(CHECKER[1])} "
            "translate <0, -0.5, 0> }",
            f"    finish {{ ambient {fmt(FLOOR_FINISH['ambient'])} diffuse {fmt(FLOOR_FINISH['diffuse'])} }} }}",
            "}"]


def toml_twin_header(size, max_depth, background, view, light):
    """The [render], [camera] and point [[light]] tables of a twin scene whose POV-Ray side uses
    +AM1 +A0.0 +R2 (5 camera rays per pixel on a centred grid) and ambient_light 1."""
    (width, height), (eye, target, vfov) = size, view
    return ["", "[render]", f"width = {width}", f"height = {height}", "spp = 5", 'pattern = "center-grid"',
            f"max_depth = {max_depth}", f"background = {arr(background)}", "ambient = 1",
            'attenuation = "none"', "", "[camera]", f"eye = {arr(eye)}", f"target = {arr(target)}",
            "up = [0, 1, 0]", f"fov = {fmt(vfov)}", "", "[[light]]", f"position = {arr(light['position'])}",
            f"color = {arr(light['color'])}"]


def toml_floor_materials():
    """The floor's two materials, "floor 0" and "floor 1", as TOML lines."""
    o, ff = [], FLOOR_FINISH
    for n, c in enumerate(CHECKER):
        o += ["", "[[material]]", f'name = "floor {n}"', f"ambient = {arr(scale(c, ff['ambient']))}",
              f"diffuse = {arr(scale(c, ff['diffuse']))}", "specular = 0"]
    return o


def toml_floor_meshes():
    """The floor's squares as two TOML meshes, one per checker colour."""
    o = []
    for parity in (0, 1):
        positions, triangles = floor_mesh(parity)
        o += ["", "[[mesh]]", f'name = "floor {parity}"', "positions = ["]
        o += ["    " + ", ".join(arr(p) for p in positions[j:j + 8]) + "," for j in range(0, len(positions), 8)]
        o += ["]", "triangles = ["]
        o += ["    " + ", ".join(arr(t) for t in triangles[j:j + 8]) + "," for j in range(0, len(triangles), 8)]
        o += ["]", f'material = "floor {parity}"']
    return o


def write_toml(path):
    o = []
    o.append("# The glass comparison scene for raio (written by benches/glass_scene.py; POV-Ray's twin is")
    o.append("# benches/glass.pov): glass spheres (one solid and tinted, one hollow), an area light on a")
    o.append("# regular grid, a checkered floor and a mirror. benches/peers.sh renders both and compares.")
    o.append("#")
    o.extend(("# " + line).rstrip() for line in MAPPING.splitlines())
    o.append("")
    o.append("[render]")
    o.append(f"width = {WIDTH}")
    o.append(f"height = {HEIGHT}")
    o.append("spp = 5")
    o.append('pattern = "center-grid"')
    o.append(f"max_depth = {MAX_DEPTH}")
    o.append(f"background = {arr(BACKGROUND)}")
    o.append("ambient = 1")
    o.append('attenuation = "none"')
    o.append("")
    o.append("[camera]")
    o.append(f"eye = {arr(EYE)}")
    o.append(f"target = {arr(TARGET)}")
    o.append("up = [0, 1, 0]")
    o.append(f"fov = {fmt(VFOV)}")
    o.append("")
    o.append("[[light]]")
    o.append('type = "rect"')
    o.append(f"position = {arr(LIGHT['center'])}")
    o.append(f"axis1 = {arr(LIGHT['axis1'])}")
    o.append(f"axis2 = {arr(LIGHT['axis2'])}")
    o.append(f"color = {arr(LIGHT['color'])}")
    o.append(f"grid = {list(LIGHT['grid'])}")
    ff = FLOOR_FINISH
    for n, c in enumerate(CHECKER):
        o.append("")
        o.append("[[material]]")
        o.append(f'name = "floor {n}"')
        o.append(f"ambient = {arr(scale(c, ff['ambient']))}")
        o.append(f"diffuse = {arr(scale(c, ff['diffuse']))}")
        o.append("specular = 0")
    o.append("")
    o.append("[[material]]")
    o.append('name = "mirror"')
    o.append("ambient = 0")
    o.append("diffuse = 0")
    o.append("specular = 0")
    o.append(f"reflectivity = {fmt(MIRROR['reflection'])}")
    for name, t, ior in (("tinted glass", SOLID["filter"], SOLID["ior"]), ("glass", (1, 1, 1), HOLLOW["ior"]),
                         ("air", (1, 1, 1), 1.0)):
        o.append("")
        o.append("[[material]]")
        o.append(f'name = "{name}"')
        o.append("ambient = 0")
        o.append("diffuse = 0")
        o.append(f"specular = {fmt(GLASS_PHONG)}")
        o.append(f"shininess = {GLASS_PHONG_SIZE}")
        o.append(f"transmission = {arr(t)}")
        o.append(f"ior = {fmt(ior)}")
    f = SPHERE_FINISH
    for n, (_, _, c) in enumerate(SPHERES):
        o.append("")
        o.append("[[material]]")
        o.append(f'name = "sphere {n}"')
        o.append(f"ambient = {arr(scale(c, f['ambient']))}")
        o.append(f"diffuse = {arr(scale(c, f['diffuse']))}")
        o.append(f"specular = {fmt(f['phong'])}")
        o.append(f"shininess = {f['phong_size']}")
    for center, radius, material in ((SOLID["center"], SOLID["radius"], "tinted glass"),
                                     (HOLLOW["center"], HOLLOW["radius"], "glass"),
                                     (HOLLOW["center"], HOLLOW["inner"], "air")):
        o.append("")
        o.append("[[sphere]]")
        o.append(f"center = {arr(center)}")
        o.append(f"radius = {fmt(radius)}")
        o.append(f'material = "{material}"')
    for n, (center, radius, _) in enumerate(SPHERES):
        o.append("")
        o.append("[[sphere]]")
        o.append(f"center = {arr(center)}")
        o.append(f"radius = {fmt(radius)}")
        o.append(f'material = "sphere {n}"')
    (xa, xb), (ya, yb), z = MIRROR["x"], MIRROR["y"], MIRROR["z"]
    o.append("")
    o.append("[[mesh]]")
    o.append('name = "mirror"')
    o.append(f"positions = [{arr((xa, ya, z))}, {arr((xb, ya, z))}, {arr((xb, yb, z))}, {arr((xa, yb, z))}]")
    o.append("triangles = [[0, 1, 2], [0, 2, 3]]")
    o.append('material = "mirror"')
    for parity in (0, 1):
        positions, triangles = floor_mesh(parity)
        o.append("")
        o.append("[[mesh]]")
        o.append(f'name = "floor {parity}"')
        o.append("positions = [")
        for j in range(0, len(positions), 8):
            o.append("    " + ", ".join(arr(p) for p in positions[j:j + 8]) + ",")
        o.append("]")
        o.append("triangles = [")
        for j in range(0, len(triangles), 8):
            o.append("    " + ", ".join(arr(t) for t in triangles[j:j + 8]) + ",")
        o.append("]")
        o.append(f'material = "floor {parity}"')
    with open(path, "w") as out:
        out.write("\n".join(o) + "\n")


if __name__ == "__main__":
    write_pov(os.path.join(ROOT, "benches", "glass.pov"))
    write_toml(os.path.join(ROOT, "scenes", "glass_peers.toml"))
