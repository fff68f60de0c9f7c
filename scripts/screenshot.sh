#!/usr/bin/env bash
# Starts weft under Xvfb with a clip and saves a screenshot of the screen: scripts/screenshot.sh CLIP OUT.png
set -euo pipefail
clip=${1:-resources/clips/default}
out=${2:-docs/images/weft-main-window.png}
here=$(cd "$(dirname "$0")/.." && pwd)
xvfb-run -a -s "-screen 0 1280x800x24" bash -c "
  '$here/build/bin/weft' '$clip' & pid=\$!
  sleep 4
  import -window root -crop 1100x720+0+0 +repage '$out'
  kill \$pid"
echo "wrote $out"
