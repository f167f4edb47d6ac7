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
start=$(date +%s.%N)
/usr/bin/time -f "cpu_user_s %U cpu_sys_s %S" "$exe" study --csv "$out/study.csv" "$@" 2> "$out/time" | tail -1
end=$(date +%s.%N)
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
cat "$out/time"
wall=$(echo "$end - $start" | bc -l)
printf 'wall_s %.2f target_s 60 ratio %.3f\n' "$wall" "$(echo "$wall / 60" | bc -l)"
