// Point files and output files of the quadrature tool: the x,y,z lines `discrepancy points`
// writes (samplers/point_file.h), read with the unit-length check the worst-case errors need.
#pragma once
#include <stdexcept>
#include <string>

#include "common/cli.h"
#include "samplers/point_file.h"

namespace sph::quad {

using sph::UserError;

using sph::PointFile;

// '-' reads standard input. Every point must be a unit vector (samplers/point_file.h, the rule of
// every reader): a UserError names the file and line.
PointFile readPointFile(const std::string& path);

// All or nothing (common/files.h); a failure is a UserError.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace sph::quad
