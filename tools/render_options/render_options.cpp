#include "tools/render_options/render_options.h"

#include "renderer/render_limits.h"
#include "samplers/path_sampler.h"

namespace sph::cli {

render::RenderSettings commandLineDefaults() {
  render::RenderSettings st;
  st.pathSampler = PathSamplerKind::SobolOwen;
  st.rng = "pcg32";
  st.lightSampling = render::LightSampling::SolidAngle;
  return st;
}

namespace {
template <class E>
std::vector<std::string> names(std::initializer_list<E> values) {
  std::vector<std::string> v;
  for (E e : values) v.emplace_back(render::toString(e));
  return v;
}
}  // namespace

std::vector<std::string> integratorNames() { return names({render::Integrator::Bsdf, render::Integrator::Mis}); }
std::vector<std::string> effectsModeNames() { return names({render::EffectsMode::Auto, render::EffectsMode::All}); }
std::vector<std::string> lightSamplingNames() {
  return names({render::LightSampling::Area, render::LightSampling::SolidAngle});
}
std::vector<std::string> lightSelectionNames() {
  return names({render::LightSelection::Power, render::LightSelection::Uniform, render::LightSelection::Bvh});
}
std::vector<std::string> diffusePointsNames() {
  return names({render::DiffusePoints::Generator, render::DiffusePoints::PathSampler});
}
std::vector<std::string> pixelSampleNames() { return names({render::PixelSample::Jitter, render::PixelSample::Center}); }

RenderOptions::RenderOptions(CLI::App& app, Scope scope)
    : integrator_(render::toString(st_.integrator)),
      effects_(render::toString(st_.effects)),
      pathSampler_(toString(st_.pathSampler)),
      lightSampling_(render::toString(st_.lightSampling)),
      lightSelection_(render::toString(st_.lightSelection)),
      diffusePoints_(render::toString(st_.diffusePoints)),
      pixelSample_(render::toString(st_.pixelSample)) {
  using render::kMaxThreads;
  if (scope == Scope::Render) {
    app.add_option("--sampler", st_.sampler, "direction sampling method for diffuse lobes (see --list)")->capture_default_str();
    app.add_option("--rng", st_.rng, "generator feeding the method (see --list)")->capture_default_str();
    app.add_option("--spp", st_.spp, "samples per pixel")->check(CLI::Range(1, 1 << 24))->capture_default_str();
  }
  app.add_option("--threads", st_.threads, "worker threads (0 = all)")->check(CLI::Range(0, kMaxThreads))->capture_default_str();
  app.add_option("--width", st_.width, "image width (0 = scene's)")->check(CLI::Range(0, 1 << 15))->capture_default_str();
  app.add_option("--height", st_.height, "image height (0 = scene's)")->check(CLI::Range(0, 1 << 15))->capture_default_str();
  app.add_option("--max-depth", st_.maxDepth, "maximum scattering events (1 = direct light)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  // Parsed as text and turned into the enums once (settings()), so only the names are accepted,
  // never the enums' numbers.
  app.add_option("--integrator", integrator_, "bsdf (directions only from the sampler) or mis (NEE + MIS)")
      ->check(CLI::IsMember(integratorNames()))
      ->capture_default_str();
  app.add_option("--effects", effects_, "auto (integrator specialised on the scene's effects) or all")
      ->check(CLI::IsMember(effectsModeNames()))
      ->capture_default_str();
  app.add_option("--path-sampler", pathSampler_,
                 "numbers of pixel jitter, light choice/point, lobe choice, Russian roulette: independent (a "
                 "splitmix64 hash of seed, pixel, sample, bounce and dimension per number), sobol-owen (padded Owen-scrambled Sobol'), zsobol (Morton-ordered pixels)")
      ->check(CLI::IsMember(pathSamplerNames()))
      ->capture_default_str();
  app.add_option("--light-sampling", lightSampling_,
                 "points on triangle and quad lights: area or solid-angle (spherical triangles and rectangles within 2 "
                 "bounding radii of the light; area farther out and where degenerate)")
      ->check(CLI::IsMember(lightSamplingNames()))
      ->capture_default_str();
  app.add_option("--light-selection", lightSelection_,
                 "how next-event estimation chooses the light: power (one distribution by power), uniform, or bvh "
                 "(a light BVH by importance from the shading point)")
      ->check(CLI::IsMember(lightSelectionNames()))
      ->capture_default_str();
  app.add_option("--diffuse-points", diffusePoints_,
                 "(u, v) points of the sampler method: generator (--rng) or path-sampler")
      ->check(CLI::IsMember(diffusePointsNames()))
      ->capture_default_str();
  if (scope == Scope::Render)
    app.add_option("--pixel-sample", pixelSample_,
                   "jitter (camera rays through hashed points of the pixel) or center (every sample through the pixel "
                   "centre: at --max-depth 1 a pixel is one quadrature of its direction set)")
        ->check(CLI::IsMember(pixelSampleNames()))
        ->capture_default_str();
}

render::RenderSettings RenderOptions::settings() const {
  render::RenderSettings st = st_;
  st.integrator = render::parseIntegrator(integrator_);
  st.effects = render::parseEffectsMode(effects_);
  st.pathSampler = parsePathSamplerKind(pathSampler_);
  st.lightSampling = render::parseLightSampling(lightSampling_);
  st.lightSelection = render::parseLightSelection(lightSelection_);
  st.diffusePoints = render::parseDiffusePoints(diffusePoints_);
  st.pixelSample = render::parsePixelSample(pixelSample_);
  return st;
}

}  // namespace sph::cli
