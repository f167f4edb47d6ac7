#!/usr/bin/env bash
# Regenerates the image references of the regression tests, tests/references/NAME.exr and
# NAME-variance.exr, with the settings in tests/references/manifest.txt (the ctest reads the same file).
# Usage: bash tools/imgcheck/make-references.sh [BIN_DIR (default build/bin)] [NAME ...]
# The references are independent samples (--path-sampler independent, which render's default is not),
# so that their variance images estimate the variance of the pixel mean.
# Only regenerate after a deliberate change of the expected image (scene, material model); a failing
# regression test is a finding to investigate first, not a reason to run this.
set -euo pipefail
# Runs from the repository root so the images' sph:scene metadata holds repo-relative paths.
cd "$(dirname "$0")/../.."
manifest="tests/references/manifest.txt"
bin="$(cd "${1:-build/bin}" && pwd)"
shift || true
[ -x "$bin/render" ] || { echo "make-references: no render executable in $bin (build target 'render')" >&2; exit 2; }

declare -A key
scenes=()
while read -r k rest; do
  case "$k" in
    ''|'#'*) ;;
    scene) scenes+=("$rest") ;;
    *) key[$k]="$rest" ;;
  esac
done < "$manifest"
for k in ref-sampler ref-rng ref-spp ref-seed integrator max-depth; do
  [ -n "${key[$k]:-}" ] || { echo "make-references: $manifest: missing key '$k'" >&2; exit 2; }
done

want=("$@")
for line in "${scenes[@]}"; do
  read -r name file width height sampler extra <<<"$line"
  [ -n "${height:-}" ] && [ -z "${extra:-}" ] || { echo "make-references: $manifest: bad scene line '$line'" >&2; exit 2; }
  sampler="${sampler:-${key[ref-sampler]}}"
  if [ ${#want[@]} -gt 0 ] && [[ ! " ${want[*]} " =~ " $name " ]]; then continue; fi
  echo "== $name: $file ${width}x${height}, $sampler/${key[ref-rng]}, ${key[ref-spp]} spp, seed ${key[ref-seed]}"
  "$bin/render" "$file" --width "$width" --height "$height" \
    --sampler "$sampler" --rng "${key[ref-rng]}" --path-sampler independent --light-sampling area --spp "${key[ref-spp]}" --seed "${key[ref-seed]}" \
    --integrator "${key[integrator]}" --max-depth "${key[max-depth]}" \
    -o "tests/references/$name.exr" --variance "tests/references/$name-variance.exr"
done
