#!/usr/bin/env bash
# The GUI walkthrough: weft's main window driven through open -> fit -> texture (with the on-canvas
# handles) -> before/after -> export -> save on a copy of the bundled clip, then a fresh start that
# opens the saved project and exports again; under Xvfb with Mesa's OpenGL, with a screenshot of
# each step in docs/images/walkthrough/. The two exports must be the same frames, byte for byte
# (about a minute). scripts/walkthrough.sh [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/docs/images/walkthrough}
bin=${WEFT_BIN:-$here/build/bin}  # where weft_walkthrough is (ctest passes its own)
work=${TMPDIR:-/tmp}/weft-walkthrough
rm -f "$out"/*.png
xvfb-run -a -s "-screen 0 1400x900x24" "$bin/weft_walkthrough" "$out"
xvfb-run -a -s "-screen 0 1400x900x24" "$bin/weft_walkthrough" --reopen "$out"
frames=0
for first in "$work"/first/frame.*.png; do
  cmp -s "$first" "$work/second/$(basename "$first")" || { echo "walkthrough: $(basename "$first") differs after reopening"; exit 1; }
  frames=$((frames + 1))
done
[ "$frames" -gt 0 ] || { echo "walkthrough: nothing was exported"; exit 1; }
echo "walkthrough: the reopened project exports the same $frames frames"
