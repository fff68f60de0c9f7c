#!/usr/bin/env bash
# Redraws docs/images/retexture-before-after.png from the main job's results (run scripts/setup.sh
# first): frame 4 of the bundled clip as given, with the fitted map's UV grid, and re-textured.
set -euo pipefail
cd "$(dirname "$0")/.."
clip=resources/clips/default
out=out/default
cli=build/bin/weft-cli
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
$cli preview "$clip" --layer none --frames 4-4 --start 4 --out "$work/plate.#.png"
$cli preview "$clip" --layer uv-grid --uv "$out/fit" --opacity 0.9 --frames 4-4 --start 4 --out "$work/grid.#.png"
$cli render "$clip" --uv "$out/fit" --texture resources/textures/checks.png --scale 40 --frames 4-4 --start 4 \
  --out "$work/render.#.png"
montage "$work/plate.4.png" "$work/grid.4.png" "$work/render.4.png" -tile 3x1 -geometry 512x512+4+0 \
  -filter point docs/images/retexture-before-after.png
echo "wrote docs/images/retexture-before-after.png"
