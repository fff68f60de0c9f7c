#!/usr/bin/env bash
# Command 2 of the quick start: the whole test suite (GoogleTest for core, QtTest for the UI,
# the command line), installing and building first when needed, after the sanitizer job
# (scripts/sanitize.sh: core under ASan and UBSan, every loader fuzzed; WEFT_SANITIZE_JOB=0 skips
# it for a quick local run).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --no-run
if [ "${WEFT_SANITIZE_JOB:-1}" != 0 ]; then scripts/sanitize.sh; fi
# Last, so the log ends with the main suite's summary.
ctest --test-dir build --output-on-failure -j2 --timeout 900
