// Mitsuba 3 scene XML as Mitsuba's own parser reads it (src/core/xml.cpp of Mitsuba 3): the
// element tree, `$name` parameters with `<default>` and the command line's `-D name=value`,
// `<include>`, `<path>`, `<alias>`, `<ref>`, transforms composed in document order, and the
// property values (float, integer, boolean, string, point, vector, rgb, spectrum). The result is a
// graph of plugin objects (tag, type, id, properties) that mitsuba.cpp maps onto the renderer.
// Errors name the file, the line and the element; limits bound every input (see docs/scene-formats.md).
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "renderer/readers/mat4.h"
#include "renderer/vecmath.h"

namespace sph::render::readers::mitsuba {

// Where an element is: the file that holds it and its line.
struct Loc {
  std::string file;
  int line = 0;
};
[[noreturn]] void failAt(const Loc& at, const std::string& msg);

using readers::Mat4;  // the readers' affine matrix (renderer/readers/mat4.h)
// The point / direction / normal (inverse transpose) images of v.
std::array<double, 3> applyPoint(const Mat4& m, const std::array<double, 3>& p);
std::array<double, 3> applyVector(const Mat4& m, const std::array<double, 3>& v);
// Determinant of the upper-left 3x3 block.
double det3(const Mat4& m);

struct Object;

// One property of a plugin as the XML gave it.
struct Property {
  enum class Kind { Float, Integer, Boolean, String, Vector, Color, Transform, Object };
  Kind kind = Kind::Float;
  std::string name;
  Loc loc;
  double number = 0;       // Float; Integer as a double too
  int64_t integer = 0;     // Integer
  bool boolean = false;    // Boolean
  std::string text;        // String
  std::array<double, 3> vec{};  // Vector (point / vector)
  V3 rgb{0.f};             // Color: linear RGB (rgb, or a spectrum reduced to RGB)
  Mat4 matrix;             // Transform
  std::string ref;         // Object: the id of the object (nested objects get an internal id)
  mutable bool used = false;  // set by the plugin reader that consumed it
};

// One plugin object: `<bsdf type="diffuse" id="white">...</bsdf>`.
struct Object {
  std::string tag, type, id;
  Loc loc;
  std::vector<Property> props;  // in document order; nested objects as Kind::Object
};

struct Document {
  std::map<std::string, std::shared_ptr<Object>> objects;  // by id (aliases resolved)
  std::shared_ptr<Object> scene;                           // the root <scene>
  std::vector<std::string> files;  // every file read, the scene file first
  uint64_t hash = 0;               // digest of the bytes of every file read
  // Where a relative file name is looked up (Mitsuba's file resolver): the <path> folders, the
  // last added first, then the scene file's folder.
  std::vector<std::string> searchPaths;
  std::string resolve(const std::string& name) const;
};

// `name=value` parameters of the command line (Mitsuba's -D), applied before the file's <default>s.
using Parameters = std::vector<std::pair<std::string, std::string>>;

// Input limits (docs/scene-formats.md, "Mitsuba 3").
inline constexpr uint64_t kMaxXmlBytes = uint64_t(64) << 20;  // one file
inline constexpr uint64_t kMaxXmlTotalBytes = uint64_t(256) << 20;  // all files with includes
inline constexpr int kMaxXmlDepth = 64;        // element nesting (a scene needs about 6)
inline constexpr int kMaxIncludeDepth = 15;    // Mitsuba's MI_XML_INCLUDE_MAX_RECURSION
inline constexpr int kMaxIncludes = 1024;      // included files in all (a diamond of includes is exponential)
inline constexpr size_t kMaxParameters = 4096;
inline constexpr size_t kMaxAttributeBytes = size_t(1) << 20;  // an attribute after substitution

// Reads the scene file and its includes into objects. Throws std::runtime_error "file:line: message".
Document readDocument(const std::string& path, const Parameters& params);
// Parses "name=value" (as given to -D); throws std::invalid_argument on a malformed one.
std::pair<std::string, std::string> parseParameter(const std::string& text);

// Linear sRGB of a spectrum of increasing (nm, value) pairs as Mitsuba's spectrum_list_to_srgb
// reduces it in its RGB modes (src/core/spectrum.cpp): 1000 points over 360..830 nm, the pairs'
// linear interpolant inside their range (0 outside) times the CIE 1931 curves, divided by the sum
// of y-bar (MI_CIE_Y_NORMALIZATION: a constant 1 over the whole range has Y = 1), XYZ to linear
// sRGB, then clamped to [0, 1] (`bounded`: reflectances) or to >= 0. Mitsuba tabulates the CIE
// curves; here they are Wyman et al.'s fit (renderer/spectra.h), within about 1% of the table.
V3 spectrumToRgb(const std::vector<std::pair<double, double>>& pairs, bool bounded);

}  // namespace sph::render::readers::mitsuba
