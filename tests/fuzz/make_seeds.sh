#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora (corpus/NAME/, committed) from what Weft itself writes: a
# tiny synthetic clip (weft-cli synth), its files converted to the formats and layouts the loaders
# meet (oiiotool, ImageMagick), and the settings and projects the code writes.
# usage: tests/fuzz/make_seeds.sh BUILD_DIR   (a normal build, with weft-cli and weft_project_writer)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "$1" && pwd)/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
corpus=$here/corpus
rm -rf "$corpus"
mkdir -p "$corpus"/{png,exr,tiff,flo,densepose,label_map,video_probe,settings,project,clip}

"$bin/weft-cli" synth --preset tshirt --out "$work/clip" --frames 2 --size 24 --occluder arm > /dev/null
c=$work/clip

# Images: 8- and 16-bit, grey, alpha, palette; EXR half, float, tiled, other compressions; TIFF.
cp "$c/frames/000000.png" "$corpus/png/rgb8.png"
cp "$c/masks/000000.png" "$corpus/png/grey8.png"
oiiotool "$c/frames/000000.png" -d uint16 -o "$corpus/png/rgb16.png"
oiiotool "$c/frames/000000.png" --ch R,G,B,A=1.0 -o "$corpus/png/rgba8.png"
convert "$c/frames/000000.png" -colors 8 "PNG8:$corpus/png/palette.png"
cp "$c/normals/000000.exr" "$corpus/exr/normals.exr"
cp "$c/gt/uv/000000.exr" "$corpus/exr/uv.exr"
oiiotool "$c/gt/albedo/000000.exr" -d half --compression piz -o "$corpus/exr/half-piz.exr"
oiiotool "$c/gt/albedo/000000.exr" --tile 16 16 --compression none -o "$corpus/exr/tiled.exr"
oiiotool "$c/frames/000000.png" -o "$corpus/tiff/rgb8.tif"
oiiotool "$c/gt/albedo/000000.exr" -d float --compression lzw -o "$corpus/tiff/float-lzw.tif"
oiiotool "$c/masks/000000.png" --tile 16 16 -d uint16 -o "$corpus/tiff/grey16-tiled.tif"

cp "$c/gt/flow/fwd/000000.flo" "$corpus/flo/fwd.flo"
cp "$c/densepose/000000.png" "$corpus/densepose/iuv.png"
cp "$c/masks/000000.png" "$corpus/label_map/grey-ids.png"
cp "$corpus/png/palette.png" "$corpus/label_map/palette.png"
printf 'yuv420p,bt709\n' > "$corpus/video_probe/bt709"
printf 'yuv420p,unknown\n' > "$corpus/video_probe/untagged"
printf 'nv12,bt2020nc\n' > "$corpus/video_probe/bt2020"
printf 'rgb24,gbr\n' > "$corpus/video_probe/rgb"

# Settings, a kind per first byte (FuzzSettings.cpp): a fit result's settings.json and a project's.
"$bin/weft-cli" fit "$c" --out "$work/fit" --iters 1 > /dev/null
mkdir -p "$work/project/a" "$work/project/b"
(cd "$work/project" && timeout 2 "$bin/weft_project_writer" shot.weft "$c" a b || true)
cp "$work/project/shot.weft" "$corpus/project/current.weft"
python3 - "$corpus" "$work" <<'PY'
import json, sys
corpus, work = sys.argv[1], sys.argv[2]
project = json.load(open(work + "/project/shot.weft"))
old = dict(project, weft_project=0, texture=project["render"].pop("texture"))
json.dump(old, open(corpus + "/project/version0.weft", "w"), indent=1)
kinds = {0: json.load(open(work + "/fit/settings.json")), 1: project["render"], 2: {},
         3: {}, 4: {"layer": "masks"}, 5: {"preset": "dress"}, 6: {}, 7: {"labels": ["x"]}}
for kind, settings in kinds.items():
    with open(f"{corpus}/settings/kind{kind}.json", "wb") as f:
        f.write(bytes([kind]) + json.dumps(settings).encode())
PY

# Clip files, a layer per first byte (FuzzClip.cpp), at the fuzzed clip's 8 x 8.
layer() {  # PICK FILE: the file downsized to 8 x 8 after its pick byte
  local out=$corpus/clip/pick$1.${2##*.}
  local ext=${2##*.}
  oiiotool "$2" --resample 8x8 -o "$work/small.$ext"
  { printf "\\x$(printf %02x "$1")"; cat "$work/small.$ext"; } > "$out"
}
layer 0 "$c/masks/000000.png"
layer 1 "$c/normals/000000.exr"
oiiotool "$c/normals/000000.exr" --mulc 0.5 --addc 0.5 -d uint8 -o "$work/normals.png"
layer 2 "$work/normals.png"
layer 3 "$c/densepose/000000.png"
layer 4 "$c/gt/holdout/000000.png"
layer 7 "$c/gt/uv/000000.exr"
python3 - "$corpus" <<'PY'
import struct, sys
corpus = sys.argv[1]
with open(corpus + "/clip/pick5.flo", "wb") as f:  # an 8 x 8 forward flow of (0.5, -0.25)
    f.write(bytes([5]) + b"PIEH" + struct.pack("<ii", 8, 8) + struct.pack("<ff", 0.5, -0.25) * 64)
PY
{ printf '\x06'; cat "$c/clip.json"; } > "$corpus/clip/pick6.json"
echo "seeds: $(find "$corpus" -type f | wc -l) files in $corpus"
