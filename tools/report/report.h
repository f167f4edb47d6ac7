// The study as a static web page: `report STUDY_DIR` and `convergence --html` write
// STUDY_DIR/index.html (viewer, error maps, plots, sortable table) and STUDY_DIR/index_data/ (the
// images' linear values as compressed half floats in .js files, which a file:// page may load).
#pragma once
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph::report {

// The folder is not a study (or cannot be read at all): `report` prints it and exits 1.
struct NotAStudy : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PageOptions {
  std::string studyDir;
  // Scene label -> reference EXR; needed when the study used --reference or --cache-dir.
  std::map<std::string, std::string> references;
  std::vector<std::string> referenceDirs;  // searched for cached references (default STUDY_DIR/reference)
  int maxPreview = 256;     // previews are box-averaged down to at most this many pixels a side
  std::string quadrature;   // link target; "" = look for STUDY_DIR/quadrature, then ../docs/quadrature upwards
};

struct PageResult {
  std::string indexPath;
  std::vector<std::string> gaps;  // what the page names as missing or broken
  size_t bytes = 0;               // index.html + index_data/
  size_t images = 0;              // run images embedded
};

// Writes the page; throws NotAStudy for a folder that is not a study, std::runtime_error when an
// output cannot be written (or index.html exists and was not written by this tool).
PageResult writeStudyPage(const PageOptions& options);

}  // namespace sph::report
