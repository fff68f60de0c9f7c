#!/usr/bin/env bash
# Command 2 of the quick start: the whole test suite (GoogleTest for core, QtTest for the UI,
# the command line), installing and building first when needed.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --no-run
ctest --test-dir build --output-on-failure -j2 --timeout 900
