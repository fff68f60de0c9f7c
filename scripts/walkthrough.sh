#!/usr/bin/env bash
# The GUI walkthrough: weft's main window driven through open -> fit -> texture -> export -> save
# and reopen on a copy of the bundled clip, under Xvfb with Mesa's OpenGL, with a screenshot after
# each step in docs/images/walkthrough/ (about a minute). scripts/walkthrough.sh [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/docs/images/walkthrough}
xvfb-run -a -s "-screen 0 1400x900x24" "$here/build/bin/weft_walkthrough" "$out"
