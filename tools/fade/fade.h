// The fade study: how well each discrepancy of the per-pixel direction sets ranks the samplers by
// image error, step by step from renders that are one hemisphere quadrature per pixel (depth 1,
// centre-sampled pixels) to full path tracing (depth 8, MIS, jittered pixels), and how much of
// the image error comes from dimensions the direction sets do not control.
//
// A step is (scene, max depth, integrator, pixel sample). A sampler is (method, generator, N = spp).
// For each step and sampler the study renders a grid of A direction seeds x B path seeds
// (RenderSettings::seed, ::pathSeed; a fresh path seed for every render) and measures, averaged over pixels and channels:
//   mse     the squared error against the step's reference (minus the reference's own variance),
//   sphere  Var_S(E[X | S]): the part of the error the direction sets control,
//   other   E_S[Var(X | S)]: the part of the other dimensions (stats.h).
// References: per (scene, depth, pixel sample), two independent halves rendered with an unbiased
// sampler (cosine directions from Owen-scrambled Sobol' points, the sobol-owen path sampler, MIS);
// their mean is the reference and (R1 - R2)^2 / 4 estimates its variance per pixel. Pixels with a
// closed form (the ambient-occlusion plane at depth 1 with centred pixels) use it instead.
// Discrepancies of a sampler: the root mean square over a few pixels and the A direction seeds of
// the discrepancies of the depth-0 direction set the renderer itself deals to that pixel (taken
// from the renderer's debug pixel, so rotations, scrambles and slot offsets are those of the image).
#pragma once
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "renderer/render.h"

namespace sph::fade {

inline constexpr int kDiscrepancies = 4;
// D_sphere: equal weights against the uniform sphere (the paper's D(N) of the hemisphere set);
// D_hemi, D_cos: pdf weights against the uniform / cosine-weighted hemisphere; D_cap: the L2 cap
// discrepancy of the pdf-weighted rule against the cosine-weighted hemisphere (the renderer's rule
// for a diffuse surface).
inline constexpr std::array<const char*, kDiscrepancies> kDiscrepancyNames{"D_sphere", "D_hemi", "D_cos", "D_cap"};

struct Options {
  std::vector<std::string> scenes{"hemisphere-ao", "hemisphere-sun", "cornell-box"};
  std::vector<int> depths{1, 2, 8};
  std::vector<render::Integrator> integrators{render::Integrator::Bsdf, render::Integrator::Mis};
  std::vector<render::PixelSample> pixelSamples{render::PixelSample::Center, render::PixelSample::Jitter};
  std::vector<std::string> methods;  // empty: every method of the registry
  std::vector<std::string> rngs{"halton", "mt19937"};
  std::vector<int> ns{96, 384};
  int width = 32, height = 24;
  int dirSeeds = 4, pathSeeds = 2;  // the grid A x B
  int refSpp = 8192;                // per reference half
  int dumpPixels = 8;               // pixels whose direction sets give the discrepancies
  int threads = 0;                  // 0 = all
  std::string cacheDir;             // reference images are kept here (empty: not kept)
};

// Throws std::invalid_argument naming the option (sizes, seeds, unknown names).
void validate(const Options&);

// The bundled scene of a name (hemisphere-ao, hemisphere-sun, cornell-box) in the data folder.
std::string scenePath(const std::string& name);
std::vector<std::string> sceneNames();

struct Step {
  std::string scene;
  int depth = 1;
  render::Integrator integrator = render::Integrator::Bsdf;
  render::PixelSample pixelSample = render::PixelSample::Center;
  std::string label() const;  // e.g. "hemisphere-ao d1 bsdf center"
};

struct SamplerRow {
  Step step;
  std::string method, rng;
  int n = 0;
  double mse = 0, variance = 0, sphere = 0, other = 0, bias2 = 0, refVar = 0;
  // The MSE from the first and from the second half of the direction seeds alone (independent
  // renders): how reproducible the samplers' ranking is.
  std::array<double, 2> halfMse{};
  std::array<double, kDiscrepancies> d{};
  double cpuSeconds = 0;  // the grid's renders
  double otherShare() const { return variance > 0 ? other / variance : 0; }
};

struct StepSummary {
  Step step;
  int n = 0, samplers = 0;
  std::array<double, kDiscrepancies> rhoMse{};     // Spearman(mse, D) over the samplers
  std::array<double, kDiscrepancies> rhoSphere{};  // Spearman(sphere part, D)
  // Spearman of the two halves' MSEs: the ranking's own reproducibility, a ceiling for rhoMse.
  double rhoSplit = 0;
  double mseSpread = 0;  // largest / smallest sampler MSE
  double cpuSeconds = 0;  // the samplers' renders
  double shareMedian = 0, shareMin = 0, shareMax = 0;  // other / variance over the samplers
  double refVarToMinMse = 0;  // reference variance / the smallest sampler mse
  int exactPixels = 0, pixels = 0;
  double exactCheckZ2 = 0;  // sum (R - exact)^2 / sum Var R over the closed-form pixels (about 1; 0 if none)
};

struct Results {
  std::vector<SamplerRow> rows;
  std::vector<StepSummary> steps;
  double cpuSeconds = 0, wallSeconds = 0;
};

Results run(const Options&, const std::function<void(const std::string&)>& log = {});

std::string rowsCsv(const Results&);
std::string stepsCsv(const Results&);
std::string markdown(const Results&, const Options&);

}  // namespace sph::fade
