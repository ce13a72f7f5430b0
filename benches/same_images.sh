#!/usr/bin/env bash
# Renders every scene a refactor must leave untouched with one raio binary, so that two binaries'
# outputs can be compared byte for byte.
#
#   bash benches/same_images.sh RAIO_BINARY OUT_DIR        # render everything into OUT_DIR
#   bash benches/same_images.sh --diff DIR_A DIR_B          # compare two such folders (exit 1 if any differ)
#
# Covered: every scenes/*.toml and every glTF file in ../shared/scenes and ../shared/scenes-compressed
# through `raio render` (PNG at 1 spp, PNG at 4 spp, EXR with depth and normal layers) and
# `raio raster` (1 spp; 3 spp to EXR; 4 spp with back-face removal), plus `raio compare` on the TOML scenes
# and `raio project` of the lecture's wireframe in seven projections. A scene raio refuses counts too: its error
# message is kept and compared like an image.
set -uo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--diff" ]; then
    a=$2 b=$3 differ=0 same=0
    while IFS= read -r f; do
        if cmp -s "$a/$f" "$b/$f"; then same=$((same + 1)); else echo "differs: $f"; differ=$((differ + 1)); fi
    done < <(cd "$a" && find . -type f | sort)
    extra=$(comm -13 <(cd "$a" && find . -type f | sort) <(cd "$b" && find . -type f | sort) | wc -l)
    echo "$same identical, $differ different, $extra only in $b"
    [ "$differ" -eq 0 ] && [ "$extra" -eq 0 ]
    exit
fi

RAIO=$(realpath "$1")
OUT=$2
mkdir -p "$OUT"
# scenes/spheres_mesh.toml draws the peers' 100k knot, which is generated, not tracked: make it
# where it is missing, so that a fresh clone or worktree renders that scene too.
[ -e scenes/knot_100k.glb ] || python3 ../shared/peers/gen_mesh.py --preset 100k -o scenes/knot_100k.glb >/dev/null
W=${SAME_IMAGES_WIDTH:-240}

scenes=()
for f in scenes/*.toml; do scenes+=("$f"); done
while IFS= read -r f; do scenes+=("$f"); done < <(find ../shared/scenes ../shared/scenes-compressed \( -name '*.gltf' -o -name '*.glb' \) | sort)

for s in "${scenes[@]}"; do
    name=$(echo "$s" | sed 's#^\.\./shared/##; s#[/.]#_#g')
    run() { # label, then the command's arguments; keeps stderr (errors name the problem) without timings
        local label=$1; shift
        "$RAIO" "$@" -q 2>&1 | sed -E 's/"([a-z_]*)seconds":[0-9.e+-]+/"\1seconds":"(timing)"/g' >"$OUT/$name.$label.log"
        echo "exit ${PIPESTATUS[0]}" >>"$OUT/$name.$label.log"
    }
    run r1 render "$s" --width "$W" -o "$OUT/$name.r1.png"
    run r4 render "$s" --width "$W" --spp 4 --seed 7 -o "$OUT/$name.r4.png"
    run exr render "$s" --width "$W" --aov -o "$OUT/$name.exr"
    run ras raster "$s" --width "$W" -o "$OUT/$name.ras.png"
    run ras3 raster "$s" --width "$W" --spp 3 --seed 3 -o "$OUT/$name.ras3.exr"
    run ras4 raster "$s" --width "$W" --spp 4 --seed 7 --cull-back-faces -o "$OUT/$name.ras4.png"
    case "$s" in
        scenes/*) run cmp compare "$s" --width "$W" --out-dir "$OUT/$name.cmp" --json ;;
    esac
done
for kind in perspective perspective:d=2 one-point isometric trimetric cabinet top; do
    name=wireframe_${kind//[:=]/_}
    "$RAIO" project scenes/lecture_wireframe.txt --projection "$kind" --decimals 6 --svg "$OUT/$name.svg" >"$OUT/$name.csv" 2>&1
done
echo "rendered ${#scenes[@]} scenes and 7 wireframe projections into $OUT"
