#include "samplers/point_file.h"

#include "common/strings.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string_view>

namespace sph {
namespace {

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace

PointFile readPointFile(std::istream& in, const std::string& name, double unitTolerance) {
  PointFile f;
  f.name = name;
  std::string line;
  int lineNo = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string_view t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (first && (t == "x,y,z" || t == "x, y, z")) {
      first = false;
      continue;
    }
    first = false;
    std::vector<std::string_view> fields;
    for (size_t b = 0;;) {
      const size_t e = t.find(',', b);
      fields.push_back(trim(t.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b)));
      if (e == std::string_view::npos) break;
      b = e + 1;
    }
    const std::string at = name + ":" + std::to_string(lineNo) + ": ";
    if (fields.size() != 3)
      throw std::invalid_argument(at + "expected 3 comma-separated numbers x,y,z, got " +
                                  std::to_string(fields.size()) + " field(s)");
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      if (!parseDouble(fields[size_t(k)], p[k]))
        throw std::invalid_argument(at + "field " + std::to_string(k + 1) + " " + quotedForMessage(fields[size_t(k)]) +
                                    " is not a number");
      if (!std::isfinite(p[k])) throw std::invalid_argument(at + "field " + std::to_string(k + 1) + " is not finite");
    }
    if (p.x == 0 && p.y == 0 && p.z == 0) throw std::invalid_argument(at + "the zero vector has no direction");
    if (!(std::fabs(length(p) - 1) <= unitTolerance)) {  // also catches a length that overflows
      char b[96];
      std::snprintf(b, sizeof b, "not a unit vector (|x| = %.12g; points must have length 1 within %g)", length(p),
                    unitTolerance);
      throw std::invalid_argument(at + b);
    }
    f.points.push_back(p);
    f.lines.push_back(lineNo);
  }
  if (in.bad()) throw std::invalid_argument("error reading " + name);
  if (f.points.empty()) throw std::invalid_argument(name + ": no points (expected lines x,y,z)");
  return f;
}

PointFile readPointFile(const std::string& path, double unitTolerance) {
  if (path == "-") return readPointFile(std::cin, "<stdin>", unitTolerance);
  if (std::filesystem::is_directory(path)) throw std::invalid_argument("'" + path + "' is a directory, not a points file");
  std::ifstream f(path);
  if (!f) throw std::invalid_argument("cannot open '" + path + "'");
  return readPointFile(f, path, unitTolerance);
}

}  // namespace sph
