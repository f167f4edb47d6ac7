#!/usr/bin/env bash
# Regenerates scenes/cornell-box/reference.exr, the reference the README's main job prints its RMSE
# against: the default 128x128 Cornell box, an unbiased independent sampler (cosine-weighted
# directions from pcg32), next-event estimation + MIS, 4096 spp, a seed no study uses.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
bin="${1:-$here/../../build/bin}"
"$bin/render" "$here/cornell-box.json" --sampler=cosine --rng=pcg32 --spp 4096 --seed 4099 \
  -o "$here/reference.exr" --variance "$here/reference-variance.exr" --preview "$here/reference.png"
