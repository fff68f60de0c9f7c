#!/bin/bash
# Writes docs/images/retexture-pink-light.png: a frame of DAViD's results video (its RGB panel, a
# T-shirt under pink light) as given, re-textured with grey shading, the plain feather and no
# grain, with the light's colour from the plate, the edge and the plate's grain (docs/retexture.md,
# "Coloured light" and "Grain"), and with a 180-degree shutter's motion blur as well.
# usage: scripts/retexture-still.sh VIDEO [WORK]   (VIDEO: 7774623-hd_720_1280_30fps.mp4)
set -euo pipefail
video=$1
work=${2:-/tmp/weft-retexture-still}
cli=${WEFT_CLI:-build/bin/weft-cli}
texture=resources/textures/checks.png
rm -rf "$work" && mkdir -p "$work"
# The 2x2 grid: RGB top-left, the person on green top-right, normals bottom-right.
range=(--start 0 --end 23 --step 2)
"$cli" import "$video" --out "$work/clip" "${range[@]}" --crop 0,0,540,960 --max-size 384
"$cli" import "$video" --out "$work/clip" --as masks "${range[@]}" --crop 540,0,540,960 --screen green
"$cli" mask "$work/clip" --grabcut 0,250,216,134 --intersect --largest --fill-holes
"$cli" import "$video" --out "$work/clip" --as normals "${range[@]}" --crop 540,960,540,960
"$cli" fit "$work/clip" --out "$work/fit"
"$cli" render "$work/clip" --uv "$work/fit" --texture "$texture" --scale 10 --shading-color grey \
  --edge frame --no-grain --frames 6-6 --start 0 --out "$work/before.#.png"
"$cli" render "$work/clip" --uv "$work/fit" --texture "$texture" --scale 10 --shading-color plate \
  --frames 6-6 --start 0 --out "$work/after.#.png"
"$cli" render "$work/clip" --uv "$work/fit" --texture "$texture" --scale 10 --shading-color plate \
  --shutter 180 --frames 6-6 --start 0 --out "$work/blurred.#.png"
oiiotool "$work/clip/frames/000006.png" "$work/before.0.png" "$work/after.0.png" \
  "$work/blurred.0.png" --mosaic 4x1 \
  -o docs/images/retexture-pink-light.png
echo "wrote docs/images/retexture-pink-light.png"
