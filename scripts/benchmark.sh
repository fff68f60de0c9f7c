#!/usr/bin/env bash
# Runs the benchmark programs and refreshes docs/benchmarks.md (and the pictures in docs/images).
# The trainer's benchmark (weft-bench-fit) takes about half an hour on two cores: it runs as two
# single-threaded halves side by side. Pass "baselines", "fit", "paper", "solver", "occluders", "masks", "speed", "render", "retexture", "shading", "real", "normals" or
# "gui" to run only that one; "paper-speed" reruns the paper preset's 82-frame fit (hours) that "speed" reads;
# "paper-runs" runs every fit of weft-bench-paper (hours, two at a time) that "paper" tabulates;
# "long" takes 150-, 300- and 600-frame 1080p clips through every job (over an hour, all cores).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --no-run
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
which=${1:-all}
if [ "$which" = all ] || [ "$which" = baselines ]; then
  build/bin/weft-bench-baselines --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = render ]; then
  build/bin/weft-bench-render --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = retexture ]; then
  build/bin/weft-bench-retexture --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = shading ]; then
  build/bin/weft-bench-shading --docs docs --commit "$commit" --work "${WEFT_BENCH_WORK:-/tmp/weft-bench-fit}"
fi
if [ "$which" = all ] || [ "$which" = real ]; then
  build/bin/weft-bench-real --data ../shared/data/real --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = normals ]; then
  build/bin/weft-bench-normals --docs docs --commit "$commit" --work "${WEFT_BENCH_WORK:-/tmp/weft-bench-fit}"
fi
if [ "$which" = all ] || [ "$which" = solver ]; then
  build/bin/weft-bench-solver --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = occluders ]; then
  build/bin/weft-bench-occluders --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = masks ]; then
  build/bin/weft-bench-masks --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = speed ]; then
  build/bin/weft-bench-speed --docs docs --commit "$commit"
fi
if [ "$which" = paper-speed ]; then
  build/bin/weft-bench-speed --run-paper --commit "$commit"
fi
if [ "$which" = long ]; then
  build/bin/weft-bench-long --docs docs --commit "$commit"
fi
if [ "$which" = paper-runs ]; then
  list=$(build/bin/weft-bench-paper --list)
  for clip in $(sed -n 's/^clip \([^:]*\):.*/\1/p' <<< "$list"); do
    for reading in $(sed -n 's/^reading \([^:]*\):.*/\1/p' <<< "$list"); do echo "$clip/$reading"; done
  done | xargs -P 2 -I{} build/bin/weft-bench-paper --run {} --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = paper ]; then
  build/bin/weft-bench-paper --docs docs
fi
if [ "$which" = all ] || [ "$which" = gui ]; then
  build/bin/weft-bench-gui --docs docs --commit "$commit"
  # Again on a display with the GPU preview (Mesa's llvmpipe under Xvfb).
  LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a -s "-screen 0 1600x1000x24" \
    build/bin/weft-bench-gui --gpu --docs docs --commit "$commit"
fi
if [ "$which" = all ] || [ "$which" = fit ]; then
  work=${WEFT_BENCH_WORK:-/tmp/weft-bench-fit}
  rm -rf "$work/rows"
  build/bin/weft-bench-fit --work "$work" --make-clips
  # Each row keeps the commit it was measured at, so the halves need it too.
  build/bin/weft-bench-fit --work "$work" --part 1/2 --commit "$commit" &
  build/bin/weft-bench-fit --work "$work" --part 2/2 --commit "$commit"
  wait
  build/bin/weft-bench-fit --work "$work" --collect --docs docs --commit "$commit"
fi
