// report: (re)writes STUDY_DIR/index.html, a self-contained static page of a convergence study.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "common/cli_app.h"
#include "tools/report/report.h"

int main(int argc, char** argv) try {
  sph::report::PageOptions o;
  CLI::App app{
      "Writes STUDY_DIR/index.html (+ STUDY_DIR/index_data/) from a convergence study folder: an image viewer "
      "(reference and every sampler x rng x spp x seed image, zoom, exposure, pixel values, error maps), the "
      "plots and a sortable table. Opens from file:// with no server and no network."};
  app.add_option("study", o.studyDir, "the study folder (convergence --out)")->required();
  std::vector<std::string> refs;
  app.add_option("--reference", refs,
                 "SCENE=EXR: the reference of a scene, when the study used --reference or --cache-dir (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--reference-dir", o.referenceDirs, "folder of cached references (default STUDY/reference)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--max-preview", o.maxPreview,
                 "largest preview side in pixels; larger images are box-averaged and their full resolution "
                 "loads on zoom")
      ->capture_default_str()
      ->check(CLI::Range(8, 16384));
  app.add_option("--quadrature", o.quadrature, "link to the quadrature report (default: found next to the study)");
  if (const auto status = sph::parseCommandLine(app, argc, argv, 1)) return *status;
  try {
    for (const std::string& r : refs) {
      const size_t eq = r.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == r.size())
        throw std::invalid_argument("--reference: expected SCENE=EXR, got '" + r + "'");
      o.references[r.substr(0, eq)] = r.substr(eq + 1);
    }
    const sph::report::PageResult res = sph::report::writeStudyPage(o);
    std::fprintf(stderr, "report: wrote %s (%zu images, %.1f MB with index_data/)\n", res.indexPath.c_str(), res.images,
                 double(res.bytes) / 1e6);
    for (const std::string& g : res.gaps) std::fprintf(stderr, "report: gap: %s\n", g.c_str());
    return 0;
  } catch (const sph::report::NotAStudy& e) {
    std::fprintf(stderr, "report: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report: error: %s\n", e.what());
    return 1;
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "report: error: %s\n", e.what());
  return 1;
}
