#!/usr/bin/env bash
# The four hidden-surface methods side by side, in one run on this machine:
#
#   bash benches/methods.sh [OUT_DIR]      # default /tmp/raio-methods
#
# 1. Scaling: the benchmark knot (../shared/peers/gen_mesh.py) at 1k, 10k, 100k and 1M triangles,
#    960x540, one sample per pixel, no secondary rays (visibility and local shading only), through
#    the ray caster (`raio render`) and each image-space method (`raio raster --method`): the
#    process's wall time and peak memory (GNU time), and the method's own visibility time.
# 2. Agreement: `raio compare --method` on every glTF file in ../shared/scenes at 320x240, 1 spp:
#    coverage agreement with the ray caster, disagreements away from silhouettes and shared-edge
#    ties, and mean FLIP between the images.
# Prints both tables as Markdown.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-/tmp/raio-methods}
mkdir -p "$OUT"
cargo build --release --quiet
RAIO=$(realpath target/release/raio)
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "needs GNU time (/usr/bin/time): apt-get install time" >&2; exit 1; }

declare -A SEGMENTS=([1k]="25 20" [10k]="250 20" [100k]="1000 50" [1m]="2000 250")
echo "machine: $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo
echo "| triangles | method | wall s | peak memory MiB | visibility s | counters |"
echo "|---:|---|---:|---:|---:|---|"
for size in 1k 10k 100k 1m; do
    mesh="$OUT/knot_$size.glb"
    if [ ! -e "$mesh" ]; then
        read -r t r <<<"${SEGMENTS[$size]}"
        python3 ../shared/peers/gen_mesh.py -T "$t" -R "$r" -o "$mesh" >/dev/null
    fi
    for method in raycast zbuffer scanline warnock; do
        if [ "$method" = raycast ]; then
            cmd=("$RAIO" render "$mesh" --width 960 --height 540 --spp 1 --no-secondary -o "$OUT/$size-$method.png")
        else
            cmd=("$RAIO" raster "$mesh" --width 960 --height 540 --spp 1 --no-secondary --method "$method" -o "$OUT/$size-$method.png")
        fi
        "$TIME" -f '%e %M' -o "$OUT/time.txt" "${cmd[@]}" 2>"$OUT/log.txt"
        read -r wall kib <"$OUT/time.txt"
        line=$(grep '^raio: ' "$OUT/log.txt" | head -1)
        if [ "$method" = raycast ]; then
            vis=$(sed -E 's/.* ([0-9.]+) s on .*/\1/' <<<"$line")
            counters="render loop (camera rays and shading)"
        else
            vis=$(sed -E 's/.*; raster ([0-9.]+) s,.*/\1/' <<<"$line")
            counters=$(sed -E 's/.*clipped\), (.*); raster .*/\1/' <<<"$line")
        fi
        printf '| %s | %s | %.2f | %.0f | %s | %s |\n' "$size" "$method" "$wall" "$(echo "$kib / 1024" | bc -l)" "$vis" "$counters"
    done
done

echo
echo "| scene | z-buffer agreement | scan-line agreement | Warnock agreement | interior (z/s/w) | mean FLIP (z/s/w) |"
echo "|---|---:|---:|---:|---|---|"
while IFS= read -r scene; do
    name=${scene#../shared/scenes/}
    agree=() interior=() flip=()
    for method in zbuffer scanline warnock; do
        json=$("$RAIO" compare "$scene" --width 320 --height 240 --spp 1 --method "$method" --out-dir "$OUT/compare" --json -q)
        read -r a i f < <(python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print(d["coverage_agreement"], d["interior_disagreements"], d["mean_flip"])' "$json")
        agree+=("$(printf '%.5f' "$a")") interior+=("$i") flip+=("$(printf '%.5f' "$f")")
    done
    echo "| $name | ${agree[0]} | ${agree[1]} | ${agree[2]} | ${interior[0]}/${interior[1]}/${interior[2]} | ${flip[0]}/${flip[1]}/${flip[2]} |"
done < <(find ../shared/scenes \( -name '*.gltf' -o -name '*.glb' \) | sort)
