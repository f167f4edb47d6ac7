// Point files: one direction "x,y,z" per line, as `discrepancy points` writes them. Read by every
// tool that takes a point set (discrepancy eval, quadrature), so they accept the same files and
// report the same file:line errors.
#pragma once
#include <istream>
#include <string>
#include <vector>

#include "samplers/vec3.h"

namespace sph {

struct PointFile {
  std::string name;
  std::vector<Vec3> points;
  std::vector<int> lines;  // source line of each point
  std::string where(size_t i) const { return name + ":" + std::to_string(lines[i]); }
};

// Blank lines and lines starting with '#' are skipped, and an optional header "x,y,z" before the
// first point. Every field must be a finite number and no point the zero vector; with
// unitTolerance >= 0 every point must also have length 1 within it. Throws std::invalid_argument
// naming the file and line ("name:line: ..."), or the file if it holds no point.
PointFile readPointFile(std::istream& in, const std::string& name, double unitTolerance = -1);
// The same from a file; "-" reads standard input. A directory or an unreadable file is an error.
PointFile readPointFile(const std::string& path, double unitTolerance = -1);

}  // namespace sph
