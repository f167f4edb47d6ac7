// The Mitsuba 3 XML layer: pugixml parses each file (its parser is iterative: a deep document
// costs memory, bounded by the file-size cap, not stack); the element walk here is recursive and
// refuses nesting beyond kMaxXmlDepth before it recurses. Semantics follow Mitsuba 3's
// src/core/xml.cpp (parse_xml): see docs/scene-formats.md for every element.
#include "renderer/readers/mitsuba_xml.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include "renderer/readers/text_input.h"
#include "renderer/spectra.h"

namespace sph::render::readers::mitsuba {

namespace fs = std::filesystem;

void failAt(const Loc& at, const std::string& msg) { readers::failAt(at.file, at.line, msg); }

std::array<double, 3> applyPoint(const Mat4& m, const std::array<double, 3>& p) {
  std::array<double, 3> r{};
  for (int i = 0; i < 3; ++i) r[size_t(i)] = m(i, 0) * p[0] + m(i, 1) * p[1] + m(i, 2) * p[2] + m(i, 3);
  return r;
}

std::array<double, 3> applyVector(const Mat4& m, const std::array<double, 3>& v) {
  std::array<double, 3> r{};
  for (int i = 0; i < 3; ++i) r[size_t(i)] = m(i, 0) * v[0] + m(i, 1) * v[1] + m(i, 2) * v[2];
  return r;
}

double det3(const Mat4& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

std::pair<std::string, std::string> parseParameter(const std::string& text) {
  const size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("-D " + shown(text) + ": expected name=value");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

namespace {

using Vec = std::array<double, 3>;

// A file's text and where its lines start (pugixml gives byte offsets).
struct FileText {
  std::string path;
  std::string text;
  std::vector<size_t> newlines;
  mutable bool legacy = false;  // version < 2.0.0: Mitsuba's in-memory upgrade applies
  Loc at(ptrdiff_t offset) const {
    const auto n = std::lower_bound(newlines.begin(), newlines.end(), size_t(std::max<ptrdiff_t>(offset, 0)));
    return {path, 1 + int(n - newlines.begin())};
  }
};

// Mitsuba's tokenizer splits on commas and spaces; tabs and line breaks separate too here
// (exporters write them inside matrix values).
std::vector<std::string> tokens(std::string_view s, const char* delims = ", \t\r\n") {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t a = s.find_first_not_of(delims, i);
    if (a == std::string_view::npos) break;
    const size_t b = std::min(s.find_first_of(delims, a), s.size());
    out.emplace_back(s.substr(a, b - a));
    i = b;
  }
  return out;
}

// Strict numbers: the whole token, finite.
bool toDouble(const std::string& t, double& v) {
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(v) && errno != ERANGE;
}

enum class Tag {
  Boolean, Integer, Float, String, Point, Vector, Spectrum, Rgb, Transform, Translate, Matrix, Rotate, Scale,
  LookAt, Object, Ref, Include, Alias, Default, Path, Invalid
};

Tag tagOf(std::string_view name, bool hasType) {
  static const std::pair<std::string_view, Tag> kTags[] = {
      {"boolean", Tag::Boolean}, {"integer", Tag::Integer}, {"float", Tag::Float}, {"string", Tag::String},
      {"point", Tag::Point}, {"vector", Tag::Vector}, {"spectrum", Tag::Spectrum}, {"rgb", Tag::Rgb},
      {"transform", Tag::Transform}, {"translate", Tag::Translate}, {"matrix", Tag::Matrix},
      {"rotate", Tag::Rotate}, {"scale", Tag::Scale}, {"lookat", Tag::LookAt}, {"ref", Tag::Ref},
      {"include", Tag::Include}, {"alias", Tag::Alias}, {"default", Tag::Default}, {"path", Tag::Path}};
  // The object classes of Mitsuba 3 (their XML aliases).
  static const std::string_view kObjects[] = {"scene", "shape", "bsdf", "emitter", "sensor", "film", "rfilter",
                                              "sampler", "integrator", "texture", "medium", "phase", "volume"};
  if (name == "spectrum" && hasType) return Tag::Object;  // a spectrum plugin is a texture object
  for (const auto& [n, t] : kTags)
    if (n == name) return t;
  for (std::string_view n : kObjects)
    if (n == name) return Tag::Object;
  return Tag::Invalid;
}

bool isTransformOp(Tag t) {
  return t == Tag::Translate || t == Tag::Rotate || t == Tag::Scale || t == Tag::LookAt || t == Tag::Matrix;
}

// Mitsuba's names of the properties whose spectra are not reflectances (not clamped to 1).
bool unboundedSpectrum(const std::string& name) {
  return name == "eta" || name == "k" || name == "int_ior" || name == "ext_ior";
}

// Duff et al. 2017, "Building an Orthonormal Basis, Revisited": the first tangent of n (Mitsuba's
// coordinate_system, used by <lookat> without an up vector).
Vec orthonormalTangent(Vec n) {
  const double sign = std::copysign(1.0, n[2]);
  const double a = -1.0 / (sign + n[2]);
  const double b = n[0] * n[1] * a;
  return {1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]};
}

Vec sub(Vec a, Vec b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec crossd(Vec a, Vec b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dotd(Vec a, Vec b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec normalized(Vec a) {
  const double l = std::sqrt(dotd(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}

class Parser {
 public:
  Parser(const std::string& path, const Parameters& params) : params_(params) {
    if (params_.size() > kMaxParameters) throw std::invalid_argument("more than " + std::to_string(kMaxParameters) + " -D parameters");
    for (const auto& [k, v] : params_)
      if (k.empty()) throw std::invalid_argument("-D with an empty name");
    sceneDir_ = fs::path(path).parent_path();
  }

  Document run(const std::string& path) {
    FileText& f = load(path, nullptr);
    std::error_code ec;
    const fs::path canon = fs::weakly_canonical(path, ec);
    includeStack_.push_back(ec ? path : canon.string());
    pugi::xml_document xml;
    parseXml(f, xml);
    pugi::xml_node root = xml.document_element();
    if (!root) failAt({f.path, 1}, "no root element (expected <scene version=\"3.0.0\">)");
    if (std::string_view(root.name()) != "scene")
      failAt(f.at(root.offset_debug()), "root element <" + std::string(root.name()) + ">: a scene file's root is <scene>");
    const std::string id = element(f, root, nullptr, 0);
    doc_.scene = doc_.objects.at(id);
    resolveAliases();
    for (const fs::path& p : searchPaths_) doc_.searchPaths.push_back(p.string());
    doc_.searchPaths.push_back(sceneDir_.string());
    return std::move(doc_);
  }

 private:
  Parameters params_;
  bool sorted_ = false;
  fs::path sceneDir_;
  std::vector<fs::path> searchPaths_;  // <path> folders, the last added first
  std::vector<std::unique_ptr<FileText>> files_;
  std::vector<std::string> includeStack_;
  std::map<std::string, std::pair<std::string, Loc>> aliases_;  // as -> (id, where)
  uint64_t totalBytes_ = 0;
  int idCounter_ = 0;
  std::unordered_map<const Object*, std::unordered_map<std::string, int>> names_;  // property name -> line
  Document doc_;

  FileText& load(const std::string& path, const Loc* from) {
    if (int(files_.size()) > kMaxIncludes) failAt(*from, "more than " + std::to_string(kMaxIncludes) + " included files (the limit)");
    auto f = std::make_unique<FileText>();
    f->path = path;
    f->text = readText(path, "Mitsuba scene file", "a", kMaxXmlBytes);
    totalBytes_ += f->text.size();
    if (totalBytes_ > kMaxXmlTotalBytes)
      failAt(*from, "the scene and its includes exceed " + std::to_string(kMaxXmlTotalBytes) + " bytes (the limit)");
    for (size_t i = 0; i < f->text.size(); ++i)
      if (f->text[i] == '\n') f->newlines.push_back(i);
    doc_.hash = hashBytes(doc_.hash, f->text);
    doc_.files.push_back(path);
    files_.push_back(std::move(f));
    return *files_.back();
  }

  static void parseXml(const FileText& f, pugi::xml_document& xml) {
    const pugi::xml_parse_result r = xml.load_buffer(f.text.data(), f.text.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!r) failAt(f.at(r.offset), std::string("XML: ") + r.description());
  }

  std::string attr(const pugi::xml_node& n, const char* a) const { return n.attribute(a).value(); }

  // Mitsuba's check_attributes: no attribute outside `allowed`; all of `required`.
  void checkAttributes(const FileText& f, const pugi::xml_node& n, const std::set<std::string>& allowed,
                       const std::set<std::string>& required) const {
    for (const pugi::xml_attribute a : n.attributes())
      if (!allowed.count(a.name()))
        failAt(f.at(n.offset_debug()), "unexpected attribute " + shown(a.name()) + " in element <" + n.name() + ">");
    for (const std::string& r : required)
      if (!n.attribute(r.c_str()))
        failAt(f.at(n.offset_debug()), "missing attribute " + shown(r) + " in element <" + n.name() + ">");
  }

  // Replaces $name by the parameters' values, longest names first (Mitsuba's order, so $ab is not
  // read as $a followed by "b"); a '$' left over is a parameter nobody defined.
  void substitute(const FileText& f, pugi::xml_node n) {
    for (pugi::xml_attribute a : n.attributes()) {
      std::string v = a.value();
      if (v.find('$') == std::string::npos) continue;
      if (!sorted_) {
        std::stable_sort(params_.begin(), params_.end(), [](const auto& x, const auto& y) { return x.first.size() > y.first.size(); });
        sorted_ = true;
      }
      for (const auto& [k, val] : params_) {
        const std::string key = "$" + k;
        for (size_t p = v.find(key); p != std::string::npos; p = v.find(key, p + val.size())) {
          v.replace(p, key.size(), val);
          if (v.size() > kMaxAttributeBytes)
            failAt(f.at(n.offset_debug()), "attribute " + shown(a.name()) + " grows beyond " +
                                               std::to_string(kMaxAttributeBytes) + " bytes by parameter substitution");
        }
      }
      if (const size_t d = v.find('$'); d != std::string::npos) {
        size_t e = d + 1;
        while (e < v.size() && (std::isalnum(static_cast<unsigned char>(v[e])) || v[e] == '_')) ++e;
        failAt(f.at(n.offset_debug()), "undefined parameter " + shown(v.substr(d, e - d)) + " in attribute " +
                                           shown(a.name()) + " of <" + n.name() + "> (give it with -D name=value or a <default>)");
      }
      a.set_value(v.c_str());
    }
  }

  // Mitsuba's upgrade of version < 2.0.0 files: camelCase parameter names to snake_case, <lookAt>.
  static void upgradeLegacy(pugi::xml_node n) {
    if (std::string_view(n.name()) == "lookAt") n.set_name("lookat");
    pugi::xml_attribute na = n.attribute("name");
    if (!na || std::string_view(n.name()) == "default") return;
    std::string s = na.value();
    for (size_t i = 0; i + 1 < s.size(); ++i)
      if (std::islower(static_cast<unsigned char>(s[i])) && std::isupper(static_cast<unsigned char>(s[i + 1]))) {
        s.insert(i + 1, "_");
        for (i += 2; i < s.size() && std::isupper(static_cast<unsigned char>(s[i])); ++i) s[i] = char(std::tolower(s[i]));
      }
    if (s == "diffuse_reflectance" && std::string_view(n.parent().name()) == "bsdf" &&
        std::string_view(n.parent().attribute("type").value()) == "diffuse")
      s = "reflectance";
    na.set_value(s.c_str());
  }

  static bool parseVersion(const std::string& v, bool& legacy) {
    const auto t = tokens(v, " .");
    if (t.size() != 3) return false;
    for (const std::string& p : t)
      if (p.empty() || p.size() > 9 || !std::all_of(p.begin(), p.end(), [](char c) { return c >= '0' && c <= '9'; })) return false;
    legacy = std::stoul(t[0]) < 2;
    return true;
  }

  // A property of `parent` named `name` (default: the element's name attribute); a name given
  // twice is an error (an index per object keeps a scene of 10^5 shapes linear).
  Property& addProperty(const FileText& f, const pugi::xml_node& n, Object* parent, Property::Kind kind,
                        std::string name = {}) {
    Property p;
    p.kind = kind;
    p.name = name.empty() ? attr(n, "name") : std::move(name);
    p.loc = f.at(n.offset_debug());
    auto [it, fresh] = names_[parent].emplace(p.name, p.loc.line);
    if (!fresh)
      failAt(p.loc, "property " + shown(p.name) + " given twice in <" + parent->tag + "> (first at line " + std::to_string(it->second) + ")");
    parent->props.push_back(std::move(p));
    return parent->props.back();
  }

  double number(const FileText& f, const pugi::xml_node& n, const std::string& t, const char* what) const {
    double v;
    if (!toDouble(t, v)) failAt(f.at(n.offset_debug()), "could not parse " + std::string(what) + " " + shown(t) + " in <" + n.name() + ">");
    return v;
  }

  // x/y/z attributes, or value="a" / value="a b c" (Mitsuba's expand_value_to_xyz).
  Vec xyz(const FileText& f, const pugi::xml_node& n, double dflt) const {
    Vec v{dflt, dflt, dflt};
    if (n.attribute("value")) {
      if (n.attribute("x") || n.attribute("y") || n.attribute("z"))
        failAt(f.at(n.offset_debug()), "<" + std::string(n.name()) + ">: can't mix 'value' and 'x'/'y'/'z' attributes");
      const auto t = tokens(attr(n, "value"));
      if (t.size() != 1 && t.size() != 3) failAt(f.at(n.offset_debug()), "<" + std::string(n.name()) + ">: 'value' must have 1 or 3 elements");
      for (size_t i = 0; i < 3; ++i) v[i] = number(f, n, t[t.size() == 1 ? 0 : i], "number");
      return v;
    }
    const char* names[3] = {"x", "y", "z"};
    for (size_t i = 0; i < 3; ++i)
      if (n.attribute(names[i])) v[i] = number(f, n, attr(n, names[i]), "number");
    return v;
  }

  Vec namedVector(const FileText& f, const pugi::xml_node& n, const char* a) const {
    const auto t = tokens(attr(n, a));
    if (t.size() != 3) failAt(f.at(n.offset_debug()), "<" + std::string(n.name()) + ">: " + shown(a) + " must have exactly 3 elements");
    return {number(f, n, t[0], "number"), number(f, n, t[1], "number"), number(f, n, t[2], "number")};
  }

  Mat4 transformOp(const FileText& f, const pugi::xml_node& n, Tag tag) const;
  void property(const FileText& f, pugi::xml_node n, Tag tag, Object* parent);
  V3 spectrum(const FileText& f, const pugi::xml_node& n, bool withinEmitter);
  fs::path resolve(const fs::path& p) const;
  void include(const FileText& f, const pugi::xml_node& n, Object* parent, int depth);

  // Parses element n under `parent` (null: the root); returns the id of an object element.
  std::string element(const FileText& f, pugi::xml_node n, Object* parent, int depth);
  std::string object(const FileText& f, pugi::xml_node n, Object* parent, int depth);
  void resolveAliases();
};

Mat4 Parser::transformOp(const FileText& f, const pugi::xml_node& n, Tag tag) const {
  Mat4 m;
  const Loc at = f.at(n.offset_debug());
  if (tag == Tag::Translate) {
    checkAttributes(f, n, {"x", "y", "z", "value"}, {});
    const Vec t = xyz(f, n, 0);
    for (int i = 0; i < 3; ++i) m(i, 3) = t[size_t(i)];
  } else if (tag == Tag::Scale) {
    checkAttributes(f, n, {"x", "y", "z", "value"}, {});
    const Vec s = xyz(f, n, 1);
    for (int i = 0; i < 3; ++i) m(i, i) = s[size_t(i)];
  } else if (tag == Tag::Rotate) {
    checkAttributes(f, n, {"x", "y", "z", "value", "angle"}, {"angle"});
    const Vec axis = xyz(f, n, 0);
    const double len = std::sqrt(dotd(axis, axis));
    if (!(len > 0)) failAt(at, "<rotate>: the axis (x, y, z) is zero");
    const Vec a = normalized(axis);
    const double th = number(f, n, attr(n, "angle"), "angle") * kPi / 180.0;
    const double c = std::cos(th), s = std::sin(th), t = 1 - c;
    // Rodrigues' rotation about a (right-handed, angle in degrees), as Mitsuba's Transform4f::rotate.
    const double r[9] = {t * a[0] * a[0] + c, t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1],
                         t * a[0] * a[1] + s * a[2], t * a[1] * a[1] + c, t * a[1] * a[2] - s * a[0],
                         t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], t * a[2] * a[2] + c};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m(i, j) = r[3 * i + j];
  } else if (tag == Tag::LookAt) {
    checkAttributes(f, n, {"origin", "target", "up"}, {"origin", "target"});
    const Vec o = namedVector(f, n, "origin"), tg = namedVector(f, n, "target");
    Vec up = n.attribute("up") ? namedVector(f, n, "up") : Vec{0, 0, 0};
    const Vec d0 = sub(tg, o);
    if (!(dotd(d0, d0) > 0)) failAt(at, "invalid <lookat>: origin equals target");
    const Vec dir = normalized(d0);
    if (dotd(up, up) == 0) up = orthonormalTangent(dir);
    const Vec l0 = crossd(up, dir);
    if (!(dotd(l0, l0) > 1e-30 * dotd(up, up))) failAt(at, "invalid <lookat>: 'up' is parallel to the view direction");
    const Vec left = normalized(l0), newUp = crossd(dir, left);
    // Mitsuba's Transform4f::look_at: the columns are left, up, direction, origin.
    for (int i = 0; i < 3; ++i) {
      m(i, 0) = left[size_t(i)], m(i, 1) = newUp[size_t(i)], m(i, 2) = dir[size_t(i)], m(i, 3) = o[size_t(i)];
    }
  } else {  // Matrix: 16 values row-major, or 9 of the upper-left 3x3
    checkAttributes(f, n, {"value"}, {"value"});
    const auto t = tokens(attr(n, "value"));
    if (t.size() != 16 && t.size() != 9) failAt(at, "<matrix>: expected 16 or 9 values, got " + std::to_string(t.size()));
    const int k = t.size() == 16 ? 4 : 3;
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) m(i, j) = number(f, n, t[size_t(k) * size_t(i) + size_t(j)], "matrix value");
    if (k == 4 && (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1))
      failAt(at, "<matrix>: the last row must be 0 0 0 1 (projective transforms are not supported)");
  }
  return m;
}

V3 Parser::spectrum(const FileText& f, const pugi::xml_node& n, bool withinEmitter) {
  checkAttributes(f, n, {"name", "value", "filename"}, {"name"});
  const Loc at = f.at(n.offset_debug());
  const bool hasValue = n.attribute("value"), hasFile = n.attribute("filename");
  if (hasValue == hasFile) failAt(at, "<spectrum> needs exactly one of 'value' or 'filename'");
  std::vector<std::pair<double, double>> pairs;
  if (hasValue) {
    const auto t = tokens(attr(n, "value"));
    if (t.size() == 1 && t[0].find(':') == std::string::npos)
      return V3(float(number(f, n, t[0], "spectrum value")));  // uniform: grey in Mitsuba's RGB modes
    for (const std::string& tok : t) {
      const auto p = tokens(tok, ":");
      if (p.size() != 2 || tok.find(':') != tok.rfind(':')) failAt(at, "<spectrum>: expected wavelength:value pairs, got " + shown(tok));
      pairs.emplace_back(number(f, n, p[0], "wavelength"), number(f, n, p[1], "spectrum value"));
    }
  } else {  // Mitsuba's .spd text: "wavelength value" per line, '#' comments
    const FileText& sf = load(resolve(attr(n, "filename")).string(), &at);
    int line = 0;
    for (size_t pos = 0; pos <= sf.text.size();) {
      const size_t end = std::min(sf.text.find('\n', pos), sf.text.size());
      const std::string_view ln(sf.text.data() + pos, end - pos);
      pos = end + 1, ++line;
      const auto w = tokens(ln, " \t\r");
      if (w.empty() || w[0][0] == '#') continue;
      double a, b;
      if (w.size() != 2 || !toDouble(w[0], a) || !toDouble(w[1], b)) failAt({sf.path, line}, "spectrum file: expected 'wavelength value'");
      pairs.emplace_back(a, b);
    }
  }
  if (pairs.size() < 2) failAt(at, "<spectrum>: a sampled spectrum needs at least 2 wavelength:value pairs");
  for (size_t i = 1; i < pairs.size(); ++i)
    if (!(pairs[i].first > pairs[i - 1].first)) failAt(at, "<spectrum>: wavelengths must increase");
  return spectrumToRgb(pairs, !(withinEmitter || unboundedSpectrum(attr(n, "name"))));
}

void Parser::property(const FileText& f, pugi::xml_node n, Tag tag, Object* parent) {
  const Loc at = f.at(n.offset_debug());
  const std::string tagName = n.name();
  switch (tag) {
    case Tag::String:
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      addProperty(f, n, parent, Property::Kind::String).text = attr(n, "value");
      break;
    case Tag::Float: {
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      const double v = number(f, n, attr(n, "value"), "floating point value");
      addProperty(f, n, parent, Property::Kind::Float).number = v;
      break;
    }
    case Tag::Integer: {
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      std::string t = attr(n, "value");
      while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back()))) t.pop_back();
      errno = 0;
      char* end = nullptr;
      const long long v = std::strtoll(t.c_str(), &end, 10);
      if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE) failAt(at, "could not parse integer value " + shown(attr(n, "value")));
      Property& p = addProperty(f, n, parent, Property::Kind::Integer);
      p.integer = v, p.number = double(v);
      break;
    }
    case Tag::Boolean: {
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      std::string v = attr(n, "value");
      std::transform(v.begin(), v.end(), v.begin(), [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); });
      if (v != "true" && v != "false") failAt(at, "could not parse boolean value " + shown(attr(n, "value")) + " (must be true or false)");
      addProperty(f, n, parent, Property::Kind::Boolean).boolean = v == "true";
      break;
    }
    case Tag::Point:
    case Tag::Vector: {
      checkAttributes(f, n, {"name", "value", "x", "y", "z"}, {"name"});
      const Vec v = xyz(f, n, 0);
      addProperty(f, n, parent, Property::Kind::Vector).vec = v;
      break;
    }
    case Tag::Rgb: {
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      const auto t = tokens(attr(n, "value"));
      if (t.size() != 1 && t.size() != 3) failAt(at, "<rgb> needs one or three values, got " + shown(attr(n, "value")));
      V3 c;
      for (int i = 0; i < 3; ++i) (&c.x)[i] = float(number(f, n, t[t.size() == 1 ? 0 : size_t(i)], "RGB value"));
      addProperty(f, n, parent, Property::Kind::Color).rgb = c;
      break;
    }
    case Tag::Spectrum: {
      const V3 c = spectrum(f, n, parent->tag == "emitter");
      addProperty(f, n, parent, Property::Kind::Color).rgb = c;
      break;
    }
    case Tag::Transform: {
      checkAttributes(f, n, {"name"}, {"name"});
      Mat4 m;
      for (pugi::xml_node c : n.children()) {
        if (c.type() != pugi::node_element) failAt(f.at(c.offset_debug()), "unexpected content in <transform>");
        substitute(f, c);
        if (f.legacy) upgradeLegacy(c);
        const Tag ct = tagOf(c.name(), c.attribute("type"));
        if (!isTransformOp(ct)) failAt(f.at(c.offset_debug()), "<" + std::string(c.name()) + "> cannot occur in a <transform> (only translate, rotate, scale, lookat, matrix)");
        if (c.first_child()) failAt(f.at(c.offset_debug()), "<" + std::string(c.name()) + "> has child elements");
        m = transformOp(f, c, ct) * m;  // each operation applies after the ones before it
      }
      addProperty(f, n, parent, Property::Kind::Transform).matrix = m;
      return;
    }
    default:
      failAt(at, "<" + tagName + "> must be inside a <transform>");
  }
  if (n.first_child()) failAt(at, "node <" + std::string(n.first_child().name()) + "> cannot occur as child of a property");
}

// Mitsuba's file resolver: the <path> folders (the last added first), then the scene file's folder.
fs::path Parser::resolve(const fs::path& p) const {
  if (!p.is_relative()) return p;
  for (const fs::path& dir : searchPaths_)
    if (std::error_code ec; fs::exists(dir / p, ec)) return dir / p;
  return sceneDir_ / p;
}

void Parser::include(const FileText& f, const pugi::xml_node& n, Object* parent, int depth) {
  checkAttributes(f, n, {"filename"}, {"filename"});
  const Loc at = f.at(n.offset_debug());
  const fs::path p = resolve(attr(n, "filename"));
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(p, ec);
  const std::string key = ec ? p.string() : canon.string();
  if (std::find(includeStack_.begin(), includeStack_.end(), key) != includeStack_.end()) {
    std::string chain;
    for (const std::string& s : includeStack_) chain += fs::path(s).filename().string() + " -> ";
    failAt(at, "include cycle: " + chain + fs::path(key).filename().string());
  }
  if (int(includeStack_.size()) > kMaxIncludeDepth) failAt(at, "includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " levels (the limit)");
  if (!fs::exists(p, ec)) failAt(at, "included file " + shown(p.string()) + " not found");
  FileText& g = load(p.string(), &at);
  pugi::xml_document xml;
  parseXml(g, xml);
  pugi::xml_node root = xml.document_element();
  if (!root) failAt({g.path, 1}, "included file has no root element");
  includeStack_.push_back(key);
  if (std::string_view(root.name()) == "scene") {
    substitute(g, root);
    checkAttributes(g, root, {"version"}, {});
    if (root.attribute("version") && !parseVersion(attr(root, "version"), g.legacy))
      failAt(g.at(root.offset_debug()), "could not parse version number " + shown(attr(root, "version")));
    for (pugi::xml_node c : root.children()) element(g, c, parent, depth);
  } else {
    element(g, root, parent, 0);  // the root of a file: needs its version
  }
  includeStack_.pop_back();
}

std::string Parser::object(const FileText& f, pugi::xml_node n, Object* parent, int depth) {
  checkAttributes(f, n, {"type", "id", "name", "version"}, {});
  auto obj = std::make_shared<Object>();
  obj->tag = n.name();
  obj->type = std::string_view(n.name()) == "scene" ? "scene" : attr(n, "type");
  obj->loc = f.at(n.offset_debug());
  if (obj->type.empty()) failAt(obj->loc, "<" + obj->tag + "> needs a 'type'");
  obj->id = attr(n, "id");
  if (!obj->id.empty() && obj->id[0] == '_')
    failAt(obj->loc, "invalid id " + shown(obj->id) + ": leading underscores are reserved for internal identifiers");
  if (obj->id.empty()) obj->id = "_unnamed_" + std::to_string(idCounter_++);
  if (auto it = doc_.objects.find(obj->id); it != doc_.objects.end())
    failAt(obj->loc, "<" + obj->tag + "> has duplicate id " + shown(obj->id) + " (previous at " + it->second->loc.file + ":" +
                         std::to_string(it->second->loc.line) + ")");
  if (aliases_.count(obj->id)) failAt(obj->loc, "<" + obj->tag + "> has the id " + shown(obj->id) + " of an <alias>");
  doc_.objects[obj->id] = obj;
  for (pugi::xml_node c : n.children()) element(f, c, obj.get(), depth + 1);
  if (parent) {
    std::string name = attr(n, "name");
    if (name.empty()) name = "_arg_" + std::to_string(parent->props.size());
    addProperty(f, n, parent, Property::Kind::Object, name).ref = obj->id;
  }
  return obj->id;
}

std::string Parser::element(const FileText& f, pugi::xml_node n, Object* parent, int depth) {
  if (n.type() == pugi::node_comment || n.type() == pugi::node_declaration || n.type() == pugi::node_pi ||
      n.type() == pugi::node_doctype)
    return "";
  const Loc at = f.at(n.offset_debug());
  if (n.type() != pugi::node_element) failAt(at, "unexpected content (text is not part of the format)");
  if (depth > kMaxXmlDepth) failAt(at, "elements nested deeper than " + std::to_string(kMaxXmlDepth) + " levels (the limit)");
  substitute(f, n);
  if (pugi::xml_attribute v = n.attribute("version")) {
    if (!parseVersion(v.value(), f.legacy)) failAt(at, "could not parse version number " + shown(v.value()));
  } else if (depth == 0) {
    failAt(at, "missing version attribute in root element <" + std::string(n.name()) + ">");
  }
  if (f.legacy) upgradeLegacy(n);
  if (const char* nm = n.attribute("name").value(); nm[0] == '_')
    failAt(at, "invalid parameter name " + shown(nm) + ": leading underscores are reserved for internal identifiers");
  const Tag tag = tagOf(n.name(), n.attribute("type"));
  if (tag == Tag::Invalid) failAt(at, "unexpected tag <" + std::string(n.name()) + ">");
  if (!parent && tag != Tag::Object) failAt(at, "root element <" + std::string(n.name()) + "> must be an object");
  if (n.attribute("version") && depth != 0) failAt(at, "'version' is an attribute of the root element only");
  if (tag == Tag::Object) {
    if (std::string_view(n.name()) == "scene" && parent) failAt(at, "<scene> inside another object");
    return object(f, n, parent, depth);
  }
  switch (tag) {
    case Tag::Ref: {
      checkAttributes(f, n, {"id", "name"}, {"id"});
      std::string name = attr(n, "name");
      if (name.empty()) name = "_arg_" + std::to_string(parent->props.size());
      addProperty(f, n, parent, Property::Kind::Object, name).ref = attr(n, "id");
      break;
    }
    case Tag::Alias: {
      checkAttributes(f, n, {"id", "as"}, {"id", "as"});
      const std::string src = attr(n, "id"), dst = attr(n, "as");
      if (doc_.objects.count(dst) || aliases_.count(dst)) failAt(at, "<alias> to the id " + shown(dst) + " which is taken");
      if (!doc_.objects.count(src) && !aliases_.count(src)) failAt(at, "<alias>: referenced id " + shown(src) + " not found");
      aliases_[dst] = {src, at};
      break;
    }
    case Tag::Default: {
      checkAttributes(f, n, {"name", "value"}, {"name", "value"});
      const std::string name = attr(n, "name");
      if (name.empty()) failAt(at, "<default>: the name must not be empty");
      if (std::none_of(params_.begin(), params_.end(), [&](const auto& kv) { return kv.first == name; })) {
        if (params_.size() >= kMaxParameters) failAt(at, "more than " + std::to_string(kMaxParameters) + " parameters");
        params_.emplace_back(name, attr(n, "value"));
        sorted_ = false;
      }
      break;
    }
    case Tag::Path: {
      checkAttributes(f, n, {"value"}, {"value"});
      if (!parent || parent->tag != "scene") failAt(at, "<path> can only be a child of the root <scene>");
      fs::path p = attr(n, "value");
      if (p.is_relative()) p = fs::path(f.path).parent_path() / p;
      if (std::error_code ec; !fs::is_directory(p, ec)) failAt(at, "<path>: folder " + shown(p.string()) + " not found");
      searchPaths_.insert(searchPaths_.begin(), p);
      break;
    }
    case Tag::Include:
      include(f, n, parent, depth);
      break;
    default:
      property(f, n, tag, parent);
  }
  if (tag != Tag::Transform && tag != Tag::Include && n.first_child())
    failAt(at, "node <" + std::string(n.first_child().name()) + "> cannot occur as child of <" + n.name() + ">");
  return "";
}

void Parser::resolveAliases() {
  // An alias names an object, or another alias defined before it (no cycles: each refers back).
  for (const auto& [as, target] : aliases_) {
    std::string id = target.first;
    for (int hops = 0; !doc_.objects.count(id); ++hops) {
      auto it = aliases_.find(id);
      if (it == aliases_.end() || hops > int(aliases_.size())) failAt(target.second, "<alias>: id " + shown(target.first) + " not found");
      id = it->second.first;
    }
    doc_.objects[as] = doc_.objects.at(id);
  }
}

}  // namespace

V3 spectrumToRgb(const std::vector<std::pair<double, double>>& pairs, bool bounded) {
  constexpr int kSteps = 1000;
  constexpr double kMin = 360, kMax = 830;
  double yBar = 0;  // 1 / MI_CIE_Y_NORMALIZATION, of the same curves and sum
  double xyz[3] = {0, 0, 0};
  size_t k = 0;
  for (int i = 0; i < kSteps; ++i) {
    const double w = kMin + (i / double(kSteps - 1)) * (kMax - kMin);
    const V3 c = spectra::cieXyz(w);
    yBar += c.y;
    if (w < pairs.front().first || w > pairs.back().first) continue;
    while (k + 2 < pairs.size() && pairs[k + 1].first <= w) ++k;
    const auto [w0, v0] = pairs[k];
    const auto [w1, v1] = pairs[k + 1];
    const double v = ((w - w1) * v0 + (w0 - w) * v1) / (w0 - w1);
    xyz[0] += c.x * v, xyz[1] += c.y * v, xyz[2] += c.z * v;
  }
  V3 rgb = spectra::xyzToLinearSrgb(V3(float(xyz[0] / yBar), float(xyz[1] / yBar), float(xyz[2] / yBar)));
  for (int i = 0; i < 3; ++i) (&rgb.x)[i] = std::clamp((&rgb.x)[i], 0.0f, bounded ? 1.0f : INFINITY);
  return rgb;
}

std::string Document::resolve(const std::string& name) const {
  const fs::path p = name;
  if (!p.is_relative() || searchPaths.empty()) return name;
  for (const std::string& dir : searchPaths)
    if (std::error_code ec; fs::exists(fs::path(dir) / p, ec)) return (fs::path(dir) / p).string();
  return (fs::path(searchPaths.back()) / p).string();
}

Document readDocument(const std::string& path, const Parameters& params) {
  Parser p(path, params);
  return p.run(path);
}

}  // namespace sph::render::readers::mitsuba
