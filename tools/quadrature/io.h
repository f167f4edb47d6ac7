// Point files of the quadrature tool: the x,y,z lines `discrepancy points` writes.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "samplers/vec3.h"

namespace sph::quad {

struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct PointFile {
  std::string name;
  std::vector<Vec3> points;
  std::vector<int> lines;  // source line of each point
  std::string where(size_t i) const { return name + ":" + std::to_string(lines[i]); }
};

// "x,y,z" per line ('#' comments, blank lines and an optional x,y,z header skipped); '-' reads
// standard input. Every point must be a unit vector to 1e-9: a UserError names the file and line.
PointFile readPointFile(const std::string& path);

// Writes to path.tmp then renames, so a failed run never leaves a truncated file.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace sph::quad
