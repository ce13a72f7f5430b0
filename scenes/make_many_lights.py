#!/usr/bin/env python3
"""Writes scenes/many_lights.toml: a plaza under 64 small lamps of different colours and
strengths (rect area lights facing down on an 8 x 8 grid), with boxes and spheres between them,
path-traced. Each point of the floor is lit mostly by the few lamps above it: the scene on
which the path integrator's light tree is measured against choosing lights by power alone
(docs/path.md).

    python3 scenes/make_many_lights.py
"""
import os

PALETTE = [(1.0, 0.75, 0.45), (0.55, 0.75, 1.0), (1.0, 0.95, 0.85), (0.7, 1.0, 0.6)]


def lamps():
    out = []
    for i in range(8):
        for j in range(8):
            k = 8 * i + j
            x, z = -7.0 + 2.0 * j, -7.0 + 2.0 * i
            color = PALETTE[(i + 2 * j) % 4]
            radiance = 6.0 + 14.0 * ((k * 37) % 11) / 10.0
            out.append(
                f"""[[light]]
name = "lamp {k}"
type = "rect"
position = [{x:.1f}, 1.3, {z:.1f}]
axis1 = [0.4, 0.0, 0.0]
axis2 = [0.0, 0.0, 0.4]
color = [{color[0]}, {color[1]}, {color[2]}]
radiance = {radiance:.2f}
"""
            )
    return "\n".join(out)


def solids():
    out = []
    for i, (x, z) in enumerate([(-5.5, -3.0), (-1.0, 1.0), (3.0, -4.0), (5.0, 2.5), (0.5, -6.5)]):
        out.append(
            f"""[[box]]
min = [{x - 0.5:.1f}, 0.0, {z - 0.5:.1f}]
max = [{x + 0.5:.1f}, 1.0, {z + 0.5:.1f}]
material = "{'stone' if i % 2 else 'clay'}"
"""
        )
    for i, (x, z) in enumerate([(-3.0, 3.0), (1.8, 4.0), (-2.0, -4.5), (4.5, -1.0), (-6.0, 5.5), (6.2, 6.0)]):
        out.append(
            f"""[[sphere]]
center = [{x:.1f}, 0.6, {z:.1f}]
radius = 0.6
material = "{['clay', 'stone', 'glaze'][i % 3]}"
"""
        )
    return "\n".join(out)


HEADER = """# A plaza under 64 small lamps of different colours and strengths, path-traced: written by
# scenes/make_many_lights.py. Each point is lit mostly by the few lamps above it, the case for
# the path integrator's light tree (`--light-sampler tree`, the default) against choosing by
# power alone (`--light-sampler power`); docs/path.md has the measurement.

[render]
width = 480
height = 270
integrator = "path"
background = [0.0, 0.0, 0.0]
attenuation = "inverse-square"

[camera]
eye = [0.0, 7.0, 11.0]
target = [0.0, 0.0, -1.0]
fov = 50

"""

PLANE = """[[plane]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
material = "floor"

"""

MATERIALS = {
    "floor": ((0.55, 0.55, 0.55), 0.0),
    "clay": ((0.75, 0.4, 0.3), 0.0),
    "stone": ((0.6, 0.62, 0.65), 0.0),
    "glaze": ((0.2, 0.35, 0.6), 0.3),
}


def materials():
    out = []
    for name, (diffuse, specular) in MATERIALS.items():
        shine = "\nshininess = 60" if specular else ""
        out.append(f'[[material]]\nname = "{name}"\ndiffuse = {list(diffuse)}\nspecular = {specular}{shine}\n')
    return "\n".join(out)


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(here, "many_lights.toml"), "w") as f:
        f.write(HEADER + materials() + "\n" + PLANE + solids() + "\n" + lamps())
