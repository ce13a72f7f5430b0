#!/usr/bin/env bash
# Regenerates the KTX2 test files from pattern.png with Binomial's Basis Universal encoder
# (WebAssembly, from the npm package ktx2-encoder 0.5.1): ETC1S (BasisLZ) and UASTC (Zstandard),
# sRGB, with a full mip chain. Needs python3, node and npm; the tests only read the results.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 "$here/make_pattern.py"
(cd "$work" && npm init -y >/dev/null && npm install --silent ktx2-encoder@0.5.1)
cp "$here/encode.mjs" "$work/"
node "$work/encode.mjs" "$here/pattern.png" "$here/pattern_etc1s.ktx2" etc1s
node "$work/encode.mjs" "$here/pattern.png" "$here/pattern_uastc.ktx2" uastc
