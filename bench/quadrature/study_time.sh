#!/usr/bin/env bash
# Times the full quadrature study (every method x generator x N = 96 ... 12288 x domain) against
# its 60 s target and prints the machine and its load, which the figure depends on.
# Usage: bench/quadrature/study_time.sh [build-dir] [extra study options...]
set -euo pipefail
build=${1:-build}
shift || true
exe="$build/bin/quadrature"
[[ -x "$exe" ]] || { echo "study_time: $exe not found (build the quadrature target)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
# The default pair-sum engine (the D(N) engine's pairSum) and, as the same-run baseline, the
# library's own one-pass loop; the two CSVs must agree.
declare -A wall
for engine in discrepancy local; do
  start=$(date +%s.%N)
  /usr/bin/time -f "cpu_user_s %U cpu_sys_s %S" "$exe" study --pair-sums "$engine" --csv "$out/$engine.csv" "$@" \
    2> "$out/time" | head -1
  end=$(date +%s.%N)
  wall[$engine]=$(echo "$end - $start" | bc -l)
  printf '%s: wall_s %.2f %s (target 60 s: ratio %.3f)\n' "$engine" "${wall[$engine]}" "$(cat "$out/time")" \
    "$(echo "${wall[$engine]} / 60" | bc -l)"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf 'wall ratio discrepancy/local %.3f\n' "$(echo "${wall[discrepancy]} / ${wall[local]}" | bc -l)"
/usr/bin/python3 - "$out/discrepancy.csv" "$out/local.csv" <<'PY'
import csv, sys
a = list(csv.reader(open(sys.argv[1])))
b = list(csv.reader(open(sys.argv[2])))
assert len(a) == len(b), "row counts differ"
worst = 0.0
for ra, rb in zip(a[1:], b[1:]):
    for x, y in zip(ra[6:], rb[6:]):
        fx, fy = float(x), float(y)
        worst = max(worst, abs(fx - fy) / max(abs(fx), 1e-300))
print(f"max relative difference of the two CSVs: {worst:.3g}")
PY
