// The render options of `render` and `convergence`, declared once (names, help, checks) with one
// set of defaults, the command line's (commandLineDefaults), and their names resolved to the
// renderer's enums once, after parsing: `convergence` renders as `render` does unless told
// otherwise, and a new render option is added here for both.
#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "renderer/render.h"

namespace sph::cli {

// The library's RenderSettings default to the independent path sampler, mt19937 and area
// lights, the settings its callers and the golden images name. The command line's defaults: the
// stratified sobol-owen path sampler for every path dimension but the diffuse direction, the
// fastest generator (pcg32, not one of the paper's) for that, and solid-angle sampling of
// triangle and quad lights near them (docs/renderer.md, "Defaults of render").
render::RenderSettings commandLineDefaults();

// Every spelling of each enum, from its one toString (so a check lists exactly what parse accepts).
std::vector<std::string> integratorNames();
std::vector<std::string> effectsModeNames();
std::vector<std::string> lightSamplingNames();
std::vector<std::string> lightSelectionNames();
std::vector<std::string> diffusePointsNames();
std::vector<std::string> pixelSampleNames();

class RenderOptions {
 public:
  // Study: the options of the study's renders (threads, depth, size, integrator, effects, path
  // sampler, light sampling, light selection, diffuse points); Render adds the sampler, generator, spp and pixel
  // sample of one render (a study takes lists of those).
  enum class Scope { Study, Render };
  // Declares the options on `app`; the object must outlive app.parse() (CLI11 writes into it).
  RenderOptions(CLI::App& app, Scope scope);
  RenderOptions(const RenderOptions&) = delete;
  RenderOptions& operator=(const RenderOptions&) = delete;
  // The parsed settings, names turned into enums (the checks admitted only valid names).
  render::RenderSettings settings() const;

 private:
  render::RenderSettings st_ = commandLineDefaults();
  std::string integrator_, effects_, pathSampler_, lightSampling_, lightSelection_, diffusePoints_, pixelSample_;
};

}  // namespace sph::cli
