#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over the library sources, and its function-size check
# (readability-function-size, at most 100 lines) over the tools, with the compile commands of a build.
# The tools are held to the size rule only: the bugprone and performance checks have findings there.
# Usage: bash tools/run-clang-tidy.sh [BUILD_DIR]   (default: build). Exits non-zero on any finding.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-build}"
[ -f "$build/compile_commands.json" ] || { echo "run-clang-tidy: $build/compile_commands.json not found (configure first)" >&2; exit 2; }
tidy="$(command -v clang-tidy || command -v clang-tidy-14 || true)"
[ -n "$tidy" ] || { echo "run-clang-tidy: clang-tidy is required (Debian: clang-tidy)" >&2; exit 2; }
cd "$root"
out="$(mktemp)"
status=0
find common samplers discrepancy image renderer mpi -name '*.cpp' -print0 | sort -z |
  xargs -0 -P "${TIDY_JOBS:-2}" -n 4 "$tidy" -p "$build" --quiet >"$out" 2>&1 || status=$?
find tools -name '*.cpp' -print0 | sort -z |
  xargs -0 -P "${TIDY_JOBS:-2}" -n 4 "$tidy" -p "$build" --quiet --checks='-*,readability-function-size' >>"$out" 2>&1 ||
  status=$?
grep -v -E '^[0-9]+ warnings? generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter' "$out" || true
rm -f "$out"
if [ "$status" -ne 0 ]; then
  echo "run-clang-tidy: findings above (xargs status $status)" >&2
  exit 1
fi
echo "run-clang-tidy: no findings"
