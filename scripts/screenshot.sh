#!/usr/bin/env bash
# Screenshot of weft for the README: a copy of the bundled clip is fitted (400 steps, about half a
# minute), then weft opens it under Xvfb with the bundled check fabric applied, and the screen is
# saved. scripts/screenshot.sh [OUT.png]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/docs/images/weft-main-window.png}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$here/resources/clips/default" "$work/clip"
"$here/build/bin/weft-cli" fit "$work/clip" --out "$work/clip/results/fit" --iters 400 > /dev/null
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  '$here/build/bin/weft' '$work/clip' --texture '$here/resources/textures/checks.png' & pid=\$!
  sleep 6
  import -window root -crop 1280x800+0+0 +repage '$out'
  kill \$pid"
echo "wrote $out"
