#!/usr/bin/env bash
# How raio's costs grow with the mesh, beside Embree's, on the peers' knot at 10k..10M triangles.
#
#   bash ../shared/peers/run-all.sh   # once per machine: installs Embree 3 (the native benchmark)
#   bash benches/growth.sh [REPS] [THREADS] [SIZES...]   # defaults: 3, 2, 10k 100k 1m 10m
#
# For each size the knot comes from the peers' gen_mesh.py (T x R segments, 2·T·R triangles) and
# its rays from dump_rays.py (the same 1920x1080 primary rays for every size; 2,073,600 incoherent
# rays in that mesh's bounding box), cached in $PEERS_DATA/growth. Each row: BVH build time,
# raio's BVH bytes per triangle, peak resident memory (mesh and rays included, for both: raio's
# after its first build and the ray passes, as `bench rays` reports it, and of its whole process,
# REPS rebuilds included, which glibc's retained heap can raise; Embree's whole process), and
# Mrays/s for primary and incoherent rays, raio beside Embree rtcIntersect1. The last row is the
# slope of each column against the triangle count on log-log axes (least squares): 1 means linear
# growth, 0 means none; for Mrays/s it is the slope of the time per ray.
set -euo pipefail
cd "$(dirname "$0")/.."
REPS=${1:-3}
THREADS=${2:-2}
shift $(( $# > 2 ? 2 : $# )) || true
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(10k 100k 1m 10m)
DATA=${PEERS_DATA:-/tmp/peers-data}/growth
PEERS=../shared/peers
EMBREE=/tmp/peers-build/embree3_bench
[ -x "$EMBREE" ] || { echo "missing $EMBREE: run 'bash $PEERS/run-all.sh' first" >&2; exit 1; }
cargo build --release --quiet
RAIO=target/release/raio
OUT=${GROWTH_OUT:-/tmp/raio-growth}
mkdir -p "$DATA" "$OUT"
rm -f "$OUT"/*.json "$OUT"/*.rss

segments() { # size -> "T R" with 2*T*R triangles
    case $1 in
        10k) echo "250 20" ;; 100k) echo "1000 50" ;; 1m) echo "2000 250" ;; 10m) echo "10000 500" ;;
        *) echo "unknown size $1 (10k, 100k, 1m, 10m)" >&2; exit 1 ;;
    esac
}
echo "machine: $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load $(cut -d' ' -f1-3 /proc/loadavg)"
for size in "${SIZES[@]}"; do
    read -r T R <<< "$(segments "$size")"
    mesh="$DATA/knot_$size.glb"
    [ -e "$mesh" ] || python3 "$PEERS/gen_mesh.py" -T "$T" -R "$R" -o "$mesh"
    mkdir -p "$DATA/$size"
    [ -e "$DATA/$size/rays_incoherent_knot_$size.bin" ] || python3 "$PEERS/dump_rays.py" --mesh "$mesh" --outdir "$DATA/$size"
    for rays in primary incoherent; do
        file="$DATA/$size/rays_primary.bin"
        coherent=coherent
        if [ "$rays" = incoherent ]; then file="$DATA/$size/rays_incoherent_knot_$size.bin"; coherent=incoherent; fi
        /usr/bin/time -f %M -o "$OUT/raio_${size}_$rays.rss" \
            "$RAIO" bench rays --mesh "$mesh" --rays "$file" --threads "$THREADS" --reps "$REPS" --json \
            > "$OUT/raio_${size}_$rays.json"
        /usr/bin/time -f %M -o "$OUT/embree_${size}_$rays.rss" \
            "$EMBREE" "$DATA/$size/knot_$size.bin" "$file" "$THREADS" "$REPS" single "$coherent" \
            > "$OUT/embree_${size}_$rays.json"
    done
done

python3 - "$OUT" "${SIZES[@]}" <<'PY'
import json, math, sys
out, sizes = sys.argv[1], sys.argv[2:]
def load(name):
    return json.load(open(f"{out}/{name}.json"))
def rss_mib(name):
    return int(open(f"{out}/{name}.rss").read().split()[-1]) / 1024
cols = ["build ms raio", "build ms Embree", "BVH B/tri raio", "peak MiB raio", "peak MiB raio, all builds", "peak MiB Embree",
        "primary Mrays/s raio", "primary Embree", "incoherent Mrays/s raio", "incoherent Embree"]
rows = []
for s in sizes:
    rp, ri = load(f"raio_{s}_primary"), load(f"raio_{s}_incoherent")
    ep, ei = load(f"embree_{s}_primary"), load(f"embree_{s}_incoherent")
    tris = rp["triangles"]
    rows.append((tris, [rp["build_ms"], ep["median_commit_s"] * 1e3, rp["bvh_bytes"] / tris,
                        max(rp["peak_rss_mb"], ri["peak_rss_mb"]),
                        max(rss_mib(f"raio_{s}_primary"), rss_mib(f"raio_{s}_incoherent")),
                        max(rss_mib(f"embree_{s}_primary"), rss_mib(f"embree_{s}_incoherent")),
                        rp["mrays_per_s"], ep["mrays_per_s"], ri["mrays_per_s"], ei["mrays_per_s"]]))
def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    den = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / den if den else float("nan")
print("| triangles | " + " | ".join(cols) + " |")
print("|---:|" + "---:|" * len(cols))
for tris, vals in rows:
    print(f"| {tris:,} | " + " | ".join(f"{v:.2f}" for v in vals) + " |")
if len(rows) > 1:
    xs = [t for t, _ in rows]
    slopes = []
    throughput = cols.index("primary Mrays/s raio")
    for i, c in enumerate(cols):
        ys = [v[i] for _, v in rows]
        # The throughput columns (the Mrays/s ones, last): the slope of the time per ray.
        slopes.append(slope(xs, [1 / y for y in ys] if i >= throughput else ys))
    print("| slope (log-log) | " + " | ".join(f"{s:.2f}" for s in slopes) + " |")
PY
