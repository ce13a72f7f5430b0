#!/usr/bin/env bash
# raio side by side with its peers, in one run on this machine, as ratios.
#
#   bash ../shared/peers/run-all.sh   # once per machine: installs Embree 3 and POV-Ray, writes /tmp/peers-data
#   bash benches/peers.sh [ROUNDS]    # this script (default 3 rounds; medians over the rounds)
#   bash benches/peers.sh [ROUNDS] glass  # only the glass scene (needs only povray: apt-get install povray)
#   bash benches/peers.sh [ROUNDS] csg    # only the CSG scene (the same; benches/csg_scene.py)
#   bash benches/peers.sh [ROUNDS] isosurface  # only the implicit-surface scene (benches/isosurface_scene.py)
#   bash benches/peers.sh [ROUNDS] teapot # only the teapot (the same; benches/teapot_scene.py)
#   bash benches/peers.sh [ROUNDS] curves # only the sphere sweeps (the same; benches/curves_scene.py)
#
# Each round runs every case once, raio's run right beside its peers' (so that both see the same
# load on a shared machine); each figure is the median over the rounds, and each ratio, that of
# the medians, has its range over the rounds beside it. Ray casting: `raio bench rays` and the
# peers' native Embree 3 benchmark on the same meshes and ray files (1M and 100k knot; primary and
# incoherent rays; one ray at a time and 16-ray packets; 1 and 2 threads; medians of 3 inside
# each run), BVH build time against rtcCommitScene. Whitted renders: `raio render` of
# scenes/spheres.toml and scenes/spheres_mesh.toml against POV-Ray on the peers' .pov files
# (through the peers' run_povray.py), whole process wall time, same resolution, same 5 camera rays
# per pixel, same bounces. Glass: raio's scenes/glass_peers.toml against POV-Ray's
# benches/glass.pov (both written by benches/glass_scene.py: refraction with exact Fresnel, a
# hollow sphere, a grid area light, a checkered floor, a mirror), 640x360, 5 camera rays per
# pixel, 2 threads, mean FLIP between them, interleaved in the same way. CSG: scenes/csg.toml
# against benches/csg.pov (both written by benches/csg_scene.py: glass difference and
# intersection, an opaque merge with a nested difference, a union), timed and compared the same way.
# Isosurface: scenes/isosurface.toml against benches/isosurface.pov (both written by
# benches/isosurface_scene.py: two isosurfaces with max_gradient, a glass blob), the same way.
# Teapot: scenes/teapot.toml (Newell's 32 patches traced exactly) against benches/teapot.pov (the
# same patches as POV-Ray bicubic_patch objects; both written by benches/teapot_scene.py), the same.
# Curves: scenes/curves.toml (round B-spline curves) against benches/curves.pov (the same points as
# POV-Ray sphere_sweep b_spline objects; both written by benches/curves_scene.py), the same.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
PART=${2:-all}
OUT=${PEERS_OUT:-/tmp/raio-peers}

# A twin scene (NAME: benches/POV and scenes/TOML), both renderers timed the same way (whole
# process, wall; ROUNDS runs of each, interleaved, medians).
twin() {
    local name=$1 pov=$2 toml=$3
    command -v povray >/dev/null || { echo "povray is not installed (apt-get install povray)" >&2; exit 1; }
    cargo build --release --quiet
    mkdir -p "$OUT"
    python3 - "$OUT" "$ROUNDS" target/release/raio "$name" "$pov" "$toml" <<'PY'
import os, resource, statistics, subprocess, sys, time
out, reps, raio, name, pov, toml = sys.argv[1], int(sys.argv[2]), *sys.argv[3:]
env = dict(os.environ, HOME=os.environ.get("PEERS_HOME", "/tmp/peers-home"))
def run(args):
    """Wall and CPU seconds (user + system) of one whole process."""
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, env=env)
    t, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    return t, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
pov_png, raio_png = f"{out}/{name}_povray.png", f"{out}/{name}_raio.png"
pov_cmd = ["povray", "-D", "-V", f"+I{pov}", f"+O{pov_png}", "+FN", "File_Gamma=sRGB",
           "+W640", "+H360", "+AM1", "+A0.0", "+R2", "-J", "+WT2"]
raio_cmd = [raio, "render", toml, "-o", raio_png, "--threads", "2", "--quiet"]
# Interleaved, so that both see the same load on a shared machine; medians.
runs = [(run(pov_cmd), run(raio_cmd)) for _ in range(reps)]
t_pov, c_pov = (statistics.median(r[0][i] for r in runs) for i in (0, 1))
t_raio, c_raio = (statistics.median(r[1][i] for r in runs) for i in (0, 1))
line = subprocess.run([raio, "bench", "images", pov_png, raio_png, "--heat-map", f"{out}/{name}_flip.png"],
                      check=True, capture_output=True, text=True).stdout.strip()
print(f"{name} render 2T vs POV-Ray: raio {t_raio:.2f} s, POV-Ray {t_pov:.2f} s wall, {t_pov / t_raio:.2f}x; "
      f"CPU raio {c_raio:.2f} s, POV-Ray {c_pov:.2f} s, {c_pov / c_raio:.2f}x (above 1: raio is faster)")
print(f"image difference raio vs POV-Ray, {name}: {line.split(': ', 1)[1]} (heat map {out}/{name}_flip.png)")
print(f"  {' '.join(pov_cmd)}")
print(f"  {' '.join(raio_cmd)}")
PY
}
glass() { twin glass benches/glass.pov scenes/glass_peers.toml; }
csg() { twin csg benches/csg.pov scenes/csg.toml; }
isosurface() { twin isosurface benches/isosurface.pov scenes/isosurface.toml; }
teapot() { twin teapot benches/teapot.pov scenes/teapot.toml; }
curves() { twin curves benches/curves.pov scenes/curves.toml; }
if [ "$PART" = glass ] || [ "$PART" = csg ] || [ "$PART" = isosurface ] || [ "$PART" = teapot ] || [ "$PART" = curves ]; then
    echo "machine: $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
    "$PART"
    exit 0
fi
DATA=${PEERS_DATA:-/tmp/peers-data}
PEERS=../shared/peers
EMBREE=/tmp/peers-build/embree3_bench
for need in "$EMBREE" "$DATA/knot_1m.bin" "$DATA/rays_primary.bin" "$DATA/pov/spheres.pov"; do
    if [ ! -e "$need" ]; then
        echo "missing $need: run 'bash $PEERS/run-all.sh' first (installs the peers and writes $DATA)" >&2
        exit 1
    fi
done
command -v povray >/dev/null || { echo "povray is not installed: run 'bash $PEERS/run-all.sh' first" >&2; exit 1; }

cargo build --release --quiet
RAIO=target/release/raio
mkdir -p "$OUT"
rm -f "$OUT"/*.json
echo "machine: $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"

cp "$DATA/knot_100k.glb" scenes/knot_100k.glb
python3 - "$OUT" "$ROUNDS" "$RAIO" "$EMBREE" "$DATA" "$PEERS" <<'PY'
import json, os, statistics, subprocess, sys, time
out, rounds, raio, embree, data, peers = sys.argv[1], int(sys.argv[2]), *sys.argv[3:]
INNER = 3  # repetitions inside each process (builds and ray passes), medians
def json_of(args):
    return json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
def wall(args):
    t0 = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True)
    return time.perf_counter() - t0
ray_cases = [(mesh, rays, t) for mesh in ["1m", "100k"] for rays in ["primary", "incoherent"] for t in [1, 2]]
render_cases = [(scene, t) for scene in ["spheres", "spheres_mesh"] for t in [1, 2]]
# Round by round, each case's raio run right beside its peers' runs, so that both see the same
# load on a shared machine; every figure is the median over the rounds, and each ratio comes with
# its range over the rounds.
runs = {}
for r in range(rounds):
    for mesh, rays, t in ray_cases:
        file = f"{data}/rays_primary.bin" if rays == "primary" else f"{data}/rays_incoherent_knot_{mesh}.bin"
        coherent = "coherent" if rays == "primary" else "incoherent"
        runs.setdefault(("raio", mesh, rays, t), []).append(json_of(
            [raio, "bench", "rays", "--mesh", f"{data}/knot_{mesh}.glb", "--rays", file,
             "--threads", str(t), "--reps", str(INNER), "--json"]))
        for mode in ["single", "packet16"]:
            runs.setdefault((mode, mesh, rays, t), []).append(json_of(
                [embree, f"{data}/knot_{mesh}.bin", file, str(t), str(INNER), mode, coherent]))
    for scene, t in render_cases:
        pov = f"{out}/povray_{scene}_{t}T.json"
        subprocess.run(["python3", f"{peers}/run_povray.py", "--scenes", scene, "--threads", str(t),
                        "--reps", "1", "--json", pov], check=True, capture_output=True)
        runs.setdefault(("povray", scene, t), []).append(json.load(open(pov))["runs"][f"{scene}_{t}T"]["median_wall_s"])
        runs.setdefault(("raio", scene, t), []).append(wall(
            [raio, "render", f"scenes/{scene}.toml", "-o", f"{out}/{scene}_{t}T.png", "--threads", str(t), "--quiet"]))
    print(f"round {r + 1} of {rounds} done, load {os.getloadavg()[0]:.2f}", file=sys.stderr, flush=True)
json.dump({" ".join(map(str, k)): v for k, v in runs.items()}, open(f"{out}/runs.json", "w"), indent=1)

rows = []
def row(what, ours, theirs, unit, better_high=True):
    """ours and theirs: the per-round figures; the ratio of the medians, and the per-round range."""
    ratio = (lambda a, b: a / b) if better_high else (lambda a, b: b / a)
    each = [ratio(a, b) for a, b in zip(ours, theirs)]
    rows.append((what, statistics.median(ours), statistics.median(theirs), unit,
                 ratio(statistics.median(ours), statistics.median(theirs)), min(each), max(each)))
for mesh, rays, t in ray_cases:
    ours = runs[("raio", mesh, rays, t)]
    for mode in ["single", "packet16"]:
        theirs = runs[(mode, mesh, rays, t)]
        row(f"{mesh} {rays} {t}T vs Embree {'rtcIntersect1' if mode == 'single' else 'rtcIntersect16'}",
            [j["mrays_per_s"] for j in ours], [j["mrays_per_s"] for j in theirs], "Mrays/s")
        if abs(ours[0]["hit_fraction"] - theirs[0]["hit_fraction"]) > 1e-4:
            print(f"WARNING {mesh} {rays}: raio hit fraction {ours[0]['hit_fraction']:.6f}, Embree {theirs[0]['hit_fraction']:.6f}")
for mesh in ["1m", "100k"]:
    for t in [1, 2]:
        row(f"{mesh} BVH build {t}T (raio {runs[('raio', mesh, 'primary', t)][0]['bvh']}) vs rtcCommitScene",
            [j["build_ms"] for j in runs[("raio", mesh, "primary", t)]],
            [j["median_commit_s"] * 1e3 for j in runs[("single", mesh, "primary", t)]], "ms", better_high=False)
for scene, t in render_cases:
    row(f"{scene} render {t}T vs POV-Ray", runs[("raio", scene, t)], runs[("povray", scene, t)], "s wall",
        better_high=False)
print(f"{'workload':62} {'raio':>10} {'peer':>10} {'unit':>8} {'raio is':>9} {'rounds':>13}")
for what, ours, theirs, unit, ratio, lo, hi in rows:
    print(f"{what:62} {ours:10.2f} {theirs:10.2f} {unit:>8} {ratio:8.2f}x {lo:5.2f}-{hi:.2f}x")
for scene in ["spheres", "spheres_mesh"]:
    pov_png = f"/tmp/peers-results/povray/{scene}_2T.png"
    line = subprocess.run([raio, "bench", "images", pov_png, f"{out}/{scene}_2T.png"], check=True,
                          capture_output=True, text=True).stdout.strip()
    print(f"image difference raio vs POV-Ray, {scene}: {line.split(': ', 1)[1]}")
median = lambda key: statistics.median(runs[key])
mrays = lambda t: statistics.median(j["mrays_per_s"] for j in runs[("raio", "1m", "primary", t)])
print(f"thread scaling 1 -> 2: primary rays 1M {mrays(2) / mrays(1):.2f}x, "
      f"spheres {median(('raio', 'spheres', 1)) / median(('raio', 'spheres', 2)):.2f}x, "
      f"spheres_mesh {median(('raio', 'spheres_mesh', 1)) / median(('raio', 'spheres_mesh', 2)):.2f}x")
PY
glass
