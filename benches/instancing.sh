#!/usr/bin/env bash
# The instancing stress scene: 10,000 instances of the 100k-triangle knot (10^9 triangles,
# benches/instanced_knots.toml) rendered at 1920x1080, 1 spp, under GNU time:
#
#   bash benches/instancing.sh [OUT_DIR] [THREADS]   # default /tmp/raio-instancing, all cores
#
# Prints raio's summary line (BVH build time, render time) and the process's wall time and peak
# memory (maximum resident set size).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/raio-instancing}
THREADS=${2:-0}
mkdir -p "$OUT"
cargo build --release --quiet
RAIO=$(realpath target/release/raio)
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "needs GNU time (/usr/bin/time): apt-get install time" >&2; exit 1; }
[ -e "$OUT/knot_100k.glb" ] || python3 ../shared/peers/gen_mesh.py --preset 100k -o "$OUT/knot_100k.glb" >/dev/null
cp benches/instanced_knots.toml "$OUT/"
"$TIME" -f 'wall %e s, peak memory %M KiB' "$RAIO" render "$OUT/instanced_knots.toml" \
    --width 1920 --height 1080 --spp 1 --threads "$THREADS" -o "$OUT/instanced_knots.png"
