#!/usr/bin/env bash
# Command 1 of the quick start: install what is missing, configure, build, and run the main job on
# the bundled default clip (results in out/default/). Pass --no-run to stop after the build.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake --build build

if [ "${1:-}" = "--no-run" ]; then exit 0; fi

# The main job, as far as the pipeline reaches today: inspect the bundled clip (a simulated T-shirt
# with ground truth), build the DensePose proxy UV and fit the UV map, score both against the
# ground truth, and write preview videos (the fitted UV grid over the frames among them).
clip=resources/clips/default
out=out/default
mkdir -p "$out"
cli=build/bin/weft-cli
$cli info "$clip"
$cli baseline "$clip" --method proxy --out "$out/proxy"
$cli eval "$out/proxy" --gt "$clip" --json "$out/proxy/scores.json" --plot "$out/proxy/ap.png"
# Fit the garment's UV map (a short run: about a minute and a half on two cores), score it the same way,
# and draw its UV grid over the frames: the grid should stick to the cloth as it moves.
$cli fit "$clip" --out "$out/fit"
$cli eval "$out/fit" --gt "$clip" --json "$out/fit/scores.json" --plot "$out/fit/ap.png"
$cli preview "$clip" --layer uv-grid --uv "$out/fit" --opacity 0.9 --out "$out/fit-uv-grid.mp4"
# Re-texture the T-shirt with a bundled check fabric through the fitted map.
$cli render "$clip" --uv "$out/fit" --texture resources/textures/checks.png --scale 40 --out "$out/retextured.mp4"
$cli preview "$clip" --layer mask --out "$out/mask-preview.mp4"
$cli preview "$clip" --layer normals --out "$out/normals/normals.####.png"
echo "main job done: see $out/"
