#!/usr/bin/env bash
# Command 2 of the quick start: the whole test suite (GoogleTest for core, QtTest for the UI,
# the command line), installing and building first when needed, then the sanitizer job
# (scripts/sanitize.sh: core under ASan and UBSan, every loader fuzzed; WEFT_SANITIZE_JOB=0 skips
# it for a quick local run).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --no-run
ctest --test-dir build --output-on-failure -j2 --timeout 900
if [ "${WEFT_SANITIZE_JOB:-1}" != 0 ]; then scripts/sanitize.sh; fi
