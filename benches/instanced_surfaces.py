#!/usr/bin/env python3
"""Exact surfaces instanced with `array` against the same copies placed one by one: the cost of
instancing Bezier patches and curves (docs/bezier.md, docs/curves.md).

    python3 benches/hairball_scene.py                 # once: writes benches/hairball.curves
    python3 benches/instanced_surfaces.py [--raio BIN] [--out DIR] [--rounds 3]

Two pairs of twin scenes, written to DIR (default /tmp/raio-instanced):
  teapots   100 teapots (3,200 patches) in a 10 x 10 grid: one `[[bezier_patch]]` with
            `array = { count = [10, 1, 10] }` against 100 tables, one a teapot, at the same places;
  hairballs 9 hair balls of 10^5 round curves each (benches/hairball.curves) in a 3 x 3 grid: one
            `[[curve]]` with an `array` against 9 tables reading the same file.
Each scene is rendered ROUNDS times, the twins interleaved (640x360, 1 spp, 2 threads); the table
gives the medians of the whole process's wall time, of the BVH build and of the rays/s from the
summary line, the peak resident memory (GNU time's %M) and the mean FLIP between the twins.
"""

import argparse
import os
import re
import shutil
import statistics
import subprocess
import time

from teapot_scene import ROOT

TEAPOT_SPACING = (2.2, 2.0)
BALL_SPACING = 3.2


def header(path, first_table):
    """The text of the scene at `path` up to its first `first_table` line."""
    text = open(path).read()
    return text[:text.index(first_table)]


def teapots(out):
    """The 100-teapot twins: (one arrayed table, 100 tables)."""
    head = header(os.path.join(ROOT, "benches", "teapots.toml"), "[[bezier_patch]]")
    table = ['[[bezier_patch]]', 'shape = "teapot"', 'scale = 0.35', 'material = "porcelain"']
    dx, dz = TEAPOT_SPACING
    origin = (-4.5 * dx, 0.0, -4.5 * dz - 1.0)
    arrayed = head + "\n".join(table + [
        f"translate = [{origin[0]}, 0, {origin[2]}]",
        f"array = {{ count = [10, 1, 10], spacing = [{dx / 0.35}, 0, {dz / 0.35}] }}"]) + "\n"
    copies = head
    for i in range(10):
        for k in range(10):
            copies += "\n".join(table + [
                f"translate = [{origin[0] + dx * k}, 0, {origin[2] + dz * i}]"]) + "\n\n"
    return write(out, "teapots", arrayed, copies)


def hairballs(out):
    """The nine-hair-ball twins: (one arrayed table, 9 tables)."""
    curves = os.path.join(ROOT, "benches", "hairball.curves")
    if not os.path.exists(curves):
        raise SystemExit("benches/hairball.curves is missing: run python3 benches/hairball_scene.py")
    shutil.copy(curves, os.path.join(out, "hairball.curves"))
    head = header(os.path.join(ROOT, "benches", "hairball.toml"), "[[sphere]]")
    head = head.replace("eye = [0, 0.6, 4.2]", "eye = [0, 6, 11]")
    places = [(BALL_SPACING * (i - 1), 0.0, BALL_SPACING * (k - 1))
              for k in range(3) for i in range(3)]
    spheres = "".join(f"[[sphere]]\ncenter = [{x}, {y}, {z}]\nradius = 1\nmaterial = \"skin\"\n\n"
                      for x, y, z in places)
    table = '[[curve]]\nfile = "hairball.curves"\nmaterial = "hair"\n'
    arrayed = head + spheres + table + (
        f"translate = [{-BALL_SPACING}, 0, {-BALL_SPACING}]\n"
        f"array = {{ count = [3, 1, 3], spacing = [{BALL_SPACING}, 0, {BALL_SPACING}] }}\n")
    copies = head + spheres + "".join(table + f"translate = [{x}, {y}, {z}]\n\n"
                                      for x, y, z in places)
    return write(out, "hairballs", arrayed, copies)


def write(out, name, arrayed, copies):
    paths = []
    for kind, text in (("array", arrayed), ("copies", copies)):
        path = os.path.join(out, f"{name}_{kind}.toml")
        with open(path, "w") as f:
            f.write(text)
        paths.append(path)
    return paths


def render(raio, scene):
    """One render: (wall s, BVH s, Mrays/s, peak KiB)."""
    png = scene[:-len(".toml")] + ".png"
    start = time.perf_counter()
    run = subprocess.run(["/usr/bin/time", "-f", "peak %M", raio, "render", scene, "-o", png,
                          "--threads", "2"], capture_output=True, text=True, check=True)
    wall = time.perf_counter() - start
    mrays = float(re.search(r"([0-9.]+) Mrays/s", run.stderr).group(1))
    bvh = float(re.search(r"primitives\) ([0-9.]+) s", run.stderr).group(1))
    peak = int(re.search(r"peak (\d+)", run.stderr).group(1))
    return wall, bvh, mrays, peak


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raio", default=os.path.join(ROOT, "target", "release", "raio"))
    ap.add_argument("--out", default="/tmp/raio-instanced")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    pairs = {"teapots": teapots(a.out), "hairballs": hairballs(a.out)}
    runs = {scene: [] for pair in pairs.values() for scene in pair}
    for _ in range(a.rounds):
        for pair in pairs.values():
            for scene in pair:
                runs[scene].append(render(a.raio, scene))
    print(f"{'scene':>16} {'wall s':>7} {'BVH s':>7} {'Mrays/s':>8} {'peak MiB':>9}  FLIP between twins")
    for name, (arrayed, copies) in pairs.items():
        line = subprocess.run([a.raio, "bench", "images", arrayed[:-5] + ".png",
                               copies[:-5] + ".png"], capture_output=True, text=True,
                              check=True).stdout
        flip = re.search(r"mean FLIP ([0-9.e-]+)", line).group(1)
        for scene in (arrayed, copies):
            med = [statistics.median(r[k] for r in runs[scene]) for k in range(4)]
            label = os.path.basename(scene)[:-5]
            print(f"{label:>16} {med[0]:>7.2f} {med[1]:>7.3f} {med[2]:>8.2f} {med[3] / 1024:>9.1f}  {flip}")


if __name__ == "__main__":
    main()
