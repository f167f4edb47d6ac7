#include "tools/quadrature/io.h"

#include "common/files.h"

namespace sph::quad {

PointFile readPointFile(const std::string& path) {
  try {
    return sph::readPointFile(path);
  } catch (const std::invalid_argument& e) {
    throw UserError(e.what());
  }
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  try {
    sph::writeFileAtomically(path, text);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
}

}  // namespace sph::quad
