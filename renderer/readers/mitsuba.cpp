// Mitsuba 3 plugins -> the renderer. Each plugin reads its parameters with Mitsuba's defaults
// (Mitsuba 3's src/sensors/perspective.cpp, src/shapes/*.cpp, src/bsdfs/*.cpp, src/emitters/*.cpp,
// src/films/hdrfilm.cpp, src/integrators/path.cpp); a parameter no plugin read is an error, as in
// Mitsuba ("unreferenced property").
#include "renderer/readers/mitsuba.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "image/image.h"
#include "renderer/env.h"
#include "renderer/readers/material_rules.h"
#include "renderer/readers/obj.h"
#include "renderer/readers/ply.h"
#include "renderer/readers/readers.h"
#include "renderer/readers/text_input.h"
#include "renderer/textures/checkerboard.h"
#include "renderer/textures/constant.h"
#include "renderer/textures/imagemap.h"
#include "renderer/spectra.h"

namespace sph::render::readers {

namespace fs = std::filesystem;
using mitsuba::Document;
using mitsuba::Loc;
using mitsuba::Mat4;
using mitsuba::Object;
using mitsuba::Property;
using Vec = std::array<double, 3>;

namespace {

// Largest environment image (pixels), as for the JSON scene's image environment.
constexpr uint64_t kMaxEnvironmentPixels = uint64_t(1) << 25;

// "file:line: message" (built by appending: GCC 12 warns falsely, -Wrestrict, on temporaries' +).
std::string located(const Loc& at, const std::string& msg) {
  std::string s = at.file;
  return s.append(":").append(std::to_string(at.line)).append(": ").append(msg);
}

std::string describe(const Object& o) { return "<" + o.tag + " type=\"" + o.type + "\">"; }

V3 toV3(const Vec& v) { return {float(v[0]), float(v[1]), float(v[2])}; }
float minComp(V3 a) { return std::min(a.x, std::min(a.y, a.z)); }

// One plugin's parameters, each marked when read; done() refuses the ones nobody read.
class Plugin {
 public:
  Plugin(const Document& d, const Object& o) : d_(d), o_(o) {}
  const Object& object() const { return o_; }
  const Loc& loc() const { return o_.loc; }

  const Property* find(const std::string& name) const {
    for (const Property& p : o_.props)
      if (p.name == name) return &p;
    return nullptr;
  }
  bool has(const std::string& name) const { return find(name) != nullptr; }

  const Property& expect(const Property& p, Property::Kind k, const char* what) const {
    if (p.kind != k) mitsuba::failAt(p.loc, describe(o_) + ": " + shown(p.name) + " must be " + what);
    p.used = true;
    return p;
  }
  double number(const std::string& name, double dflt, double lo, double hi) const {
    const Property* p = find(name);
    if (!p) return dflt;
    if (p->kind != Property::Kind::Integer) expect(*p, Property::Kind::Float, "a <float>");
    p->used = true;
    if (!(p->number >= lo && p->number <= hi))
      mitsuba::failAt(p->loc, describe(o_) + ": " + shown(name) + " = " + fmtNum(p->number) + " is outside [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
    return p->number;
  }
  int64_t integer(const std::string& name, int64_t dflt, int64_t lo, int64_t hi) const {
    const Property* p = find(name);
    if (!p) return dflt;
    expect(*p, Property::Kind::Integer, "an <integer>");
    if (p->integer < lo || p->integer > hi)
      mitsuba::failAt(p->loc, describe(o_) + ": " + shown(name) + " = " + std::to_string(p->integer) + " is outside [" +
                                  std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return p->integer;
  }
  bool boolean(const std::string& name, bool dflt) const {
    const Property* p = find(name);
    return p ? expect(*p, Property::Kind::Boolean, "a <boolean>").boolean : dflt;
  }
  std::string string(const std::string& name, const std::string& dflt) const {
    const Property* p = find(name);
    return p ? expect(*p, Property::Kind::String, "a <string>").text : dflt;
  }
  Vec point(const std::string& name, Vec dflt) const {
    const Property* p = find(name);
    return p ? expect(*p, Property::Kind::Vector, "a <point>").vec : dflt;
  }
  Mat4 transform(const std::string& name) const {
    const Property* p = find(name);
    return p ? expect(*p, Property::Kind::Transform, "a <transform>").matrix : Mat4{};
  }
  const Object& deref(const Property& p) const {
    auto it = d_.objects.find(p.ref);
    if (it == d_.objects.end()) mitsuba::failAt(p.loc, describe(o_) + ": reference to unknown object id " + shown(p.ref));
    return *it->second;
  }
  // A constant colour parameter: <rgb>, <spectrum>, a <float> (grey), or an srgb/uniform texture;
  // other textures are refused here (Builder::colourParam binds bitmap and checkerboard ones).
  V3 color(const std::string& name, V3 dflt) const {
    const Property* p = find(name);
    if (!p) return dflt;
    p->used = true;
    if (p->kind == Property::Kind::Color) return p->rgb;
    if (p->kind == Property::Kind::Float || p->kind == Property::Kind::Integer) return V3(float(p->number));
    if (p->kind == Property::Kind::Object) {
      const Object& t = deref(*p);
      const Plugin tp(d_, t);
      if (t.tag == "texture" && (t.type == "srgb" || t.type == "uniform")) {
        const V3 c = t.type == "srgb" ? tp.color("color", V3(0.5f)) : V3(float(tp.number("value", 1, -1e30, 1e30)));
        tp.done();
        return c;
      }
      mitsuba::failAt(t.loc, describe(t) + " as " + shown(name) + " of " + describe(o_) +
                                 ": not supported for this parameter (a constant colour is needed; bitmap and checkerboard "
                                 "textures apply to reflectance, specular_reflectance, specular_transmittance and alpha)");
    }
    mitsuba::failAt(p->loc, describe(o_) + ": " + shown(name) + " must be a colour (<rgb>, <spectrum> or <float>)");
  }
  // The nested objects of a tag ("bsdf"), in document order (references included).
  std::vector<const Object*> children(const std::string& tag) const {
    std::vector<const Object*> out;
    for (const Property& p : o_.props)
      if (p.kind == Property::Kind::Object) {
        const Object& c = deref(p);
        if (c.tag == tag) {
          p.used = true;
          out.push_back(&c);
        }
      }
    return out;
  }
  void done() const {
    for (const Property& p : o_.props)
      if (!p.used) {
        if (p.kind == Property::Kind::Object) {
          const Object& c = deref(p);
          mitsuba::failAt(p.loc, describe(c) + " cannot be used inside " + describe(o_));
        }
        mitsuba::failAt(p.loc, "unreferenced property " + shown(p.name) + " in " + describe(o_) +
                                   " (not a parameter of the plugin, or one this reader does not support)");
      }
  }
  [[noreturn]] void refuse(const std::string& why) const { mitsuba::failAt(o_.loc, describe(o_) + ": " + why); }

 private:
  const Document& d_;
  const Object& o_;
};

// Refractive indices of Mitsuba's named materials (Mitsuba 3, include/mitsuba/render/ior.h).
bool namedIor(const std::string& name, double& ior) {
  static const std::pair<const char*, double> kIors[] = {
      {"vacuum", 1.0}, {"helium", 1.00004}, {"hydrogen", 1.00013}, {"air", 1.000277}, {"carbon dioxide", 1.00045},
      {"water", 1.3330}, {"acetone", 1.36}, {"ethanol", 1.361}, {"carbon tetrachloride", 1.461}, {"glycerol", 1.4729},
      {"benzene", 1.501}, {"silicone oil", 1.52045}, {"bromine", 1.661}, {"water ice", 1.31}, {"fused quartz", 1.458},
      {"pyrex", 1.470}, {"acrylic glass", 1.49}, {"polypropylene", 1.49}, {"bk7", 1.5046}, {"sodium chloride", 1.544},
      {"amber", 1.55}, {"pet", 1.5750}, {"diamond", 2.419}};
  for (const auto& [n, v] : kIors)
    if (name == n) return ior = v, true;
  return false;
}

double iorParam(const Plugin& p, const std::string& name, const char* dflt) {
  const Property* q = p.find(name);
  double v = 0;
  if (q && q->kind == Property::Kind::String) {
    q->used = true;
    if (!namedIor(q->text, v)) mitsuba::failAt(q->loc, describe(p.object()) + ": unknown IOR name " + shown(q->text));
    return v;
  }
  if (q) return p.number(name, 0, 1.0, 4.0);
  namedIor(dflt, v);
  return v;
}

struct Geometry {
  std::vector<V3> positions, normals;
  std::vector<uint32_t> indices;
  // Texture coordinates per corner (aligned with indices) as the renderer reads them: Mitsuba's
  // uv with v turned over (v' = 1 - v: Mitsuba's images have v = 0 at the top row and its mesh
  // loaders flip the files' v, the renderer keeps the files' v with v = 0 at the bottom row).
  std::vector<tex::TexCoord> uvs;
};

class Builder {
 public:
  Builder(const Document& d, Scene& s) : d_(d), s_(s) {}
  void run();

 private:
  const Document& d_;
  Scene& s_;
  std::map<const Object*, uint32_t> bsdfs_;                          // bsdf -> material
  std::map<std::pair<uint32_t, std::array<float, 3>>, uint32_t> emissive_;  // (material, radiance) -> material
  bool sensorDone_ = false, integratorDone_ = false;
  std::string summary_;  // how the file's sampler and integrator settings were mapped
  void note(const std::string& s) { summary_.append(summary_.empty() ? "Mitsuba settings: " : "; ").append(s); }
  uint64_t hash_ = 0;
  std::map<const Object*, uint32_t> groups_;  // shapegroup -> Scene::prototypes
  Prototype* group_ = nullptr;                // the shapegroup whose shapes are being read

  void sensor(const Object& o);
  void film(const Plugin& sensor, const Object& o, double& aspect);
  void sampler(const Object& o);
  void integrator(const Object& o);
  void emitter(const Object& o);
  void spotEmitter(const Plugin& p);
  void directionalEmitter(const Plugin& p);
  void envmapEmitter(const Plugin& p);
  void shape(const Object& o);
  uint32_t shapegroup(const Object& o);
  void instance(const Object& o);
  Material bsdf(const Object& o, bool twoSided);
  template <class T>
  tex::TexturePtr<T> texture(const Plugin& p, const std::string& name);
  void colourParam(Material& m, const Plugin& p, const char* key, const std::string& name, V3 dflt);
  void alphaParam(Material& m, const Plugin& p, const char* key);
  std::map<std::pair<std::string, bool>, std::shared_ptr<const tex::TexelImage>> images_;  // (file, raw)
  void conductor(const Plugin& p, Material& m, bool rough);
  void dielectric(const Plugin& p, Material& m, const std::string& type);
  void roughPlastic(const Plugin& p, Material& m);
  uint32_t material(const Plugin& shape);
  Geometry analytic(const Plugin& p, const std::string& type);
  void addMesh(const Plugin& p, Geometry g, const Mat4& m, bool reverse, uint32_t mat);
};

void Builder::run() {
  const Plugin scene(d_, *d_.scene);
  for (const Property& p : d_.scene->props) {
    if (p.kind != Property::Kind::Object) continue;
    const Object& o = scene.deref(p);
    p.used = true;
    if (o.tag == "sensor") sensor(o);
    else if (o.tag == "integrator") integrator(o);
    else if (o.tag == "shape") shape(o);
    else if (o.tag == "emitter") emitter(o);
    else if (o.tag == "bsdf" || o.tag == "texture") continue;  // used where referenced
    else mitsuba::failAt(o.loc, describe(o) + " at the top level of the scene is not supported");
  }
  scene.done();
  if (!sensorDone_) mitsuba::failAt(d_.scene->loc, "the scene has no <sensor> (the renderer needs a camera)");
  if (!integratorDone_) {  // Mitsuba's default: a path tracer of unbounded depth
    s_.fileSettings.maxDepth = 1024;
    note("no integrator (Mitsuba's path, unbounded depth) -> --max-depth 1024");
  }
  s_.fileSettings.summary = summary_;
  if (s_.meshes.empty() && s_.spheres.empty() && s_.disks.empty() && s_.instances.empty())
    mitsuba::failAt(d_.scene->loc, "the scene has no shapes");
}

void Builder::sensor(const Object& o) {
  const Plugin p(d_, o);
  if (sensorDone_) {
    s_.warnings.push_back(located(o.loc, describe(o) + " ignored: the first sensor renders (as Mitsuba's default)"));
    return;
  }
  sensorDone_ = true;
  if (o.type != "perspective") p.refuse("the renderer has only the perspective (pinhole) camera");
  double aspect = 768.0 / 576.0;
  s_.width = 768, s_.height = 576;  // hdrfilm's defaults
  bool haveFilm = false;
  for (const Object* f : p.children("film")) {
    if (haveFilm) mitsuba::failAt(f->loc, "a sensor has one <film>");
    film(p, *f, aspect), haveFilm = true;
  }
  for (const Object* s : p.children("sampler")) sampler(*s);
  if (!haveFilm) s_.warnings.push_back(located(o.loc, "no <film>: hdrfilm's defaults (768x576, gaussian filter approximated by the renderer's box filter)"));
  // Mitsuba's parse_fov (src/render/sensor.cpp): the horizontal fov from fov + fov_axis or from a
  // 35 mm focal length (diagonal); the renderer's camera takes the vertical one.
  if (p.has("fov") && p.has("focal_length")) p.refuse("give either 'fov' or 'focal_length', not both");
  double fov = 0;
  std::string axis;
  if (p.has("fov")) {
    fov = p.number("fov", 0, 1e-6, 180);
    axis = p.string("fov_axis", "x");
    std::transform(axis.begin(), axis.end(), axis.begin(), [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); });
    if (axis == "smaller" || axis == "larger") axis.assign(1, (axis == "smaller") == (aspect > 1) ? 'y' : 'x');
  } else {
    std::string f = p.string("focal_length", "50mm");
    if (f.size() > 2 && f.compare(f.size() - 2, 2, "mm") == 0) f.resize(f.size() - 2);
    char* end = nullptr;
    const double mm = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || !(mm > 0) || !std::isfinite(mm)) p.refuse("could not parse 'focal_length' (expected <x>mm)");
    fov = 2.0 * std::atan(std::sqrt(36.0 * 36.0 + 24.0 * 24.0) / (2.0 * mm)) * 180.0 / kPi;
    axis = "diagonal";
  }
  const double t = std::tan(0.5 * fov * kPi / 180.0);
  double tanX;
  if (axis == "x") tanX = t;
  else if (axis == "y") tanX = t * aspect;
  else if (axis == "diagonal") tanX = t / std::sqrt(1.0 + 1.0 / (aspect * aspect));
  else p.refuse("'fov_axis' must be one of x, y, smaller, larger, diagonal");
  const double fovX = 2.0 * std::atan(tanX) * 180.0 / kPi;
  if (!(fovX > 0 && fovX < 180)) p.refuse("the horizontal field of view must be in (0, 180) degrees");
  const double fovY = 2.0 * std::atan(tanX / aspect) * 180.0 / kPi;
  if (!(fovY >= 0.01 && fovY <= 179)) p.refuse("the vertical field of view " + fmtNum(fovY) + " is outside the renderer's [0.01, 179] degrees");
  s_.camera.fovDeg = float(fovY);
  const double nearClip = p.number("near_clip", 1e-2, 1e-30, 1e30), farClip = p.number("far_clip", 1e4, 1e-30, 1e30);
  if (!(nearClip < farClip)) p.refuse("'near_clip' must be smaller than 'far_clip'");
  if (p.has("near_clip") || p.has("far_clip"))
    s_.warnings.push_back(located(o.loc, "near_clip/far_clip ignored: the renderer's camera does not clip"));
  if (p.number("principal_point_offset_x", 0, -1e30, 1e30) != 0 || p.number("principal_point_offset_y", 0, -1e30, 1e30) != 0)
    p.refuse("a principal point offset is not supported by the renderer's camera");
  // Camera space: +z forward, +y up, +x to the image's left (Mitsuba's perspective_projection).
  const Mat4 m = p.transform("to_world");
  const Vec x = mitsuba::applyVector(m, {1, 0, 0}), y = mitsuba::applyVector(m, {0, 1, 0}), z = mitsuba::applyVector(m, {0, 0, 1});
  auto len = [](const Vec& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
  auto dot = [](const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const double tol = 1e-4;
  if (std::abs(len(x) - 1) > tol || std::abs(len(y) - 1) > tol || std::abs(len(z) - 1) > tol || std::abs(dot(x, y)) > tol ||
      std::abs(dot(y, z)) > tol || std::abs(dot(x, z)) > tol)
    p.refuse("the camera's to_world must be a rotation and translation (scale factors are not allowed, as in Mitsuba)");
  if (mitsuba::det3(m) < 0) p.refuse("the camera's to_world mirrors the image (negative determinant): not supported by the renderer's camera");
  s_.camera.position = toV3(mitsuba::applyPoint(m, {0, 0, 0}));
  s_.camera.lookAt = s_.camera.position + toV3(z);
  s_.camera.up = toV3(y);
  p.number("shutter_open", 0, -1e30, 1e30), p.number("shutter_close", 0, -1e30, 1e30);  // no motion: no effect
  p.done();
}

void Builder::film(const Plugin& sensor, const Object& o, double& aspect) {
  const Plugin p(d_, o);
  if (o.type != "hdrfilm") p.refuse("only hdrfilm is supported (the renderer writes linear RGB EXR)");
  s_.width = int(p.integer("width", 768, 1, 1 << 15));
  s_.height = int(p.integer("height", 576, 1, 1 << 15));
  aspect = double(s_.width) / double(s_.height);
  if (p.integer("crop_offset_x", 0, 0, 0) != 0 || p.integer("crop_offset_y", 0, 0, 0) != 0 ||
      p.integer("crop_width", s_.width, s_.width, s_.width) != s_.width || p.integer("crop_height", s_.height, s_.height, s_.height) != s_.height)
    p.refuse("crop windows are not supported");
  // Output settings: the renderer always writes float RGB EXR (and an sRGB PNG preview if asked).
  p.string("file_format", "openexr"), p.string("pixel_format", "rgb"), p.string("component_format", "float16");
  p.boolean("sample_border", false), p.boolean("compensate", false);
  const std::vector<const Object*> filters = p.children("rfilter");
  const Loc& at = filters.empty() ? o.loc : filters[0]->loc;
  std::string type = "gaussian";
  if (!filters.empty()) {
    const Plugin f(d_, *filters[0]);
    type = filters[0]->type;
    if (type == "box") {
      if (f.number("radius", 0.5, 1e-6, 1e6) != 0.5) f.refuse("the renderer's box filter is one pixel wide (radius 0.5)");
    } else if (type == "tent") {
      // Mitsuba's tent is max(0, 1 - |x| / radius) per axis: the camera samples it exactly.
      const float r = float(f.number("radius", 1.0, 1e-3, 64));
      s_.camera.filter.kind = PixelFilter::Triangle;
      s_.camera.filter.rx = s_.camera.filter.ry = r;
      s_.camera.filter.name = "tent";
    } else if (type == "gaussian") {
      f.number("stddev", 0.5, 1e-6, 1e6);
    } else {
      f.refuse("unsupported reconstruction filter (box, tent, gaussian)");
    }
    f.done();
  }
  if (type == "gaussian")
    s_.warnings.push_back(located(at, "rfilter " + shown(type) +
                                          " approximated by the renderer's one-pixel box filter (the image is slightly sharper)"));
  (void)sensor;
  p.done();
}

void Builder::sampler(const Object& o) {
  const Plugin p(d_, o);
  // Every sampler draws unbiased estimates; only their noise differs: Mitsuba's stratified and
  // low-discrepancy samplers map onto the renderer's Owen-scrambled Sobol' path sampler.
  if (o.type == "independent") s_.fileSettings.pathSampler = PathSamplerKind::Independent;
  else if (o.type == "stratified" || o.type == "multijitter" || o.type == "orthogonal" || o.type == "ldsampler")
    s_.fileSettings.pathSampler = PathSamplerKind::SobolOwen;
  else p.refuse("unsupported sampler (independent, stratified, multijitter, orthogonal, ldsampler)");
  s_.fileSettings.spp = int(p.integer("sample_count", 4, 1, 1 << 24));
  note("sampler " + shown(o.type) + " with sample_count " + std::to_string(*s_.fileSettings.spp) + " -> --path-sampler " +
       std::string(toString(*s_.fileSettings.pathSampler)) + " --spp " + std::to_string(*s_.fileSettings.spp));
  p.integer("seed", 0, INT64_MIN, INT64_MAX);  // the renderer's streams come from --seed
  if (o.type != "independent" && o.type != "ldsampler") p.boolean("jitter", true);
  if (o.type == "orthogonal") p.integer("strength", 2, 1, 1 << 20);
  p.done();
}

void Builder::integrator(const Object& o) {
  const Plugin p(d_, o);
  if (integratorDone_) p.refuse("only one integrator per scene");
  integratorDone_ = true;
  if (o.type != "path") p.refuse("unsupported integrator (path)");
  // Mitsuba's max_depth counts path vertices after the camera: 1 = emitters seen directly, 2 =
  // direct lighting; the renderer's counts scattering events (1 = direct lighting). -1 = unbounded
  // (the renderer's limit, 1024, which Russian roulette makes unreachable in practice).
  const int64_t md = p.integer("max_depth", -1, -1, 1025);
  if (md == 0) p.refuse("max_depth 0 renders a black image");
  s_.fileSettings.maxDepth = md < 0 ? 1024 : int(md - 1);
  note("path max_depth " + std::to_string(md) + " -> --max-depth " + std::to_string(*s_.fileSettings.maxDepth));
  // Russian roulette is unbiased at any depth: the renderer's own (from the fourth bounce) is used.
  p.integer("rr_depth", 5, 1, INT64_MAX);
  if (p.boolean("hide_emitters", false)) p.refuse("hide_emitters is not supported");
  p.done();
}

// A light's to_world must keep angles (a rotation, translation and uniform scale), as a
// distorted cone or frame has no counterpart in the renderer's lights.
void checkConformal(const Plugin& p, const Mat4& m, const char* what) {
  Vec col[3];
  for (int j = 0; j < 3; ++j) col[j] = {m(0, j), m(1, j), m(2, j)};
  auto dotc = [&](int a, int b) { return col[a][0] * col[b][0] + col[a][1] * col[b][1] + col[a][2] * col[b][2]; };
  const double s2 = dotc(0, 0);
  for (int j = 0; j < 3; ++j)
    if (!(s2 > 0) || std::abs(dotc(j, j) - s2) > 1e-5 * s2 || std::abs(dotc(j, (j + 1) % 3)) > 1e-5 * s2)
      p.refuse(std::string("the ") + what + "'s to_world must be a rotation, translation and uniform scale");
}

Vec unitVector(const Vec& v) {
  const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / l, v[1] / l, v[2] / l};
}

void checkIntensity(const Plugin& p, V3 v, const char* name) {
  if (!(maxComp(v) <= kMaxEmitted) || !(minComp(v) >= 0)) p.refuse("'" + std::string(name) + "' must be in [0, 1e12]");
}

// Mitsuba 3 src/emitters/spot.cpp: at the origin of to_world, along its +z; intensity 1,
// cutoff_angle 20 degrees, beam_width 3/4 of it, the falloff linear in the angle between them.
void Builder::spotEmitter(const Plugin& p) {
  const Mat4 m = p.transform("to_world");
  checkConformal(p, m, "spot light");
  const V3 intensity = p.color("intensity", V3(1.f));
  checkIntensity(p, intensity, "intensity");
  const double cutoff = p.number("cutoff_angle", 20, 1e-6, 180);
  const double beam = p.number("beam_width", cutoff * 0.75, 0, 180);
  if (beam > cutoff) p.refuse("'beam_width' must not exceed 'cutoff_angle' (Mitsuba asserts cutoff_angle >= beam_width)");
  const V3 pos = toV3(mitsuba::applyPoint(m, {0, 0, 0})), axis = toV3(unitVector(mitsuba::applyVector(m, {0, 0, 1})));
  s_.spotLights.push_back(makeMitsubaSpotLight(pos, axis, intensity, float(cutoff), float(beam)));
}

// Mitsuba 3 src/emitters/directional.cpp: irradiance E (1) on a surface facing the light, light
// travelling along `direction` or to_world's +z (the renderer's distant light: radiance E).
void Builder::directionalEmitter(const Plugin& p) {
  if (p.has("direction") && p.has("to_world")) p.refuse("give either 'direction' or 'to_world'");
  const Mat4 m = p.transform("to_world");
  Vec d = p.has("direction") ? p.point("direction", {0, 0, 1}) : mitsuba::applyVector(m, {0, 0, 1});
  if (!(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0)) p.refuse("the light's direction is zero");
  d = unitVector(d);
  const V3 e = p.color("irradiance", V3(1.f));
  checkIntensity(p, e, "irradiance");
  s_.distantLights.push_back({toV3({-d[0], -d[1], -d[2]}), e});
}

// Mitsuba 3 src/emitters/envmap.cpp: a latitude-longitude image looked up as Mitsuba does
// (renderer/env.h's mitsuba-latlong: texels are grid points, bilinear), radiance times `scale`,
// rotated by to_world.
void Builder::envmapEmitter(const Plugin& p) {
  if (s_.hasEnv) p.refuse("only one environment emitter (constant or envmap) per scene");
  const std::string file = p.string("filename", "");
  if (file.empty()) p.refuse("needs a 'filename'");
  const double scale = p.number("scale", 1, 0, 1e12);
  const Mat4 m = p.transform("to_world");
  checkConformal(p, m, "environment");
  Frame toWorld;
  toWorld.t = toV3(unitVector(mitsuba::applyVector(m, {1, 0, 0})));
  toWorld.b = toV3(unitVector(mitsuba::applyVector(m, {0, 1, 0})));
  toWorld.n = toV3(unitVector(mitsuba::applyVector(m, {0, 0, 1})));
  if (mitsuba::det3(m) < 0) p.refuse("the environment's to_world mirrors (negative determinant): not supported");
  const fs::path fp = d_.resolve(file);
  if (std::error_code ec; !fs::is_regular_file(fp, ec)) p.refuse("environment image " + shown(fp.string()) + " is not a regular file");
  try {
    s_.envMap = std::make_shared<EnvironmentMap>(image::readLinearImage(fp.string(), kMaxEnvironmentPixels), EnvMapping::MitsubaLatLong, toWorld);
  } catch (const std::exception& e) {
    p.refuse("cannot use " + shown(file) + ": " + e.what());
  }
  s_.inputs.push_back(fp.string());
  s_.envRadiance = V3(float(scale));
  s_.hasEnv = true;
}

void Builder::emitter(const Object& o) {
  const Plugin p(d_, o);
  if (o.type == "point") {
    const Mat4 m = p.transform("to_world");
    if (p.has("position") && p.has("to_world")) p.refuse("give either 'position' or 'to_world'");
    PointLight l;
    l.position = toV3(p.has("position") ? p.point("position", {0, 0, 0}) : mitsuba::applyPoint(m, {0, 0, 0}));
    l.intensity = p.color("intensity", V3(1.f));
    checkIntensity(p, l.intensity, "intensity");
    s_.pointLights.push_back(l);
  } else if (o.type == "spot") {
    spotEmitter(p);
  } else if (o.type == "directional") {
    directionalEmitter(p);
  } else if (o.type == "envmap") {
    envmapEmitter(p);
  } else if (o.type == "constant") {
    if (s_.envMap) p.refuse("a constant emitter cannot be combined with an envmap");
    const V3 L = p.color("radiance", V3(1.f));
    checkIntensity(p, L, "radiance");
    s_.envRadiance = (s_.hasEnv ? s_.envRadiance : V3(0.f)) + L;  // several constant emitters add up
    s_.hasEnv = true;
  } else if (o.type == "area") {
    p.refuse("an area emitter belongs inside a <shape>");
  } else {
    p.refuse("unsupported emitter (the renderer has area, point, spot, directional, constant and envmap)");
  }
  p.done();
}

// Mitsuba's microfacet parameters: distribution (beckmann, Mitsuba's default, or ggx), alpha (0.1)
// or alpha_u/alpha_v, sample_visible (a sampling choice: same expected image).
struct Alpha {
  float u, v;
  bool beckmann;
};
Alpha microfacetAlpha(const Plugin& p) {
  const std::string dist = p.string("distribution", "beckmann");
  if (dist != "ggx" && dist != "beckmann") p.refuse("distribution " + shown(dist) + " (valid: beckmann, ggx)");
  const Property* ta = p.find("alpha");
  const bool textured = ta && ta->kind == Property::Kind::Object;
  const double a = textured ? 0.1 : p.number("alpha", 0.1, 0, 1);  // a texture: alphaParam
  const double au = p.number("alpha_u", a, 0, 1), av = p.number("alpha_v", a, 0, 1);
  p.boolean("sample_visible", true);
  return {float(au), float(av), dist == "beckmann"};
}

// Mitsuba 3's named conductors (include/mitsuba/render/ior.h, its spectral eta/k tables): the
// ones the renderer has data for, and the rest, refused by name.
bool namedConductor(const std::string& name, V3& eta, V3& k) {
  return (name == "Ag" || name == "Al" || name == "Au" || name == "Cu") && spectra::metalEtaK(name, eta, k);
}
bool mitsubaConductorName(const std::string& name) {
  static const char* const kNames[] = {"a-C", "Ag", "Al", "AlAs", "AlSb", "Au", "Be", "Cr", "CsI", "Cu", "Cu2O", "CuO", "d-C",
                                       "Hg", "HgTe", "Ir", "K", "Li", "MgO", "Mo", "Na_palik", "Nb", "Ni_palik", "Rh", "Se",
                                       "SiC", "SnTe", "Ta", "Te", "ThF4", "TiC", "TiN", "TiO2", "VC", "V_palik", "VN", "W"};
  for (const char* n : kNames)
    if (name == n) return true;
  return false;
}

// conductor / roughconductor: a complex index eta + i k per RGB channel (given, or a named metal)
// on the renderer's conductor lobes (pbrt-v4's ConductorBxDF for ggx; Mitsuba's Beckmann form for
// beckmann), alpha given directly (no remapping), specular_reflectance a tint; material "none"
// (the default: eta 0, k 1, Fresnel reflectance 1) is the mirror or glossy lobe coloured by
// specular_reflectance, or with beckmann the Beckmann conductor of eta 1e-4 and k 1 (reflectance
// within 2e-4 of 1).
void Builder::conductor(const Plugin& p, Material& m, bool rough) {
  const Alpha alpha = rough ? microfacetAlpha(p) : Alpha{0, 0, false};
  if (alpha.u != alpha.v)
    s_.warnings.push_back(located(p.loc(), describe(p.object()) + ": anisotropic roughness is oriented by the renderer's tangent "
                                           "frame of the shading normal (Mitsuba's for shapes without uv; with uv Mitsuba follows dp/du)"));
  const std::string name = p.string("material", "none");
  V3 eta, k;
  if (p.has("eta") || p.has("k")) {
    if (p.has("material")) p.refuse("give either 'material' or 'eta' and 'k'");
    if (!p.has("eta") || !p.has("k")) p.refuse("a conductor needs both 'eta' and 'k'");
    eta = p.color("eta", V3(0.f)), k = p.color("k", V3(1.f));
  } else if (name == "none" && !alpha.beckmann) {
    // The renderer's glossy lobe (F = 1) is isotropic; its conductor lobes take eta >= 1e-4.
    if (alpha.u != alpha.v) p.refuse("anisotropic roughness with material \"none\" is not supported (give eta and k)");
    if (!rough) {
      colourParam(m, p, "mirror", "specular_reflectance", V3(1.f));
    } else {
      colourParam(m, p, "glossy", "specular_reflectance", V3(1.f));
      m.set("roughness", alpha.u);
      alphaParam(m, p, "roughness");
    }
    return;
  } else if (name == "none") {
    eta = V3(1e-4f), k = V3(1.0f);
  } else if (!namedConductor(name, eta, k)) {
    p.refuse(mitsubaConductorName(name) ? "Mitsuba's conductor " + shown(name) + " has no data in the renderer (it has Ag, Al, Au, Cu)"
                                        : "unknown conductor material " + shown(name));
  }
  m.set("conductor.eta", eta), m.set("conductor.k", k);
  colourParam(m, p, "conductor.tint", "specular_reflectance", V3(1.f));
  m.set("conductor.remaproughness", 0.0f);
  if (alpha.beckmann) {
    m.set("conductor.beckmann.alpha_u", alpha.u), m.set("conductor.beckmann.alpha_v", alpha.v);
    alphaParam(m, p, "conductor.beckmann.alpha");
  } else {
    m.set("conductor.uroughness", alpha.u), m.set("conductor.vroughness", alpha.v);
    if (rough) alphaParam(m, p, "conductor.roughness");
  }
}

// dielectric, roughdielectric, thindielectric: int_ior / ext_ior (bk7 / air by default); the
// rough one on the renderer's rough dielectric (pbrt-v4's, with its height-correlated masking:
// Mitsuba's is the separable product, which differs slightly at grazing angles), alpha given
// directly; specular_reflectance and specular_transmittance tint reflection and transmission.
void Builder::dielectric(const Plugin& p, Material& m, const std::string& t) {
  const float ior = float(iorParam(p, "int_ior", "bk7") / iorParam(p, "ext_ior", "air"));
  if (t == "thindielectric") {
    const V3 r = p.color("specular_reflectance", V3(1.f)), tr = p.color("specular_transmittance", V3(1.f));
    m.set("thindielectric.ior", ior);
    m.set("thindielectric.reflectance", r), m.set("thindielectric.transmittance", tr);
    return;
  }
  m.set("ior", ior);
  colourParam(m, p, "reflection_tint", "specular_reflectance", V3(1.f));
  colourParam(m, p, "tint", "specular_transmittance", V3(1.f));
  if (t == "roughdielectric") {
    const Alpha alpha = microfacetAlpha(p);
    if (alpha.u != alpha.v) p.refuse("anisotropic roughness on a rough dielectric is not supported");
    if (alpha.beckmann) {
      m.set("dielectric.beckmann.alpha", alpha.u);
      alphaParam(m, p, "dielectric.beckmann.alpha");
    } else {
      m.set("dielectric.remaproughness", 0.0f), m.set("dielectric.roughness", alpha.u);
      alphaParam(m, p, "dielectric.roughness");
    }
  }
}

// roughplastic (Mitsuba 3 src/bsdfs/roughplastic.cpp): polypropylene over air, beckmann of alpha
// 0.1 by default; alpha is a number there (the interface tables are made from it), isotropic,
// and held to >= 1e-4 as Mitsuba's microfacet distribution does.
void Builder::roughPlastic(const Plugin& p, Material& m) {
  const double intIor = iorParam(p, "int_ior", "polypropylene"), extIor = iorParam(p, "ext_ior", "air");
  if (intIor == extIor) p.refuse("the interior and exterior indices of refraction must differ (as in Mitsuba)");
  if (const Property* a = p.find("alpha"); a && a->kind == Property::Kind::Object)
    p.refuse("'alpha' of a roughplastic is a number in Mitsuba 3 (a texture is not supported)");
  const Alpha alpha = microfacetAlpha(p);
  if (alpha.u != alpha.v) p.refuse("anisotropic roughness is not supported by Mitsuba's roughplastic");
  colourParam(m, p, "roughplastic.diffuse", "diffuse_reflectance", V3(0.5f));
  colourParam(m, p, "roughplastic.specular", "specular_reflectance", V3(1.f));
  m.set("roughplastic.ior", float(intIor / extIor));
  m.set("roughplastic.alpha", std::max(alpha.u, 1e-4f));
  m.set("roughplastic.ggx", alpha.beckmann ? 0.0f : 1.0f);
  m.set("roughplastic.nonlinear", p.boolean("nonlinear", false) ? 1.0f : 0.0f);
}

// The 2-D part of Mitsuba's to_uv (scale and translation; a rotation or shear is refused).
struct UvAffine {
  double a = 1, d = 1, tx = 0, ty = 0;  // u' = a u + tx, v' = d v + ty (Mitsuba's uv)
};
UvAffine uvAffine(const Plugin& p) {
  const Mat4 m = p.transform("to_uv");
  if (m(0, 1) != 0 || m(1, 0) != 0) p.refuse("a to_uv with rotation or shear is not supported (scale and translate only)");
  return {m(0, 0), m(1, 1), m(0, 3), m(1, 3)};
}

// A varying texture given as parameter `name` (<texture type="bitmap"> or "checkerboard", nested
// or referenced); null: the parameter is a constant (or absent). Mitsuba 3's src/textures/:
// bitmap (filename, filter_type bilinear | nearest, wrap_mode repeat | clamp, raw: no sRGB
// decoding of 8-bit files, to_uv) and checkerboard (color0 0.4, color1 0.2, to_uv; its colour
// is color0 where the fractional parts of u and v are both above 0.5 or both not, its float the
// other way round).
template <class T>
tex::TexturePtr<T> Builder::texture(const Plugin& owner, const std::string& name) {
  const Property* prop = owner.find(name);
  if (!prop || prop->kind != Property::Kind::Object) return nullptr;
  const Object& o = owner.deref(*prop);
  if (o.tag != "texture" || (o.type != "bitmap" && o.type != "checkerboard")) return nullptr;
  prop->used = true;
  const Plugin p(d_, o);
  const UvAffine a = uvAffine(p);
  if (o.type == "checkerboard") {
    // In the renderer's v (1 - Mitsuba's v): s = 2 u', t = 2 v' with v' = d (1 - v) + ty.
    const tex::UvMapping map{float(2 * a.a), float(-2 * a.d), float(2 * a.tx), float(2 * (a.d + a.ty))};
    auto value = [&](const char* n, float dflt) -> tex::TexturePtr<T> {
      if constexpr (std::is_same_v<T, V3>) return std::make_shared<tex::ConstantTexture<V3>>(p.color(n, V3(dflt)));
      else return std::make_shared<tex::ConstantTexture<float>>(float(p.number(n, dflt, -1e30, 1e30)));
    };
    const auto c0 = value("color0", 0.4f), c1 = value("color1", 0.2f);
    p.done();
    if constexpr (std::is_same_v<T, V3>) return std::make_shared<tex::CheckerboardTexture<T>>(map, c0, c1);
    else return std::make_shared<tex::CheckerboardTexture<T>>(map, c1, c0);
  }
  const std::string file = p.string("filename", "");
  if (file.empty()) p.refuse("needs a 'filename'");
  tex::ImageMapOptions opt;
  // Mitsuba looks up v' = d (1 - v) + ty from the top row; the renderer t from the bottom: t = 1 - v'.
  opt.mapping = {float(a.a), float(a.d), float(a.tx), float(1 - a.d - a.ty)};
  const std::string filter = p.string("filter_type", "bilinear"), wrap = p.string("wrap_mode", "repeat");
  if (filter != "bilinear" && filter != "nearest") p.refuse("filter_type " + shown(filter) + " (valid: bilinear, nearest)");
  if (wrap != "repeat" && wrap != "clamp") p.refuse("wrap_mode " + shown(wrap) + " is not supported (repeat, clamp)");
  opt.filter = filter == "nearest" ? tex::ImageFilter::Point : tex::ImageFilter::Bilinear;
  opt.wrap = wrap == "clamp" ? tex::WrapMode::Clamp : tex::WrapMode::Repeat;
  const bool raw = p.boolean("raw", false);
  const fs::path fp = d_.resolve(file);
  auto& img = images_[{fp.string(), raw}];
  if (!img) {
    try {
      img = tex::loadTexelImage(fp.string(), raw ? tex::ImageEncoding::Linear : tex::ImageEncoding::Srgb);
    } catch (const std::exception& e) {
      images_.erase({fp.string(), raw});
      p.refuse(e.what());
    }
    s_.inputs.push_back(fp.string());
  }
  if constexpr (std::is_same_v<T, float>) {
    // Mitsuba's float of an RGB bitmap is its luminance, the renderer's the channel mean: only
    // grey images, where the two agree, are accepted.
    for (int y = 0; y < img->height(); ++y)
      for (int x = 0; x < img->width(); ++x) {
        const V3 c = img->texel(x, y, tex::WrapMode::Clamp);
        if (c.x != c.y || c.y != c.z) p.refuse("a bitmap as a float parameter must be grey (r = g = b)");
      }
  }
  p.done();
  return std::make_shared<tex::ImageTexture<T>>(img, opt);
}

void Builder::colourParam(Material& m, const Plugin& p, const char* key, const std::string& name, V3 dflt) {
  if (const auto t = texture<V3>(p, name)) {
    if (!m.bind(key, t)) throw std::logic_error(std::string("no lobe parameter ") + key);
    return;
  }
  m.set(key, p.color(name, dflt));
}

// A texture as alpha (after microfacetAlpha set the constant): bound to the lobe's roughness.
void Builder::alphaParam(Material& m, const Plugin& p, const char* key) {
  if (const auto t = texture<float>(p, "alpha"))
    if (!m.bind(key, t)) throw std::logic_error(std::string("no lobe parameter ") + key);
}

Material Builder::bsdf(const Object& o, bool twoSided) {
  const Plugin p(d_, o);
  Material m;
  m.name = o.id;
  const std::string& t = o.type;
  if (t == "twosided") {
    const auto inner = p.children("bsdf");
    if (inner.empty() || inner.size() > 2) p.refuse("needs one nested bsdf (or two)");
    if (inner.size() == 2 && inner[0] != inner[1]) p.refuse("different front and back bsdfs are not supported");
    m = bsdf(*inner[0], true);
    m.name = o.id;
    p.done();
    return m;
  }
  bool oneSidedMatters = true;
  if (t == "diffuse") {
    colourParam(m, p, "diffuse", "reflectance", V3(0.5f));
  } else if (t == "dielectric" || t == "roughdielectric" || t == "thindielectric") {
    oneSidedMatters = false;
    dielectric(p, m, t);
  } else if (t == "conductor" || t == "roughconductor") {
    conductor(p, m, t == "roughconductor");
  } else if (t == "plastic") {
    // Mitsuba 3 src/bsdfs/plastic.cpp: polypropylene (1.49) over air by default.
    colourParam(m, p, "plastic.diffuse", "diffuse_reflectance", V3(0.5f));
    colourParam(m, p, "plastic.specular", "specular_reflectance", V3(1.f));
    m.set("plastic.ior", float(iorParam(p, "int_ior", "polypropylene") / iorParam(p, "ext_ior", "air")));
    m.set("plastic.nonlinear", p.boolean("nonlinear", false) ? 1.0f : 0.0f);
  } else if (t == "roughplastic") {
    roughPlastic(p, m);
  } else {
    p.refuse("unsupported bsdf (supported: diffuse, plastic, roughplastic, dielectric, thindielectric, roughdielectric, "
             "conductor, roughconductor, twosided)");
  }
  if (!twoSided && oneSidedMatters)
    s_.warnings.push_back(located(o.loc, describe(o) + " is one-sided in Mitsuba (black from behind); the renderer shades both sides (wrap it in twosided)"));
  m.finalize();
  checkMaterial(m, [&](std::string_view key, const std::string& msg) {
    p.refuse(key.empty() ? msg : "the renderer's " + std::string(key) + " parameter: " + msg);
  });
  p.done();
  return m;
}

uint32_t Builder::material(const Plugin& shape) {
  const auto bs = shape.children("bsdf");
  if (bs.size() > 1) mitsuba::failAt(bs[1]->loc, "a shape has one bsdf");
  uint32_t id;
  if (bs.empty()) {
    static const Object kDefault{"bsdf", "diffuse", "default", {}, {}};  // Mitsuba's default bsdf
    auto [it, inserted] = bsdfs_.emplace(&kDefault, uint32_t(s_.materials.size()));
    if (inserted) {
      Material m;
      m.name = "default";
      m.set("diffuse", V3(0.5f));
      m.finalize();
      s_.materials.push_back(m);
    }
    id = it->second;
  } else {
    auto it = bsdfs_.find(bs[0]);
    if (it == bsdfs_.end()) {
      it = bsdfs_.emplace(bs[0], uint32_t(s_.materials.size())).first;
      s_.materials.push_back(bsdf(*bs[0], false));
    }
    id = it->second;
  }
  const auto es = shape.children("emitter");
  if (es.empty()) return id;
  if (es.size() > 1) mitsuba::failAt(es[1]->loc, "a shape has one emitter");
  const Plugin e(d_, *es[0]);
  if (es[0]->type != "area") e.refuse("only an area emitter can be attached to a shape");
  const V3 L = e.color("radiance", V3(1.f));
  if (!(maxComp(L) <= kMaxEmitted) || !(minComp(L) >= 0)) e.refuse("'radiance' must be in [0, 1e12]");
  e.done();
  auto [it, inserted] = emissive_.emplace(std::make_pair(id, std::array<float, 3>{L.x, L.y, L.z}), uint32_t(s_.materials.size()));
  if (inserted) {
    Material m = s_.materials[id];
    m.emission = L;
    m.twoSidedEmission = false;  // Mitsuba's area emitter emits on the side its normal points to
    m.name += "+emitter";
    m.finalize();
    s_.materials.push_back(m);
  }
  return it->second;
}

// The analytic shapes of Mitsuba as triangles in object space (rectangle, cube).
// Mitsuba 3's cube (src/shapes/cube.cpp) maps every face onto [0, 1]^2, linearly in the face's
// two coordinates; its per-corner uv, written per face as a function of the corner q (outward
// normal: u, v): -y: ((z+1)/2, (x+1)/2); +y: ((1-x)/2, (1-z)/2); +x: ((y+1)/2, (1-z)/2);
// -x: ((y+1)/2, (z+1)/2); +z: ((y+1)/2, (x+1)/2); -z: ((1-y)/2, (x+1)/2). v turned over (Geometry).
// The corner q of the face whose outward normal is s e_axis.
tex::TexCoord cubeUv(V3 q, int axis, float s) {
  float u, v;
  if (axis == 1) u = s < 0 ? q.z : -q.x, v = s < 0 ? q.x : -q.z;
  else if (axis == 0) u = q.y, v = s > 0 ? -q.z : q.z;
  else u = s > 0 ? q.y : -q.y, v = q.x;
  return {0.5f * (u + 1), 1 - 0.5f * (v + 1)};
}

Geometry Builder::analytic(const Plugin& p, const std::string& type) {
  Geometry g;
  auto quad = [&](V3 a, V3 b, V3 c, V3 d) {
    const uint32_t k = uint32_t(g.positions.size());
    g.positions.insert(g.positions.end(), {a, b, c, d});
    g.indices.insert(g.indices.end(), {k, k + 1, k + 2, k, k + 2, k + 3});
  };
  if (type == "rectangle") {
    quad({-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0});  // normal +z
    // Mitsuba's rectangle.cpp: uv = ((x + 1) / 2, (y + 1) / 2); v turned over (see Geometry).
    for (uint32_t k : g.indices) g.uvs.push_back({0.5f * (g.positions[k].x + 1), 0.5f * (1 - g.positions[k].y)});
  } else if (type == "cube") {
    for (int a = 0; a < 3; ++a)
      for (float s : {1.0f, -1.0f}) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        auto c = [&](float uu, float vv) {
          V3 q(0.f);
          (&q.x)[a] = s, (&q.x)[u] = uu, (&q.x)[v] = vv;
          return q;
        };
        if (s > 0) quad(c(-1, -1), c(1, -1), c(1, 1), c(-1, 1));  // e_u x e_v = e_a: outward
        else quad(c(-1, -1), c(-1, 1), c(1, 1), c(1, -1));
        for (size_t i = g.indices.size() - 6; i < g.indices.size(); ++i) g.uvs.push_back(cubeUv(g.positions[g.indices[i]], a, s));
      }
  }
  (void)p;
  return g;
}

void Builder::addMesh(const Plugin& p, Geometry g, const Mat4& m, bool reverse, uint32_t mat) {
  if (g.uvs.empty() && s_.materials[mat].hasTextures())  // Mitsuba's mesh.cpp without uv: (b1, b2)
    for (size_t i = 0; i + 2 < g.indices.size(); i += 3) g.uvs.insert(g.uvs.end(), {{0, 1}, {1, 1}, {0, 0}});
  Mesh mesh;
  mesh.name = p.object().id;
  for (const V3& q : g.positions) mesh.positions.push_back(toV3(mitsuba::applyPoint(m, {q.x, q.y, q.z})));
  if (!g.normals.empty()) {
    // Normals transform by the inverse transpose: the cofactor matrix (its scale is normalised away).
    auto c = [&](int i, int j) { return m((i + 1) % 3, (j + 1) % 3) * m((i + 2) % 3, (j + 2) % 3) - m((i + 1) % 3, (j + 2) % 3) * m((i + 2) % 3, (j + 1) % 3); };
    for (const V3& n : g.normals) {
      V3 t{float(c(0, 0) * n.x + c(0, 1) * n.y + c(0, 2) * n.z), float(c(1, 0) * n.x + c(1, 1) * n.y + c(1, 2) * n.z),
           float(c(2, 0) * n.x + c(2, 1) * n.y + c(2, 2) * n.z)};
      if (mitsuba::det3(m) < 0) t = -t;
      if (reverse) t = -t;
      mesh.normals.push_back(length(t) > 0 ? normalize(t) : V3(0.f));
    }
  }
  for (size_t i = 0; i + 2 < g.indices.size(); i += 3) {
    const uint32_t a = g.indices[i], b = g.indices[i + 1], c = g.indices[i + 2];
    for (uint32_t k : {a, reverse ? c : b, reverse ? b : c})
      if (k >= mesh.positions.size()) p.refuse("a face refers to a vertex the mesh does not have");
    mesh.indices.insert(mesh.indices.end(), {a, reverse ? c : b, reverse ? b : c});
    mesh.materials.push_back(mat);
    if (g.uvs.size() == g.indices.size())  // the corners keep their uv
      mesh.uvs.insert(mesh.uvs.end(), {g.uvs[i], g.uvs[reverse ? i + 2 : i + 1], g.uvs[reverse ? i + 1 : i + 2]});
  }
  if (mesh.indices.empty()) p.refuse("the mesh has no faces");
  (group_ ? group_->meshes : s_.meshes).push_back(std::move(mesh));
}

// Mitsuba's vertex normals of a mesh without any (src/render/mesh.cpp, recompute_vertex_normals):
// the face normals summed at each vertex, weighted by the face's angle there.
void smoothNormals(Geometry& g) {
  g.normals.assign(g.positions.size(), V3(0.f));
  for (size_t i = 0; i + 2 < g.indices.size(); i += 3) {
    const uint32_t v[3] = {g.indices[i], g.indices[i + 1], g.indices[i + 2]};
    const V3 n = cross(g.positions[v[1]] - g.positions[v[0]], g.positions[v[2]] - g.positions[v[0]]);
    if (!(length(n) > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      const V3 e1 = g.positions[v[(k + 1) % 3]] - g.positions[v[k]], e2 = g.positions[v[(k + 2) % 3]] - g.positions[v[k]];
      const float l1 = length(e1), l2 = length(e2);
      if (!(l1 > 0 && l2 > 0)) continue;
      const float angle = std::acos(std::clamp(dot(e1, e2) / (l1 * l2), -1.0f, 1.0f));
      g.normals[v[k]] = g.normals[v[k]] + angle * normalize(n);
    }
  }
  for (V3& n : g.normals) n = length(n) > 0 ? normalize(n) : V3(0.f);
}

// Mitsuba 3's shapegroup (src/shapes/shapegroup.cpp): its shapes, each in its own to_world, built
// once as a prototype; not drawn itself. Emitters and nested groups or instances are refused
// (Mitsuba refuses the latter too).
uint32_t Builder::shapegroup(const Object& o) {
  if (const auto it = groups_.find(&o); it != groups_.end()) return it->second;
  const Plugin p(d_, o);
  Prototype pr;
  pr.name = o.id;
  s_.prototypes.push_back(std::move(pr));
  const uint32_t id = uint32_t(s_.prototypes.size() - 1);
  groups_[&o] = id;
  for (const Object* c : p.children("shape")) {
    if (c->type == "shapegroup" || c->type == "instance")
      mitsuba::failAt(c->loc, describe(*c) + " inside " + describe(o) + ": shapegroups cannot be nested");
    if (c->type == "sphere")
      mitsuba::failAt(c->loc, describe(*c) + " inside " + describe(o) + ": spheres inside shapegroups are not supported");
    group_ = &s_.prototypes[id];
    shape(*c);
    group_ = nullptr;
  }
  p.done();
  return id;
}

// Mitsuba 3's instance (src/shapes/instance.cpp): a shapegroup placed by to_world.
void Builder::instance(const Object& o) {
  const Plugin p(d_, o);
  const auto groups = p.children("shape");
  if (groups.size() != 1 || groups[0]->type != "shapegroup") p.refuse("an instance references exactly one shapegroup");
  Instance in;
  in.prototype = shapegroup(*groups[0]);
  const Mat4 m = p.transform("to_world");
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) in.xfm[r][c] = float(m(r, c));
  p.done();
  s_.instances.push_back(in);
}

void Builder::shape(const Object& o) {
  const std::string& t = o.type;
  if (t == "shapegroup") {
    if (group_) mitsuba::failAt(o.loc, describe(o) + ": shapegroups cannot be nested");
    shapegroup(o);
    return;
  }
  if (t == "instance") {
    if (group_) mitsuba::failAt(o.loc, describe(o) + " inside a shapegroup is not supported (no nested instancing)");
    return instance(o);
  }
  const Plugin p(d_, o);
  const uint32_t mat = material(p);
  if (group_ && s_.materials[mat].emissive())
    p.refuse("an area emitter inside shapegroup '" + group_->name +
             "': emitters inside instanced shapes are not supported (give the emitter its own shape)");
  const Mat4 m = p.transform("to_world");
  const bool flip = p.boolean("flip_normals", false);
  if (t == "sphere") {
    const Vec c = mitsuba::applyPoint(m, p.point("center", {0, 0, 0}));
    const double r = p.number("radius", 1, 1e-30, 1e30);
    Vec col[3];
    for (int j = 0; j < 3; ++j) col[j] = {m(0, j), m(1, j), m(2, j)};
    auto len = [](const Vec& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
    const double s = len(col[0]);
    for (int j = 0; j < 3; ++j)
      if (std::abs(len(col[j]) - s) > 1e-5 * s || std::abs(col[j][0] * col[(j + 1) % 3][0] + col[j][1] * col[(j + 1) % 3][1] + col[j][2] * col[(j + 1) % 3][2]) > 1e-5 * s * s)
        p.refuse("a sphere's to_world must scale uniformly (no shear or non-uniform scale)");
    if (flip && (s_.materials[mat].lobes & kSpecularT) != 0) p.refuse("flip_normals on a dielectric sphere is not supported");
    Sphere sp;
    sp.center = toV3(c), sp.radius = float(r * s), sp.material = mat;
    auto axis = [&](int j) { return normalize(V3(float(col[j][0]), float(col[j][1]), float(col[j][2]))); };
    sp.axisX = axis(0), sp.axisY = axis(1), sp.axisZ = axis(2);  // the uv's object frame (Mitsuba's sphere.cpp)
    s_.spheres.push_back(sp);
  } else if (t == "disk") {
    // Mitsuba 3's disk (src/shapes/disk.cpp): the unit disk at z = 0 under to_world, exact; its
    // normal the transformed +z (inverse transpose), reversed by flip_normals only; its uv
    // (r, phi / 2 pi) (Disk::Uv::Mitsuba).
    if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1) p.refuse("a disk's to_world must be affine");
    double a[12];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) a[4 * i + j] = m(i, j);
    try {
      Disk dk = makeDisk(a, 1, 0, 0, 2 * kPi, flip, mat);
      dk.uv = Disk::Uv::Mitsuba;
      s_.disks.push_back(dk);
    } catch (const std::invalid_argument& e) {
      p.refuse(std::string("disk: ") + e.what());
    }
  } else if (t == "rectangle" || t == "cube") {
    // The analytic shapes' normals are the transformed normal (inverse transpose), which a
    // mirroring transform does not flip while the triangles' winding does: reverse it then.
    const bool mirror = mitsuba::det3(m) < 0;
    addMesh(p, analytic(p, t), m, flip != (mirror && t != "cube"), mat);
  } else if (t == "obj" || t == "ply") {
    const std::string file = p.string("filename", "");
    if (file.empty()) p.refuse("needs a 'filename'");
    const fs::path fp = d_.resolve(file);
    const bool faceNormals = p.boolean("face_normals", false);
    Geometry g;
    if (std::error_code ec; !fs::is_regular_file(fp, ec)) p.refuse("mesh file " + shown(fp.string()) + " is not a regular file");
    if (t == "ply") {
      ply::PlyMesh pm;
      try {
        pm = ply::readPly(fp.string());
      } catch (const std::exception& e) {
        p.refuse(e.what());
      }
      g.positions = std::move(pm.positions), g.normals = std::move(pm.normals), g.indices = std::move(pm.indices);
      if (!pm.uv.empty())
        for (uint32_t k : g.indices) g.uvs.push_back({pm.uv[2 * size_t(k)], pm.uv[2 * size_t(k) + 1]});
      s_.inputs.push_back(fp.string());
    } else {
      ObjOptions opt;
      opt.overrideAll = int(mat);  // Mitsuba ignores the OBJ's materials: the shape's bsdf is used
      opt.failRead = [&](const std::string& msg) { p.refuse("cannot read " + shown(file) + ": " + msg); };
      loadObj(s_, fp.string(), opt, hash_);
      Mesh& lm = s_.meshes.back();
      g.positions = std::move(lm.positions), g.normals = std::move(lm.normals), g.indices = std::move(lm.indices);
      g.uvs = std::move(lm.uvs);
      s_.meshes.pop_back();
    }
    if (faceNormals) g.normals.clear();
    else if (g.normals.empty()) smoothNormals(g);
    addMesh(p, std::move(g), m, flip, mat);
  } else {
    p.refuse("unsupported shape (obj, ply, rectangle, cube, sphere, disk, shapegroup, instance)");
  }
  p.done();
}

}  // namespace

std::shared_ptr<Scene> readMitsubaScene(const std::string& path, const mitsuba::Parameters& params) {
  const Document doc = mitsuba::readDocument(path, params);
  auto scene = std::make_shared<Scene>();
  scene->path = path;
  scene->inputs = doc.files;  // the scene file, its includes and spectrum files (meshes: added as read)
  Builder b(doc, *scene);
  b.run();
  scene->hash = hashHex(doc.hash);
  return scene;
}

// The reader of readers.def (no parameters: the file's <default>s).
std::shared_ptr<Scene> readMitsubaXml(const std::string& path) { return readMitsubaScene(path, {}); }

}  // namespace sph::render::readers
