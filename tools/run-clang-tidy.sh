#!/usr/bin/env bash
# clang-tidy (the checks in .clang-tidy: bugprone-*, performance-*, no function over 100 lines) over the
# sources of the libraries and of every executable (tools/), with the compile commands of a build. Run it
# after the build: some tools include headers the build generates (tools/convergence, tools/report).
# Usage: bash tools/run-clang-tidy.sh [BUILD_DIR]   (default: build). Exits non-zero on any finding.
# TIDY_JOBS (default 2) clang-tidy processes run side by side.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-build}"
[ -f "$build/compile_commands.json" ] || { echo "run-clang-tidy: $build/compile_commands.json not found (configure first)" >&2; exit 2; }
tidy="$(command -v clang-tidy || command -v clang-tidy-14 || true)"
[ -n "$tidy" ] || { echo "run-clang-tidy: clang-tidy is required (Debian: clang-tidy)" >&2; exit 2; }
cd "$root"
out="$(mktemp)"
status=0
find common samplers discrepancy image renderer mpi tools -name '*.cpp' -print0 | sort -z |
  xargs -0 -P "${TIDY_JOBS:-2}" -n 4 "$tidy" -p "$build" --quiet >"$out" 2>&1 || status=$?
grep -v -E '^[0-9]+ warnings? generated\.$|^Suppressed [0-9]+ warnings|^Use -header-filter' "$out" || true
rm -f "$out"
if [ "$status" -ne 0 ]; then
  echo "run-clang-tidy: findings above (xargs status $status)" >&2
  exit 1
fi
echo "run-clang-tidy: no findings"
