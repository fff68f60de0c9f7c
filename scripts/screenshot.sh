#!/usr/bin/env bash
# Screenshot of weft for the README: a real video (DAViD's sample, as weft-bench-real prepares and
# fits it: run `scripts/benchmark.sh real` first) opened under Xvfb with the bundled stripes, and
# the screen saved. The clip is copied to ~/Shots/david.clip, so the window shows a path a user
# would have rather than a temporary one.
#   scripts/screenshot.sh [OUT.png] [CLIP] [FIT_RESULT]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/docs/images/weft-main-window.png}
clip=${2:-/tmp/weft-bench-real/david}
result=${3:-/tmp/weft-bench-real/david-fit}
[ -d "$clip" ] && [ -d "$result/uv" ] || { echo "screenshot: no fitted clip at $clip ($result); run scripts/benchmark.sh real"; exit 1; }
shot=$HOME/Shots/david.clip
rm -rf "$shot"
mkdir -p "$shot/results"
cp -r "$clip"/. "$shot"
cp -r "$result" "$shot/results/fit"
rm -rf "$shot/results/fit/cache"
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  '$here/build/bin/weft' '$shot' --texture '$here/resources/textures/stripes.png' & pid=\$!
  sleep 12
  import -window root -crop 1280x800+0+0 +repage '$out'
  kill \$pid"
echo "wrote $out"
