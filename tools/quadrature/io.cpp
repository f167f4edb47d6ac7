#include "io.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace sph::quad {
namespace {
std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data() + (s[0] == '+' ? 1 : 0);
  auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

PointFile read(std::istream& in, const std::string& name) {
  PointFile f;
  f.name = name;
  std::string line;
  int lineNo = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++lineNo;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    if (first && (t == "x,y,z" || t == "x, y, z")) {
      first = false;
      continue;
    }
    first = false;
    std::vector<std::string> fields;
    std::stringstream ss(t);
    std::string s;
    while (std::getline(ss, s, ',')) fields.push_back(trim(s));
    if (t.back() == ',') fields.push_back("");
    const std::string at = name + ":" + std::to_string(lineNo) + ": ";
    if (fields.size() != 3)
      throw UserError(at + "expected 3 comma-separated numbers x,y,z, got " + std::to_string(fields.size()) + " field(s)");
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      if (!parseDouble(fields[size_t(k)], p[k]))
        throw UserError(at + "field " + std::to_string(k + 1) + " '" + fields[size_t(k)] + "' is not a number");
      if (!std::isfinite(p[k])) throw UserError(at + "field " + std::to_string(k + 1) + " is not finite");
    }
    const double r = length(p);
    if (std::fabs(r - 1) > 1e-9) {
      char b[64];
      std::snprintf(b, sizeof b, "%.12g", r);
      throw UserError(at + "not a unit vector (|x| = " + b + "; points must have length 1 within 1e-9)");
    }
    f.points.push_back(p);
    f.lines.push_back(lineNo);
  }
  if (in.bad()) throw UserError("error reading " + name);
  if (f.points.empty()) throw UserError(name + ": no points (expected lines x,y,z)");
  return f;
}
}  // namespace

PointFile readPointFile(const std::string& path) {
  if (path == "-") return read(std::cin, "<stdin>");
  if (std::filesystem::is_directory(path)) throw UserError("'" + path + "' is a directory, not a points file");
  std::ifstream f(path);
  if (!f) throw UserError("cannot open '" + path + "'");
  return read(f, path);
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw UserError("cannot write '" + path + "'");
    f << text;
    f.flush();
    if (!f) throw UserError("error while writing '" + path + "'");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace sph::quad
