#!/usr/bin/env bash
# Runs raio's fuzz targets (fuzz/: the glTF/GLB loader, the TOML scene loader, the wireframe
# parser, the isosurface's expression parser) for SECONDS each (default 60), on the stable
# toolchain without a sanitizer (cargo fuzz run -s none), seeded from ../shared/scenes (glTF),
# scenes/*.toml, the wireframe exercise and the isosurfaces' functions in scenes/*.toml.
# Crashes land in fuzz/artifacts/TARGET/; the exit status is non-zero if any.
#
#   cargo install cargo-fuzz --locked      # once
#   bash benches/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-60}
command -v cargo-fuzz >/dev/null || { echo "fuzz.sh: cargo-fuzz is not installed (cargo install cargo-fuzz --locked)" >&2; exit 2; }

seeds=fuzz/corpus
mkdir -p "$seeds/gltf" "$seeds/toml_scene" "$seeds/wireframe" "$seeds/expression"
# The glTF target reads its first byte as the kind: even .gltf, odd .glb.
if [ -d ../shared/scenes ]; then
    while IFS= read -r f; do
        out="$seeds/gltf/$(echo "$f" | md5sum | cut -c1-16)"
        [ -e "$out" ] && continue
        case "$f" in
            *.glb) { printf '\001'; cat "$f"; } > "$out" ;;
            *) { printf '\000'; cat "$f"; } > "$out" ;;
        esac
    done < <(find ../shared/scenes ../shared/scenes-compressed \( -name '*.gltf' -o -name '*.glb' \) -size -2M 2>/dev/null)
fi
cp scenes/*.toml "$seeds/toml_scene/"
cp scenes/lecture_wireframe.txt "$seeds/wireframe/"
grep -h '^function = ' scenes/*.toml | sed 's/^function = "//; s/"$//' | while IFS= read -r f; do
    printf '%s' "$f" > "$seeds/expression/$(printf '%s' "$f" | md5sum | cut -c1-16)"
done

status=0
for target in gltf toml_scene wireframe expression; do
    echo "== $target, ${SECONDS_EACH} s"
    (cd fuzz && cargo fuzz run -s none "$target" "corpus/$target" -- \
        -max_total_time="$SECONDS_EACH" -max_len=4194304 -print_final_stats=1) 2>&1 \
        | grep -E "^(#|==|stat::|INFO: seed|.*(panicked|deadly|crash))" | tail -8 || status=1
    if ls "fuzz/artifacts/$target"/crash-* >/dev/null 2>&1; then
        echo "fuzz.sh: $target found crashes: fuzz/artifacts/$target/" >&2
        status=1
    fi
done
exit $status
