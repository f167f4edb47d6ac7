#!/usr/bin/env bash
# Distributed render overhead: the same reference render as 2 MPI ranks x 1 thread and as one
# process x 2 threads, interleaved, REPS times each. Prints the median render seconds of both
# (the renderer's own clock, sph:renderSeconds, which excludes process and MPI start-up), their
# ratio (the overhead of the band split and the messages), the median wall time of the whole
# command, the CPU seconds of all processes with and without start-up (on a loaded machine the
# wall figures mostly measure the scheduler; the CPU ratio stays meaningful), and the bytes rank 0
# exchanged per frame. Run on an otherwise idle machine for the wall-clock ratio.
#   bench/mpi/run.sh [BUILD_DIR] [SPP] [REPS]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
spp=${2:-1024}
reps=${3:-5}
render=$build/bin/render
scene=$root/scenes/cornell-box/cornell-box.json
mpirun=${MPIRUN:-mpirun}
[ -x "$render" ] || { echo "run.sh: no $render (build the render target first)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "run.sh: needs GNU time (/usr/bin/time)" >&2; exit 2; }
command -v "$mpirun" > /dev/null || { echo "run.sh: $mpirun not found" >&2; exit 2; }
mpiflags=(-np 2 --bind-to none)
[ "$(id -u)" = 0 ] && mpiflags+=(--allow-run-as-root)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The render seconds a render prints ("render: WxH, ..., 1.234 s, ..."): the renderer's own clock
# (on rank 0 for the distributed render: the whole band farm), without process and MPI start-up.
seconds_of() { grep -o ', [0-9.]* s, ' "$1" | head -1 | tr -dc '0-9.'; echo; }
# Runs a command with stdout in $tmp/out, stderr appended to $tmp/err; prints its wall seconds and
# appends its CPU seconds (user + system of it and its children: all ranks) to the file $CPU.
wall() {
  /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$@" > "$tmp/out" 2>> "$tmp/err"
  read -r e u s < "$tmp/time"
  echo "$u + $s" | bc -l >> "$CPU"
  echo "$e"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "render: $scene, 128x128, $spp spp, $reps interleaved repetitions"
: > "$tmp/one.s"; : > "$tmp/two.s"; : > "$tmp/one.w"; : > "$tmp/two.w"; : > "$tmp/one.c"; : > "$tmp/two.c"
for r in $(seq "$reps"); do
  CPU=$tmp/one.c wall "$render" "$scene" --spp "$spp" --threads 2 -o "$tmp/one.exr" >> "$tmp/one.w"
  seconds_of "$tmp/out" >> "$tmp/one.s"
  # --reference: prints the RMSE against the one-process image (read before the render starts).
  CPU=$tmp/two.c wall "$mpirun" "${mpiflags[@]}" "$render" "$scene" --spp "$spp" --threads 1 -o "$tmp/two.exr" \
    --reference "$tmp/one.exr" >> "$tmp/two.w"
  seconds_of "$tmp/out" >> "$tmp/two.s"
  grep -q 'RMSE vs .*: 0 (relative MSE 0)' "$tmp/out" ||
    { echo "run.sh: the 2-rank image differs from the one-process image:" >&2; cat "$tmp/out" >&2; exit 1; }
done
# Start-up alone (process, libraries, MPI_Init, mpirun): the same commands with --list.
: > "$tmp/one.l"; : > "$tmp/two.l"
for r in $(seq "$reps"); do
  CPU=$tmp/one.l wall "$render" --list > /dev/null
  CPU=$tmp/two.l wall "$mpirun" "${mpiflags[@]}" "$render" --list > /dev/null
done
one=$(median < "$tmp/one.s"); two=$(median < "$tmp/two.s")
onel=$(median < "$tmp/one.l"); twol=$(median < "$tmp/two.l")
onew=$(median < "$tmp/one.w"); twow=$(median < "$tmp/two.w")
onec=$(median < "$tmp/one.c"); twoc=$(median < "$tmp/two.c")
bytes=$(grep -o '[0-9.]* MB exchanged by rank 0 ([0-9.]* bytes per pixel)' "$tmp/err" | tail -1)
printf 'render seconds, median: 1 rank x 2 threads %.3f, 2 ranks x 1 thread %.3f, ratio %.3f (overhead %+.1f %%)\n' \
  "$one" "$two" "$(echo "$two / $one" | bc -l)" "$(echo "($two / $one - 1) * 100" | bc -l)"
printf 'command wall seconds, median: %.3f vs %.3f, ratio %.3f (includes mpirun start-up)\n' \
  "$onew" "$twow" "$(echo "$twow / $onew" | bc -l)"
printf 'command CPU seconds (all ranks), median: %.3f vs %.3f, ratio %.3f (robust to other load)\n' \
  "$onec" "$twoc" "$(echo "$twoc / $onec" | bc -l)"
printf 'render CPU seconds without start-up (command CPU minus --list CPU): %.3f vs %.3f, ratio %.3f (overhead %+.1f %%)\n' \
  "$(echo "$onec - $onel" | bc -l)" "$(echo "$twoc - $twol" | bc -l)" \
  "$(echo "($twoc - $twol) / ($onec - $onel)" | bc -l)" "$(echo "(($twoc - $twol) / ($onec - $onel) - 1) * 100" | bc -l)"
echo "communication per frame: $bytes"
echo "images: RMSE 0 against the one-process image in all $reps repetitions"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
