#!/usr/bin/env bash
# raio side by side with its peers, in one run on this machine, as ratios.
#
#   bash ../shared/peers/run-all.sh   # once per machine: installs Embree 3 and POV-Ray, writes /tmp/peers-data
#   bash benches/peers.sh [REPS]      # this script (default REPS=3; medians)
#   bash benches/peers.sh [REPS] glass  # only the glass scene (needs only povray: apt-get install povray)
#
# Ray casting: `raio bench rays` and the peers' native Embree 3 benchmark on the same meshes and
# ray files (1M and 100k knot; primary and incoherent rays; one ray at a time and 16-ray packets;
# 1 and 2 threads), BVH build time against rtcCommitScene. Whitted renders: `raio render` of
# scenes/spheres.toml and scenes/spheres_mesh.toml against POV-Ray on the peers' .pov files, whole
# process wall time, same resolution, same 5 camera rays per pixel, same bounces. Glass: raio's
# scenes/glass_peers.toml against POV-Ray's benches/glass.pov (both written by
# benches/glass_scene.py: refraction with exact Fresnel, a hollow sphere, a grid area light, a
# checkered floor, a mirror), 640x360, 5 camera rays per pixel, 2 threads, mean FLIP between them.
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-3}
PART=${2:-all}
OUT=${PEERS_OUT:-/tmp/raio-peers}

# The glass scene, both renderers timed the same way (whole process, wall, median of REPS).
glass() {
    command -v povray >/dev/null || { echo "povray is not installed (apt-get install povray)" >&2; exit 1; }
    cargo build --release --quiet
    mkdir -p "$OUT"
    python3 - "$OUT" "$REPS" target/release/raio <<'PY'
import os, resource, statistics, subprocess, sys, time
out, reps, raio = sys.argv[1], int(sys.argv[2]), sys.argv[3]
env = dict(os.environ, HOME=os.environ.get("PEERS_HOME", "/tmp/peers-home"))
def run(args):
    """Wall and CPU seconds (user + system) of one whole process."""
    r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, env=env)
    t, r1 = time.perf_counter() - t0, resource.getrusage(resource.RUSAGE_CHILDREN)
    return t, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
pov_png, raio_png = f"{out}/glass_povray.png", f"{out}/glass_raio.png"
pov_cmd = ["povray", "-D", "-V", "+Ibenches/glass.pov", f"+O{pov_png}", "+FN", "File_Gamma=sRGB",
           "+W640", "+H360", "+AM1", "+A0.0", "+R2", "-J", "+WT2"]
raio_cmd = [raio, "render", "scenes/glass_peers.toml", "-o", raio_png, "--threads", "2", "--quiet"]
# Interleaved, so that both see the same load on a shared machine; medians.
runs = [(run(pov_cmd), run(raio_cmd)) for _ in range(reps)]
t_pov, c_pov = (statistics.median(r[0][i] for r in runs) for i in (0, 1))
t_raio, c_raio = (statistics.median(r[1][i] for r in runs) for i in (0, 1))
line = subprocess.run([raio, "bench", "images", pov_png, raio_png, "--heat-map", f"{out}/glass_flip.png"],
                      check=True, capture_output=True, text=True).stdout.strip()
print(f"glass render 2T vs POV-Ray: raio {t_raio:.2f} s, POV-Ray {t_pov:.2f} s wall, {t_pov / t_raio:.2f}x; "
      f"CPU raio {c_raio:.2f} s, POV-Ray {c_pov:.2f} s, {c_pov / c_raio:.2f}x (above 1: raio is faster)")
print(f"image difference raio vs POV-Ray, glass: {line.split(': ', 1)[1]} (heat map {out}/glass_flip.png)")
print(f"  {' '.join(pov_cmd)}")
print(f"  {' '.join(raio_cmd)}")
PY
}
if [ "$PART" = glass ]; then
    echo "machine: $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
    glass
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

for mesh in 1m 100k; do
    for rays in primary incoherent; do
        file="$DATA/rays_primary.bin"
        coherent=coherent
        if [ "$rays" = incoherent ]; then file="$DATA/rays_incoherent_knot_$mesh.bin"; coherent=incoherent; fi
        for t in 1 2; do
            "$RAIO" bench rays --mesh "$DATA/knot_$mesh.glb" --rays "$file" --threads "$t" --reps "$REPS" --json \
                > "$OUT/raio_${mesh}_${rays}_${t}T.json"
            for mode in single packet16; do
                "$EMBREE" "$DATA/knot_$mesh.bin" "$file" "$t" "$REPS" "$mode" "$coherent" \
                    > "$OUT/embree_${mesh}_${rays}_${mode}_${t}T.json"
            done
        done
    done
done

# Whitted renders: POV-Ray through the peers' own timing script, raio timed the same way.
python3 "$PEERS/run_povray.py" --reps "$REPS" --json "$OUT/povray.json" > /dev/null
cp "$DATA/knot_100k.glb" scenes/knot_100k.glb
python3 - "$OUT" "$REPS" "$RAIO" <<'PY'
import json, os, statistics, subprocess, sys, time
out, reps, raio = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def wall(args):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
renders = {}
for scene in ["spheres", "spheres_mesh"]:
    for t in [1, 2]:
        renders[f"{scene}_{t}T"] = wall([raio, "render", f"scenes/{scene}.toml", "-o", f"{out}/{scene}_{t}T.png",
                                         "--threads", str(t), "--quiet"])
json.dump(renders, open(f"{out}/raio_renders.json", "w"), indent=1)

def load(name):
    return json.load(open(os.path.join(out, name)))
rows = []
def row(what, ours, theirs, unit, better_high=True):
    ratio = ours / theirs if better_high else theirs / ours
    rows.append((what, ours, theirs, unit, ratio))
for mesh in ["1m", "100k"]:
    for rays in ["primary", "incoherent"]:
        for t in [1, 2]:
            r = load(f"raio_{mesh}_{rays}_{t}T.json")
            for mode in ["single", "packet16"]:
                e = load(f"embree_{mesh}_{rays}_{mode}_{t}T.json")
                row(f"{mesh} {rays} {t}T vs Embree {'rtcIntersect1' if mode == 'single' else 'rtcIntersect16'}",
                    r["mrays_per_s"], e["mrays_per_s"], "Mrays/s")
                if abs(r["hit_fraction"] - e["hit_fraction"]) > 1e-4:
                    print(f"WARNING {mesh} {rays}: raio hit fraction {r['hit_fraction']:.6f}, Embree {e['hit_fraction']:.6f}")
    for t in [1, 2]:
        r = load(f"raio_{mesh}_primary_{t}T.json")
        e = load(f"embree_{mesh}_primary_single_{t}T.json")
        row(f"{mesh} BVH build {t}T (raio {r['bvh']}) vs rtcCommitScene", r["build_ms"], e["median_commit_s"] * 1e3, "ms", better_high=False)
pov = load("povray.json")["runs"]
for scene in ["spheres", "spheres_mesh"]:
    for t in [1, 2]:
        row(f"{scene} render {t}T vs POV-Ray", renders[f"{scene}_{t}T"], pov[f"{scene}_{t}T"]["median_wall_s"], "s wall", better_high=False)
print(f"{'workload':62} {'raio':>10} {'peer':>10} {'unit':>8} {'raio is':>9}")
for what, ours, theirs, unit, ratio in rows:
    print(f"{what:62} {ours:10.2f} {theirs:10.2f} {unit:>8} {ratio:8.2f}x")
for scene in ["spheres", "spheres_mesh"]:
    pov_png = f"/tmp/peers-results/povray/{scene}_2T.png"
    line = subprocess.run([raio, "bench", "images", pov_png, f"{out}/{scene}_2T.png"], check=True,
                          capture_output=True, text=True).stdout.strip()
    print(f"image difference raio vs POV-Ray, {scene}: {line.split(': ', 1)[1]}")
r1, r2 = load("raio_1m_primary_1T.json"), load("raio_1m_primary_2T.json")
print(f"thread scaling 1 -> 2: primary rays 1M {r2['mrays_per_s'] / r1['mrays_per_s']:.2f}x, "
      f"spheres {renders['spheres_1T'] / renders['spheres_2T']:.2f}x, spheres_mesh {renders['spheres_mesh_1T'] / renders['spheres_mesh_2T']:.2f}x")
PY
glass
