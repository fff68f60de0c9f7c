#!/usr/bin/env bash
# Builds core and its tests with AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/) and
# runs them. Not part of the default CI run: it takes a second full build.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DWEFT_SANITIZE=ON -DWEFT_BUILD_GUI=OFF
cmake --build build-asan
ctest --test-dir build-asan -L core --output-on-failure -j2
