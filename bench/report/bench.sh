#!/usr/bin/env bash
# Size and speed of the study page for a finished study (by default the full acceptance study of
# the README's "Results": 3 scenes x 26 samplers x 9 spp x 4 seeds in build/convergence).
# Prints the time `report` takes, the weight of index.html + index_data/, and the page-open time in
# headless Chromium (median of 5), each with its target. Needs `npm ci` in tests/report.
# Usage: bench/report/bench.sh [STUDY_DIR] [OPEN_RUNS]
set -euo pipefail
cd "$(dirname "$0")/../.."
study="${1:-build/convergence}"
runs="${2:-5}"
if [ ! -f "$study/runs.csv" ]; then
  echo "bench/report: no study in $study; run the README's acceptance study first (--out $study)" >&2
  exit 2
fi
if [ ! -d tests/report/node_modules/playwright-core ]; then
  echo "bench/report: run 'npm ci' in tests/report first" >&2
  exit 2
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "study: $study ($(($(wc -l < "$study/runs.csv") - 1)) runs)"
t0=$(date +%s.%N)
build/bin/report "$study" 2>&1 | grep -v '^report: gap' || true
t1=$(date +%s.%N)
echo "report: $(echo "$t1 - $t0" | bc) s wall"
bytes=$(( $(stat -c %s "$study/index.html") + $(du -sb "$study/index_data" | cut -f1) ))
echo "page folder (index.html + index_data/): $(echo "scale=2; $bytes / 1000000" | bc) MB in $(find "$study/index_data" -type f | wc -l) files + index.html ($(stat -c %s "$study/index.html") bytes); target <= 30 MB, ratio $(echo "scale=3; $bytes / 30000000" | bc)"
node bench/report/open.mjs "$study/index.html" "$runs"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
