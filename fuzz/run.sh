#!/usr/bin/env bash
# Bounded fuzzing of the scene JSON parser, the OBJ/MTL loader, the pbrt-v4, PLY and Mitsuba 3
# readers and the image textures (libFuzzer + ASan + UBSan).
# Usage: bash fuzz/run.sh [SECONDS per target]  (default: $FUZZ_SECONDS, else 60)
# Configures build-fuzz with clang and -DSPH_FUZZ=ON, builds only the fuzz targets, seeds each from
# the bundled scenes, runs each target for the given time, prints its execution count, and exits
# non-zero if any target crashed (the reproducer is left in fuzz/crashes/).
# Env: FUZZ_BUILD_DIR (default <repo>/build-fuzz), FUZZ_JOBS (build parallelism, default 2),
# FUZZ_SEED (libFuzzer's -seed; default 0 = a new random seed each run), FUZZ_RUNS (stop each
# target after this many inputs; default 0 = only the time bound). CI sets both: with a fixed seed,
# a fixed input count and a fresh corpus the run is deterministic, so CI's verdict does not depend
# on luck; exploratory runs keep the default random seed.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-${FUZZ_SECONDS:-60}}"
[[ "$seconds" =~ ^[0-9]+$ ]] && [ "$seconds" -gt 0 ] || { echo "fuzz/run.sh: SECONDS must be a positive integer, got '$seconds'" >&2; exit 2; }
fuzz_seed="${FUZZ_SEED:-0}" fuzz_runs="${FUZZ_RUNS:-0}"
[[ "$fuzz_seed" =~ ^[0-9]+$ ]] || { echo "fuzz/run.sh: FUZZ_SEED must be a non-negative integer, got '$fuzz_seed'" >&2; exit 2; }
[[ "$fuzz_runs" =~ ^[0-9]+$ ]] || { echo "fuzz/run.sh: FUZZ_RUNS must be a non-negative integer, got '$fuzz_runs'" >&2; exit 2; }
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
cc="$(command -v clang || command -v clang-14 || true)"
cxx="$(command -v clang++ || command -v clang++-14 || true)"
[ -n "$cc" ] && [ -n "$cxx" ] || { echo "fuzz/run.sh: clang is required (Debian: clang libclang-rt-14-dev)" >&2; exit 2; }

mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPH_FUZZ=ON \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; exit 2; }
cmake --build "$build" -j"${FUZZ_JOBS:-2}" --target fuzz_scene_json fuzz_obj fuzz_pbrt fuzz_ply fuzz_mitsuba fuzz_texture

work="$build/fuzz-work"
crashes="$root/fuzz/crashes"
mkdir -p "$crashes"

# Seed corpora from the bundled scenes (regenerated each run; the working corpora persist in
# build-fuzz so longer runs on demand continue where the last one stopped).
seed_json="$work/seed-json" seed_obj="$work/seed-obj" seed_xml="$work/seed-xml"
rm -rf "$seed_json" "$seed_obj" "$seed_xml"
mkdir -p "$seed_json" "$seed_obj" "$seed_xml" "$work/corpus-json" "$work/corpus-obj" "$work/corpus-xml"
find "$root/scenes" -name '*.xml' -exec cp {} "$seed_xml/" \;
find "$root/scenes" -name '*.json' -exec cp {} "$seed_json/" \;
for obj in $(find "$root/scenes" -name '*.obj'); do
  base="$(basename "$obj" .obj)"
  cp "$obj" "$seed_obj/$base-nomtl.obj"
  mtl="$(dirname "$obj")/$base.mtl"
  if [ -f "$mtl" ]; then
    { sed 's/^mtllib .*/mtllib m.mtl/' "$obj"; printf '\n#--mtl--\n'; cat "$mtl"; } >"$seed_obj/$base-with-mtl.obj"
  fi
done
# Inputs the format's own files never contain: nesting to and far beyond the loader's cap (only
# the JSON target's larger input limit below admits the deepest), and a lone CR before 'mtllib'.
python3 - "$seed_json" <<'PY'
import sys, os
d = sys.argv[1]
for depth in (63, 64, 65, 100000):
    with open(os.path.join(d, "deep-%d.json" % depth), "w") as f:
        f.write('{"comment":' + "[" * depth + "]" * depth + "}")
with open(os.path.join(d, "duplicate-key.json"), "w") as f:
    f.write('{"camera": {"position": [0, 0, 1], "position": [0, 0, 2]}}')
PY
# pbrt-v4 seeds: the bundled pbrt-v4 scenes, and a plymesh scene with its PLY after the marker;
# PLY seeds: the same mesh as ASCII and binary of both byte orders, with a quad and extra properties.
seed_pbrt="$work/seed-pbrt" seed_ply="$work/seed-ply"
rm -rf "$seed_pbrt" "$seed_ply"
mkdir -p "$seed_pbrt" "$seed_ply" "$work/corpus-pbrt" "$work/corpus-ply"
find "$root/scenes" -name '*.pbrt' -exec cp {} "$seed_pbrt/" \;
python3 - "$seed_pbrt" "$seed_ply" <<'PY'
import sys, os, struct
pbrt, ply = sys.argv[1], sys.argv[2]
verts = [(0, 0, 0, 0, 0, 1), (1, 0, 0, 0, 0, 1), (1, 1, 0, 0, 0, 1), (0, 1, 0, 0, 0, 1), (0.5, 0.5, 1, 0, 1, 0)]
faces = [(0, 1, 2, 3), (0, 1, 4)]
def header(fmt):
    return ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nelement face %d\n"
            "property list uchar int vertex_indices\nend_header\n" % (fmt, len(verts), len(faces))).encode()
ascii_ = header("ascii") + b"".join((" ".join("%g" % c for c in v) + " 7\n").encode() for v in verts) + \
    b"".join((" ".join(str(i) for i in (len(f),) + f) + "\n").encode() for f in faces)
def binary(order):
    b = header("binary_little_endian" if order == "<" else "binary_big_endian")
    for v in verts: b += struct.pack(order + "6fB", *v, 7)
    for f in faces: b += struct.pack(order + "B%di" % len(f), len(f), *f)
    return b
for name, data in (("ascii.ply", ascii_), ("le.ply", binary("<")), ("be.ply", binary(">"))):
    open(os.path.join(ply, name), "wb").write(data)
scene = (b'LookAt 0 0 -3 0 0 0 0 1 0\nCamera "perspective" "float fov" 40\nFilm "rgb" "integer xresolution" 8\n'
         b'"integer yresolution" 8\nWorldBegin\nAttributeBegin\nAreaLightSource "diffuse" "rgb L" [1 1 1]\n'
         b'Shape "sphere" "float radius" 0.2\nAttributeEnd\nMaterial "dielectric"\n'
         b'Shape "plymesh" "string filename" "m.ply"\n#--ply--\n')
for name, data in (("ply-ascii.pbrt", ascii_), ("ply-le.pbrt", binary("<"))):
    open(os.path.join(pbrt, name), "wb").write(scene + data)
PY

printf '# x\rmtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl m\nf 1 2 3\n\n#--mtl--\nnewmtl m\nKd 5 5 5\n' \
  >"$seed_obj/cr-mtllib.obj"

# Texture seeds: a flag byte (bit 0: EXR, else PNG) and the bundled image files.
seed_tex="$work/seed-tex"
rm -rf "$seed_tex"
mkdir -p "$seed_tex" "$work/corpus-tex"
for img in $(find "$root/scenes" -name '*.png' -size -60k) $(find "$root/scenes" -name '*.exr' -size -60k); do
  case "$img" in *.exr) flag='\001' ;; *) flag='\000' ;; esac
  { printf "$flag"; cat "$img"; } >"$seed_tex/$(basename "$img")"
done

status=0
run_target() {  # NAME CORPUS SEEDS DICT MAX_LEN
  local name="$1" corpus="$2" seeds="$3" dict="$4" max_len="$5" log="$work/$1.log"
  local args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len="$max_len"
              -artifact_prefix="$crashes/$name-" -print_final_stats=1 -seed="$fuzz_seed")
  [ "$fuzz_runs" -gt 0 ] && args+=(-runs="$fuzz_runs")
  [ -n "$dict" ] && args+=(-dict="$dict")
  echo "== $name: at most ${seconds}s$([ "$fuzz_runs" -gt 0 ] && echo ", $fuzz_runs inputs"), seed $fuzz_seed"
  set +e
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=0" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$build/bin/$name" "${args[@]}" "$corpus" "$seeds" >"$log" 2>&1
  local rc=$?
  set -e
  local execs
  execs="$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')"
  echo "$name: exit $rc, executions ${execs:-unknown}, corpus $(ls "$corpus" | wc -l) files"
  if [ "$rc" -ne 0 ]; then
    echo "$name: FAILED, tail of $log:" >&2
    tail -n 60 "$log" >&2
    status=1
  fi
}
# The JSON target takes inputs up to 256 KiB, so nesting 100000 levels deep (200 KB) is in reach.
run_target fuzz_scene_json "$work/corpus-json" "$seed_json" "$root/fuzz/scene.dict" 262144
run_target fuzz_obj "$work/corpus-obj" "$seed_obj" "$root/fuzz/obj.dict" 16384
run_target fuzz_pbrt "$work/corpus-pbrt" "$seed_pbrt" "$root/fuzz/pbrt.dict" 65536
run_target fuzz_ply "$work/corpus-ply" "$seed_ply" "$root/fuzz/ply.dict" 65536
run_target fuzz_mitsuba "$work/corpus-xml" "$seed_xml" "$root/fuzz/mitsuba.dict" 65536
run_target fuzz_texture "$work/corpus-tex" "$seed_tex" "" 65536
exit $status
