#!/usr/bin/env bash
# Regenerates scenes/cornell-box/reference.exr, the reference the README's main job prints its RMSE
# against: the default 128x128 Cornell box, an unbiased independent sampler (cosine-weighted
# directions from pcg32 and the independent path sampler, named because render's default is a
# stratified one: the variance image is the variance of the pixel mean only for independent
# samples), next-event estimation + MIS, 4096 spp, a seed no study uses.
set -euo pipefail
# Runs from the repository root so the image's sph:scene metadata is the repo-relative path.
cd "$(dirname "$0")/../.."
bin="$(cd "${1:-build/bin}" && pwd)"
"$bin/render" scenes/cornell-box/cornell-box.json --sampler=cosine --rng=pcg32 --path-sampler=independent --light-sampling=area --spp 4096 --seed 4099 \
  -o scenes/cornell-box/reference.exr --variance scenes/cornell-box/reference-variance.exr \
  --preview scenes/cornell-box/reference.png
