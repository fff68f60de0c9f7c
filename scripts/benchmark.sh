#!/usr/bin/env bash
# Runs the benchmark programs and refreshes docs/benchmarks.md (and the pictures in docs/images).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --no-run
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
build/bin/weft-bench-baselines --docs docs --commit "$commit" "$@"
