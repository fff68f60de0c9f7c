#!/usr/bin/env bash
# The README's command reference is `weft-cli help markdown`, between two marker lines.
#   scripts/cli-reference.sh WEFT_CLI           rewrites that part of README.md
#   scripts/cli-reference.sh WEFT_CLI --check   fails, showing the difference, when it is stale
set -euo pipefail
cd "$(dirname "$0")/.."
cli=$1
begin='<!-- weft-cli reference: made by scripts/cli-reference.sh from weft-cli help markdown -->'
end='<!-- end of the weft-cli reference -->'
reference=$(mktemp)
readme=$(mktemp)
trap 'rm -f "$reference" "$readme"' EXIT
"$cli" help markdown > "$reference"
grep -qxF "$begin" README.md && grep -qxF "$end" README.md || {
  echo "README.md has no weft-cli reference markers"
  exit 1
}
awk -v begin="$begin" -v end="$end" -v file="$reference" '
  $0 == begin { print; while ((getline line < file) > 0) print line; skipping = 1; next }
  $0 == end { skipping = 0 }
  !skipping { print }' README.md > "$readme"
if [ "${2:-}" = "--check" ]; then
  if ! diff -u README.md "$readme"; then
    echo "README.md's command reference differs from weft-cli help markdown (run scripts/cli-reference.sh build/bin/weft-cli)"
    exit 1
  fi
  echo "README.md's command reference matches weft-cli"
else
  cp "$readme" README.md
fi
