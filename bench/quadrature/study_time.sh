#!/usr/bin/env bash
# Times the full quadrature study (every method x generator x N = 96 ... 12288 x domain) against
# its 60 s target and prints the machine and its load, which the figure depends on.
# Runs the study twice: with the default pair sums (one fused pass over the pairs per point set)
# and, as the same-run baseline, with one pass per kernel and weight vector (--pair-sums separate).
# Checks that the two CSVs agree and, with no extra options, that the fused CSV agrees with the
# committed docs/quadrature/study.csv to <= 1e-9 relative in every numeric column (the CSV prints
# 10 significant digits, so a rounding-level change moves a value by at most 1e-9 relative).
# Usage: bench/quadrature/study_time.sh [build-dir] [extra study options...]
set -euo pipefail
build=${1:-build}
shift || true
exe="$build/bin/quadrature"
[[ -x "$exe" ]] || { echo "study_time: $exe not found (build the quadrature target)" >&2; exit 1; }
committed="$(cd "$(dirname "$0")/../.." && pwd)/docs/quadrature/study.csv"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
declare -A wall cpu
for passes in fused separate; do
  echo "load before $passes: $(cut -d' ' -f1-3 /proc/loadavg)"
  start=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$out/time" "$exe" study --pair-sums "$passes" --csv "$out/$passes.csv" "$@"
  end=$(date +%s.%N)
  wall[$passes]=$(echo "$end - $start" | bc -l)
  read -r user sys < "$out/time"
  cpu[$passes]=$(echo "$user + $sys" | bc -l)
  printf '%s: wall_s %.2f cpu_user_s %s cpu_sys_s %s idle_equivalent_wall_s %.2f (cpu / %d cores; target 60 s: wall ratio %.3f)\n' \
    "$passes" "${wall[$passes]}" "$user" "$sys" "$(echo "${cpu[$passes]} / $(nproc)" | bc -l)" "$(nproc)" \
    "$(echo "${wall[$passes]} / 60" | bc -l)"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
printf 'ratio separate/fused: wall %.3f cpu %.3f\n' "$(echo "${wall[separate]} / ${wall[fused]}" | bc -l)" \
  "$(echo "${cpu[separate]} / ${cpu[fused]}" | bc -l)"
compare=("$out/fused.csv" "$out/separate.csv")
[[ $# -eq 0 && -f "$committed" ]] && compare+=("$committed")
/usr/bin/python3 - "${compare[@]}" <<'PY'
import csv, sys

def rows(path):
    return list(csv.reader(open(path)))

base = rows(sys.argv[1])
status = 0
for other_path, name in zip(sys.argv[2:], ["separate passes", "committed docs/quadrature/study.csv"]):
    other = rows(other_path)
    if other[0] != base[0] or len(other) != len(base):
        print(f"{name}: different columns or row count")
        status = 1
        continue
    worst = {}
    for ra, rb in zip(base[1:], other[1:]):
        if ra[:6] != rb[:6]:
            print(f"{name}: row keys differ: {ra[:6]} vs {rb[:6]}")
            status = 1
            break
        for col, x, y in zip(base[0][6:], ra[6:], rb[6:]):
            fx, fy = float(x), float(y)
            scale = max(abs(fx), abs(fy))
            rel = abs(fx - fy) / scale if scale > 0 else 0.0
            worst[col] = max(worst.get(col, 0.0), rel)
    top = max(worst.values()) if worst else 0.0
    print(f"max relative difference to {name}: {top:.3g} (" +
          ", ".join(f"{c} {v:.2g}" for c, v in worst.items() if v > 0) + ")")
    if top > 1e-9:
        print(f"{name}: differs by more than 1e-9 relative")
        status = 1
sys.exit(status)
PY
