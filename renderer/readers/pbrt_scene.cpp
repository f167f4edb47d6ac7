// The pbrt-v4 scene builder. Semantics follow pbrt-v4's sources (src/pbrt/scene.cpp for the
// graphics state and named objects, util/transform.cpp for the transforms, shapes.cpp,
// materials.cpp, lights.cpp, cameras.cpp, film.cpp and filters.cpp for the parameters and their
// defaults); the renderer is RGB, so pbrt-v4's spectral products become RGB products.
#include "renderer/readers/pbrt_scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "image/image.h"
#include "renderer/env.h"
#include "renderer/readers/loop_subdiv.h"
#include "renderer/readers/mat4.h"
#include "renderer/readers/obj.h"
#include "renderer/readers/pbrt_parser.h"
#include "renderer/readers/ply.h"
#include "renderer/spectra.h"
#include "renderer/textures/checkerboard.h"
#include "renderer/textures/constant.h"
#include "renderer/textures/imagemap.h"
#include "renderer/textures/mix.h"
#include "renderer/textures/scale.h"

namespace sph::render::pbrt {

namespace fs = std::filesystem;

namespace {

// ---- 4x4 transforms (row-major, column vectors: p' = M p) ----
using M4 = readers::Mat4;

// Gauss-Jordan elimination with partial pivoting; false if singular.
bool inverse(const M4& a, M4& out) {
  double w[4][8];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 8; ++j) w[i][j] = j < 4 ? a(i, j) : (j - 4 == i ? 1.0 : 0.0);
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(w[r][c]) > std::fabs(w[p][c])) p = r;
    if (!(std::fabs(w[p][c]) > 0)) return false;
    if (p != c)
      for (int j = 0; j < 8; ++j) std::swap(w[p][j], w[c][j]);
    const double d = w[c][c];
    for (int j = 0; j < 8; ++j) w[c][j] /= d;
    for (int r = 0; r < 4; ++r) {
      if (r == c) continue;
      const double f = w[r][c];
      for (int j = 0; j < 8; ++j) w[r][j] -= f * w[c][j];
    }
  }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out(i, j) = w[i][j + 4];
  return true;
}

struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 applyPoint(const M4& m, D3 p) {
  const double x = m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2) * p.z + m(0, 3);
  const double y = m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2) * p.z + m(1, 3);
  const double z = m(2, 0) * p.x + m(2, 1) * p.y + m(2, 2) * p.z + m(2, 3);
  const double w = m(3, 0) * p.x + m(3, 1) * p.y + m(3, 2) * p.z + m(3, 3);
  return w == 1 ? D3{x, y, z} : D3{x / w, y / w, z / w};
}
D3 applyVector(const M4& m, D3 v) {
  return {m(0, 0) * v.x + m(0, 1) * v.y + m(0, 2) * v.z, m(1, 0) * v.x + m(1, 1) * v.y + m(1, 2) * v.z,
          m(2, 0) * v.x + m(2, 1) * v.y + m(2, 2) * v.z};
}
V3 toV3(D3 p) { return {float(p.x), float(p.y), float(p.z)}; }
double det3(const M4& m) {
  return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
         m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
}

M4 translate(double x, double y, double z) {
  M4 t;
  t(0, 3) = x, t(1, 3) = y, t(2, 3) = z;
  return t;
}
M4 scale(double x, double y, double z) {
  M4 t;
  t(0, 0) = x, t(1, 1) = y, t(2, 2) = z;
  return t;
}
// Rotation by deg degrees about the axis (right-hand rule), as pbrt-v4's Rotate.
M4 rotate(double deg, D3 a) {
  const double len = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
  a = {a.x / len, a.y / len, a.z / len};
  const double th = deg * M_PI / 180, s = std::sin(th), c = std::cos(th);
  M4 r;
  r(0, 0) = a.x * a.x + (1 - a.x * a.x) * c;
  r(0, 1) = a.x * a.y * (1 - c) - a.z * s;
  r(0, 2) = a.x * a.z * (1 - c) + a.y * s;
  r(1, 0) = a.x * a.y * (1 - c) + a.z * s;
  r(1, 1) = a.y * a.y + (1 - a.y * a.y) * c;
  r(1, 2) = a.y * a.z * (1 - c) - a.x * s;
  r(2, 0) = a.x * a.z * (1 - c) - a.y * s;
  r(2, 1) = a.y * a.z * (1 - c) + a.x * s;
  r(2, 2) = a.z * a.z + (1 - a.z * a.z) * c;
  return r;
}

D3 sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 crossD(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double lenD(D3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }
D3 normD(D3 a) {
  const double l = lenD(a);
  return {a.x / l, a.y / l, a.z / l};
}

// ---- the builder ----

struct AreaLight {
  V3 L{1.f};         // already scaled (scale, photometric normalisation)
  float power = -1;  // pbrt-v4 "power": the emitted power each shape is scaled to
  bool twoSided = false;
};

struct GraphicsState {
  M4 ctm;
  bool reverse = false;
  int material = 0;  // into Builder::pmats_
  int area = -1;     // into Builder::areas_
  std::map<std::string, ParamList> attributes;  // "shape", "light", "material": Attribute defaults
};

class Builder {
 public:
  Builder(Scene& s, std::string baseDir) : s_(s), baseDir_(std::move(baseDir)) {
    Material def;
    def.name = "pbrt default diffuse";
    def.set("diffuse", V3(0.5f));  // pbrt-v4's default material: diffuse, reflectance 0.5
    pmats_.push_back(def);
    pmatDielectric_.push_back(false);
  }
  void directive(Directive& d);
  void finish();

 private:
  Scene& s_;
  std::string baseDir_;
  bool world_ = false;
  GraphicsState gs_;
  std::vector<GraphicsState> stack_;
  std::vector<std::pair<M4, Loc>> transformStack_;
  std::map<std::string, M4> namedCoordSys_;
  std::vector<Material> pmats_;  // the scene's materials before area lights (Material::set keys)
  std::vector<bool> pmatDielectric_;
  std::map<std::string, int> namedMaterials_;
  std::map<std::string, double> floatTextures_;  // constant textures: their value
  std::map<std::string, V3> spectrumTextures_;
  // Every other texture (imagemap, checkerboard, scale, mix): bound to the lobe parameter.
  std::map<std::string, tex::TexturePtr<float>> floatTex_;
  std::map<std::string, tex::TexturePtr<V3>> spectrumTex_;
  std::map<std::pair<std::string, int>, std::shared_ptr<const tex::TexelImage>> images_;  // (file, encoding)
  std::vector<AreaLight> areas_;
  std::map<std::pair<int, int>, uint32_t> sceneMaterial_;  // (material, area light) -> Scene::materials
  // Camera and options.
  bool haveCamera_ = false;
  M4 cameraFromWorld_;
  double fov_ = 90, imagingRatio_ = 1, shutter_ = 1;
  int xres_ = 1280, yres_ = 720;
  double frameAspect_ = 0;
  std::string filterName_ = "gaussian";
  ParamList filterParams_;
  Loc cameraLoc_{std::make_shared<const std::string>("(default Camera)"), 0};
  Loc filterLoc_{std::make_shared<const std::string>("(default PixelFilter)"), 0};
  std::vector<std::string> summary_;
  // Object instancing: the prototype being defined (-1 outside ObjectBegin/ObjectEnd) and the
  // objects by name (indices into Scene::prototypes).
  int object_ = -1;
  size_t objectDepth_ = 0;  // stack_ size inside the object's block
  Loc objectLoc_;
  std::map<std::string, uint32_t> objects_;

  void warn(const Loc& l, const std::string& msg) { s_.warnings.push_back(l.str() + ": " + msg); }
  [[noreturn]] static void refuse(const Loc& l, const std::string& msg) { throw ParseError(l, msg); }
  void needWorld(const Directive& d, bool inWorld) {
    if (world_ != inWorld)
      refuse(d.loc, d.name + (inWorld ? " is allowed only after WorldBegin" : " is allowed only before WorldBegin"));
  }
  std::string resolve(const std::string& f) const {
    const fs::path p(f);
    return p.is_relative() && !baseDir_.empty() ? (fs::path(baseDir_) / p).string() : f;
  }
  // A file the scene reads besides its text (meshes, spectra, images): Scene::inputs, so that no
  // output of the run may be written over it.
  std::string input(const std::string& f) const {
    std::string r = resolve(f);
    if (std::find(s_.inputs.begin(), s_.inputs.end(), r) == s_.inputs.end()) s_.inputs.push_back(r);
    return r;
  }
  void withAttributes(Directive& d, const char* target) {
    const auto it = gs_.attributes.find(target);
    if (it == gs_.attributes.end()) return;
    for (const Param& p : it->second.params)
      if (!d.params.find(p.name)) d.params.params.push_back(p);
  }

  void transformDirective(const Directive& d);
  void lookAt(const Directive& d);
  void attributeDirective(Directive& d);
  void materialDirective(Directive& d, const std::string& type, const std::string& name);
  void textureDirective(Directive& d);
  template <class T>
  tex::TexturePtr<T> makeTexture(const Directive& d, const std::string& cls);
  template <class T>
  tex::TexturePtr<T> textureParam(const ParamList& pl, const std::string& name, T def) const;
  template <class T>
  tex::TexturePtr<T> boundTexture(const ParamList& pl, const std::string& name) const;
  template <class T>
  tex::TexturePtr<T> imageMap(const Directive& d);
  void colourParam(Material& m, const char* key, const ParamList& pl, const std::string& name, V3 def) const;
  void areaLightDirective(Directive& d);
  void lightDirective(Directive& d);
  void spotOrDistant(Directive& d, bool spot);
  void shapeDirective(Directive& d);
  void cameraDirective(Directive& d);
  void filmDirective(Directive& d);
  void samplerDirective(Directive& d);
  void integratorDirective(Directive& d);
  void optionDirective(Directive& d);
  void objectDirective(const Directive& d);

  V3 reflectance(const ParamList& pl, const std::string& name, V3 def) const;
  void conductorIndex(const ParamList& pl, const std::string& prefix, V3& eta, V3& k) const;
  V3 emission(const ParamList& pl, const std::string& name, double& photometric) const;
  std::vector<std::pair<double, double>> spectrumSamples(const Param& p) const;
  float floatOrTexture(const ParamList& pl, const std::string& name, float def) const;
  V3 metalParam(const ParamList& pl, const std::string& name, const char* def) const;
  struct Roughness {
    float u = 0, v = 0;
    tex::TexturePtr<float> tu, tv;  // a texture bound to u or v (its value then unused)
    bool textured() const { return tu || tv; }
  };
  Roughness roughness(const ParamList& pl, const std::string& prefix, const Loc& at) const;
  static void setRoughness(Material& m, const Roughness& r, const std::string& keyPrefix);
  float etaParam(const ParamList& pl, const std::string& name, float def) const;
  void layered(Directive& d, Material& m, bool conductorBase);
  uint32_t sceneMaterialFor(const Loc& l, float area);
  void addTriangles(const Directive& d, std::vector<V3> P, std::vector<V3> N, std::vector<uint32_t> idx, bool haveN,
                    std::vector<tex::TexCoord> uvs = {});
  void sphere(const Directive& d);
  void disk(const Directive& d);
  void loopSubdiv(Directive& d);
  void meshShape(Directive& d);
  void plyShape(Directive& d);
  void bilinearShape(Directive& d);
  void checkAlpha(const Directive& d);
  void imageInfinite(Directive& d);
};

// ---- spectra of parameters ----

std::vector<std::pair<double, double>> Builder::spectrumSamples(const Param& p) const {
  std::vector<std::pair<double, double>> pts;
  if (!p.strs.empty()) {
    if (p.strs.size() != 1) refuse(p.loc, "parameter " + p.decl() + ": expected one spectrum name or file");
    const std::string& n = p.strs[0];
    if (n.rfind("metal-", 0) == 0 || n.rfind("glass-", 0) == 0 || n.rfind("stdillum-", 0) == 0 || n.rfind("canon_", 0) == 0)
      refuse(p.loc, "parameter " + p.decl() + ": named spectrum '" + n + "' is not supported here");
    std::ifstream in(input(n));
    if (!in) refuse(p.loc, "parameter " + p.decl() + ": cannot open spectrum file '" + n + "'");
    std::string line, all;
    for (int k = 0; std::getline(in, line) && k < 100000; ++k) all += line.substr(0, line.find('#')) + "\n";
    std::istringstream ss(all);
    double l, v;
    while (ss >> l >> v) pts.emplace_back(l, v);
    if (!ss.eof() || pts.empty()) refuse(p.loc, "parameter " + p.decl() + ": '" + n + "' is not a file of wavelength value pairs");
  } else {
    if (p.nums.size() < 2 || p.nums.size() % 2 != 0)
      refuse(p.loc, "parameter " + p.decl() + ": expected wavelength value pairs");
    for (size_t i = 0; i + 1 < p.nums.size(); i += 2) pts.emplace_back(p.nums[i], p.nums[i + 1]);
  }
  for (size_t i = 1; i < pts.size(); ++i)
    if (!(pts[i].first > pts[i - 1].first)) refuse(p.loc, "parameter " + p.decl() + ": wavelengths must increase");
  return pts;
}

V3 Builder::reflectance(const ParamList& pl, const std::string& name, V3 def) const {
  const Param* p = pl.find(name);
  if (!p) return def;
  p->used = true;
  V3 c;
  if (p->type == "rgb" || p->type == "color") {
    if (p->nums.size() != 3) refuse(p->loc, "parameter " + p->decl() + ": expected 3 values");
    c = {float(p->nums[0]), float(p->nums[1]), float(p->nums[2])};
  } else if (p->type == "texture") {
    const auto it = spectrumTextures_.find(p->strs.at(0));
    if (it == spectrumTextures_.end() && spectrumTex_.count(p->strs[0]))
      refuse(p->loc, "parameter " + p->decl() + ": texture '" + p->strs[0] + "' varies over the surface; this parameter takes a constant");
    if (it == spectrumTextures_.end()) refuse(p->loc, "parameter " + p->decl() + ": no spectrum texture '" + p->strs[0] + "'");
    c = it->second;
  } else if (p->type == "spectrum") {
    const auto pts = spectrumSamples(*p);
    for (const auto& [l, v] : pts)
      if (v != pts[0].second)
        refuse(p->loc, "parameter " + p->decl() + ": a varying reflectance spectrum is not supported (give rgb)");
    c = V3(float(pts[0].second));
  } else {
    refuse(p->loc, "parameter " + p->decl() + ": expected rgb, spectrum or texture");
  }
  for (int k = 0; k < 3; ++k)
    if (!(c[k] >= 0 && c[k] <= 1)) refuse(p->loc, "parameter " + p->decl() + ": a reflectance must be in [0, 1]");
  return c;
}

// An emission spectrum as linear sRGB; photometric: what pbrt-v4 divides the light's scale by
// (1 for RGB, whose illuminant D65 is normalised to unit luminance; the luminance of any other
// spectrum, so that only its colour remains).
V3 Builder::emission(const ParamList& pl, const std::string& name, double& photometric) const {
  photometric = 1;
  const Param* p = pl.find(name);
  if (!p) return V3(1.0f);  // the colour space's illuminant: white
  p->used = true;
  V3 c;
  if (p->type == "rgb" || p->type == "color") {
    if (p->nums.size() != 3) refuse(p->loc, "parameter " + p->decl() + ": expected 3 values");
    c = {float(p->nums[0]), float(p->nums[1]), float(p->nums[2])};
    if (!(c.x >= 0 && c.y >= 0 && c.z >= 0)) refuse(p->loc, "parameter " + p->decl() + ": negative emission");
    return c;
  }
  try {
    if (p->type == "blackbody") {
      if (p->nums.size() != 1) refuse(p->loc, "parameter " + p->decl() + ": expected one temperature");
      return spectra::blackbodyRgb(p->nums[0]);
    }
    if (p->type == "spectrum") {
      if (p->strs.size() == 1 && p->strs[0] == "stdillum-D65") return V3(1.0f);
      return spectra::emissionRgb({spectrumSamples(*p)});
    }
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    refuse(p->loc, "parameter " + p->decl() + ": " + e.what());
  }
  refuse(p->loc, "parameter " + p->decl() + ": expected rgb, blackbody or spectrum");
}

float Builder::floatOrTexture(const ParamList& pl, const std::string& name, float def) const {
  const Param* p = pl.find(name);
  if (!p) return def;
  if (p->type == "texture") {
    p->used = true;
    const auto it = floatTextures_.find(p->strs.at(0));
    if (it == floatTextures_.end() && floatTex_.count(p->strs[0]))
      refuse(p->loc, "parameter " + p->decl() + ": texture '" + p->strs[0] + "' varies over the surface; this parameter takes a constant");
    if (it == floatTextures_.end()) refuse(p->loc, "parameter " + p->decl() + ": no float texture '" + p->strs[0] + "'");
    return float(it->second);
  }
  return float(pl.getFloat(name, def));
}


// pbrt-v4's named metal spectra "metal-<M>-eta" / "metal-<M>-k" (renderer/spectra.h has them).
bool metalRgb(const std::string& name, V3& out) {
  const bool isEta = name.ends_with("-eta"), isK = name.ends_with("-k");
  if (!name.starts_with("metal-") || !(isEta || isK)) return false;
  V3 eta, k;
  if (!spectra::metalEtaK(name.substr(6, name.size() - 6 - (isEta ? 4 : 2)), eta, k)) return false;
  out = isEta ? eta : k;
  return true;
}

// A conductor's eta or k: a named metal, a constant, an rgb triple, or a sampled spectrum or .spd
// file reduced like the named metals (its values at 630, 532 and 465 nm).
V3 Builder::metalParam(const ParamList& pl, const std::string& name, const char* def) const {
  const Param* p = pl.find(name);
  V3 c;
  if (!p) {
    metalRgb(def, c);
    return c;
  }
  p->used = true;
  if (p->type == "float" && p->nums.size() == 1) {
    c = V3(float(p->nums[0]));
  } else if ((p->type == "rgb" || p->type == "color") && p->nums.size() == 3) {
    c = {float(p->nums[0]), float(p->nums[1]), float(p->nums[2])};
  } else if (p->type == "spectrum" && p->strs.size() == 1 && p->strs[0].rfind("metal-", 0) == 0) {
    if (!metalRgb(p->strs[0], c)) refuse(p->loc, "parameter " + p->decl() + ": unknown metal '" + p->strs[0] + "' (Ag, Al, Au, Cu)");
  } else if (p->type == "spectrum") {
    const spectra::Sampled sp{spectrumSamples(*p)};
    c = {float(sp.at(630)), float(sp.at(532)), float(sp.at(465))};
  } else {
    refuse(p->loc, "parameter " + p->decl() + ": expected float, rgb or spectrum");
  }
  for (int k = 0; k < 3; ++k)
    if (!(c[k] >= 0) || !std::isfinite(c[k])) refuse(p->loc, "parameter " + p->decl() + ": must be finite and non-negative");
  return c;
}

// A conductor's complex index: `<prefix>eta` and `<prefix>k` (copper's by default), or pbrt-v4's
// `reflectance` r instead (materials.h ConductorMaterial / CoatedConductorMaterial): the
// conductor of eta = 1 whose normal-incidence reflectance is r, k = 2 sqrt(r) / sqrt(1 - r), r
// clamped to [0, 0.9999].
void Builder::conductorIndex(const ParamList& pl, const std::string& prefix, V3& eta, V3& k) const {
  const Param* r = pl.find("reflectance");
  if (r && (pl.find(prefix + "eta") || pl.find(prefix + "k")))
    refuse(r->loc, "parameter " + r->decl() + ": give either reflectance or " + prefix + "eta and " + prefix + "k");
  if (!r) {
    eta = metalParam(pl, prefix + "eta", "metal-Cu-eta"), k = metalParam(pl, prefix + "k", "metal-Cu-k");
    return;
  }
  const V3 refl = reflectance(pl, "reflectance", V3(0.f));
  eta = V3(1.0f);
  for (int c = 0; c < 3; ++c) {
    const float rc = std::clamp(refl[c], 0.0f, 0.9999f);
    k[c] = 2.0f * std::sqrt(rc) / std::sqrt(1.0f - rc);
  }
}

// Sets a lobe parameter of the renderer's material (the key is the lobe table's).
void setKey(Material& m, const char* key, V3 v) {
  if (!m.set(key, v)) throw std::logic_error(std::string("no lobe parameter ") + key);
}
void setKey(Material& m, const char* key, float v) {
  if (!m.set(key, v)) throw std::logic_error(std::string("no lobe parameter ") + key);
}
template <class T>
void bindKey(Material& m, const char* key, const tex::TexturePtr<T>& t) {
  if (!m.bind(key, t)) throw std::logic_error(std::string("no lobe parameter ") + key);
}

// pbrt-v4's roughness parameters of one layer: prefix "roughness", "uroughness", "vroughness";
// each a float or a texture (u and v default to "roughness").
Builder::Roughness Builder::roughness(const ParamList& pl, const std::string& prefix, const Loc& at) const {
  Roughness r;
  const tex::TexturePtr<float> tr = boundTexture<float>(pl, prefix + "roughness");
  const float c = tr ? 0.0f : floatOrTexture(pl, prefix + "roughness", 0);
  auto one = [&](const char* which, float& value, tex::TexturePtr<float>& t) {
    const std::string name = prefix + which;
    t = boundTexture<float>(pl, name);
    if (!t && pl.find(name)) value = floatOrTexture(pl, name, c);
    else if (!t) value = c, t = tr;
  };
  one("uroughness", r.u, r.tu);
  one("vroughness", r.v, r.tv);
  if (!(r.u >= 0 && r.v >= 0 && r.u <= 1 && r.v <= 1)) refuse(at, "material: " + prefix + "roughness must be in [0, 1]");
  return r;
}

// Sets (or binds) the lobe's "<keyPrefix>uroughness" and "<keyPrefix>vroughness".
void Builder::setRoughness(Material& m, const Roughness& r, const std::string& keyPrefix) {
  const std::string u = keyPrefix + "uroughness", v = keyPrefix + "vroughness";
  setKey(m, u.c_str(), r.u), setKey(m, v.c_str(), r.v);
  if (r.tu && !m.bind(u, r.tu)) throw std::logic_error("no lobe parameter " + u);
  if (r.tv && !m.bind(v, r.tv)) throw std::logic_error("no lobe parameter " + v);
}

// An index of refraction given as a float, a named glass or a sampled spectrum (at 550 nm).
float Builder::etaParam(const ParamList& pl, const std::string& name, float def) const {
  const Param* eta = pl.find(name);
  if (!eta) return def;
  if (eta->type == "spectrum" && eta->strs.size() == 1) {
    eta->used = true;
    double glass = 0;
    if (!spectra::glassIor(eta->strs[0], 550, glass)) refuse(eta->loc, "parameter " + eta->decl() + ": unknown glass '" + eta->strs[0] + "'");
    return float(glass);  // the index at 550 nm: no dispersion
  }
  if (eta->type == "spectrum") {
    eta->used = true;
    return float(spectra::Sampled{spectrumSamples(*eta)}.at(550));
  }
  return floatOrTexture(pl, name, def);
}

// ---- directives ----

void Builder::directive(Directive& d) {
  const std::string& n = d.name;
  if (n == "Translate" || n == "Scale" || n == "Rotate" || n == "LookAt" || n == "Transform" || n == "ConcatTransform" ||
      n == "Identity" || n == "CoordinateSystem" || n == "CoordSysTransform" || n == "ReverseOrientation" ||
      n == "TransformBegin" || n == "TransformEnd" || n == "TransformTimes" || n == "ActiveTransform")
    return transformDirective(d);
  if (n == "AttributeBegin" || n == "AttributeEnd" || n == "Attribute") return attributeDirective(d);
  if (n == "WorldBegin") {
    needWorld(d, false);
    if (!haveCamera_) warn(d.loc, "no Camera before WorldBegin: pbrt-v4's default perspective camera at the origin");
    world_ = true;
    gs_.ctm = M4{};
    namedCoordSys_["world"] = M4{};
    return;
  }
  if (n == "WorldEnd") return warn(d.loc, "WorldEnd (pbrt-v3) ignored");
  if (n == "Camera") return needWorld(d, false), cameraDirective(d);
  if (n == "Film") return needWorld(d, false), filmDirective(d);
  if (n == "Sampler") return needWorld(d, false), samplerDirective(d);
  if (n == "Integrator") return needWorld(d, false), integratorDirective(d);
  if (n == "PixelFilter") {
    needWorld(d, false);
    filterName_ = d.strs[0];
    filterParams_ = d.params;
    filterLoc_ = d.loc;
    return;
  }
  if (n == "Accelerator") return needWorld(d, false), warn(d.loc, "Accelerator ignored (the renderer builds an Embree BVH)");
  if (n == "ColorSpace") {
    if (d.strs[0] != "srgb") refuse(d.loc, "ColorSpace '" + d.strs[0] + "' is not supported (only srgb)");
    return;
  }
  if (n == "Option") return optionDirective(d);
  if (n == "Material") return needWorld(d, true), materialDirective(d, d.strs[0], "");
  if (n == "MakeNamedMaterial") {
    needWorld(d, true);
    const std::string type = d.params.getString("type", "");
    if (type.empty()) refuse(d.loc, "MakeNamedMaterial '" + d.strs[0] + "': no \"string type\"");
    return materialDirective(d, type, d.strs[0]);
  }
  if (n == "NamedMaterial") {
    needWorld(d, true);
    const auto it = namedMaterials_.find(d.strs[0]);
    if (it == namedMaterials_.end()) refuse(d.loc, "NamedMaterial: no material named '" + d.strs[0] + "'");
    gs_.material = it->second;
    return;
  }
  if (n == "Texture") return needWorld(d, true), textureDirective(d);
  if (n == "AreaLightSource") return needWorld(d, true), areaLightDirective(d);
  if (n == "LightSource") return needWorld(d, true), lightDirective(d);
  if (n == "Shape") return needWorld(d, true), shapeDirective(d);
  if (n == "MakeNamedMedium") refuse(d.loc, "MakeNamedMedium: participating media are not supported");
  if (n == "MediumInterface") {
    for (const std::string& m : d.strs)
      if (!m.empty()) refuse(d.loc, "MediumInterface: participating media are not supported");
    return;
  }
  if (n == "ObjectBegin" || n == "ObjectEnd" || n == "ObjectInstance") return needWorld(d, true), objectDirective(d);
  refuse(d.loc, "directive '" + n + "' is not supported");
}

// pbrt-v4's instancing: ObjectBegin opens an attribute block whose shapes (each in its CTM) form
// the object; ObjectInstance places it with the CTM of the instance.
void Builder::objectDirective(const Directive& d) {
  if (d.name == "ObjectBegin") {
    const std::string& name = d.strs[0];
    if (object_ >= 0) refuse(d.loc, "ObjectBegin '" + name + "' inside ObjectBegin '" + s_.prototypes[size_t(object_)].name + "' (" + objectLoc_.str() + "): objects cannot be nested");
    if (objects_.count(name)) refuse(d.loc, "ObjectBegin '" + name + "': an object of that name is already defined");
    if (stack_.size() >= 4096) refuse(d.loc, "ObjectBegin nested in attributes more than 4096 deep");
    stack_.push_back(gs_);
    objectDepth_ = stack_.size();
    objects_[name] = uint32_t(s_.prototypes.size());
    object_ = int(s_.prototypes.size());
    objectLoc_ = d.loc;
    s_.prototypes.emplace_back();
    s_.prototypes.back().name = name;
  } else if (d.name == "ObjectEnd") {
    if (object_ < 0) refuse(d.loc, "ObjectEnd without ObjectBegin");
    if (stack_.size() != objectDepth_) refuse(d.loc, "ObjectEnd: an AttributeBegin inside the object is not closed");
    gs_ = std::move(stack_.back());
    stack_.pop_back();
    object_ = -1;
  } else {
    const std::string& name = d.strs[0];
    if (object_ >= 0) refuse(d.loc, "ObjectInstance '" + name + "' inside ObjectBegin '" + s_.prototypes[size_t(object_)].name + "': instances cannot be nested");
    const auto it = objects_.find(name);
    if (it == objects_.end()) refuse(d.loc, "ObjectInstance: no object named '" + name + "' (define it with ObjectBegin before)");
    const M4& m = gs_.ctm;
    if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1)
      refuse(d.loc, "ObjectInstance '" + name + "': a projective transform is not supported (only affine ones)");
    Instance in;
    in.prototype = it->second;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) in.xfm[r][c] = float(m(r, c));
    s_.instances.push_back(in);
  }
}

void Builder::transformDirective(const Directive& d) {
  const std::string& n = d.name;
  const auto& v = d.nums;
  if (n == "Translate") gs_.ctm = gs_.ctm * translate(v[0], v[1], v[2]);
  else if (n == "Scale") gs_.ctm = gs_.ctm * scale(v[0], v[1], v[2]);
  else if (n == "Rotate") {
    if (!(v[1] != 0 || v[2] != 0 || v[3] != 0)) refuse(d.loc, "Rotate: the axis is zero");
    gs_.ctm = gs_.ctm * rotate(v[0], {v[1], v[2], v[3]});
  } else if (n == "LookAt") lookAt(d);
  else if (n == "Transform" || n == "ConcatTransform") {
    M4 t;  // the 16 numbers are the matrix column by column (pbrt-v4 transposes them)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t(r, c) = v[size_t(c) * 4 + size_t(r)];
    gs_.ctm = n == "Transform" ? t : gs_.ctm * t;
  } else if (n == "Identity") gs_.ctm = M4{};
  else if (n == "CoordinateSystem") namedCoordSys_[d.strs[0]] = gs_.ctm;
  else if (n == "CoordSysTransform") {
    const auto it = namedCoordSys_.find(d.strs[0]);
    if (it == namedCoordSys_.end()) refuse(d.loc, "CoordSysTransform: no coordinate system named '" + d.strs[0] + "'");
    gs_.ctm = it->second;
  } else if (n == "ReverseOrientation") gs_.reverse = !gs_.reverse;
  else if (n == "TransformBegin") {
    warn(d.loc, "TransformBegin is deprecated in pbrt-v4 (AttributeBegin)");
    if (transformStack_.size() >= 4096) refuse(d.loc, "TransformBegin nested more than 4096 deep");
    transformStack_.emplace_back(gs_.ctm, d.loc);
  } else if (n == "TransformEnd") {
    if (transformStack_.empty()) refuse(d.loc, "TransformEnd without TransformBegin");
    gs_.ctm = transformStack_.back().first;
    transformStack_.pop_back();
  } else if (n == "TransformTimes") {
    warn(d.loc, "TransformTimes ignored (no motion blur: the start transform is used)");
  } else if (n == "ActiveTransform" && d.strs[0] != "All") {
    refuse(d.loc, "ActiveTransform " + d.strs[0] + ": animated transforms (motion blur) are not supported");
  }
  for (double x : gs_.ctm.m)
    if (!std::isfinite(x)) refuse(d.loc, n + ": the transform is no longer finite");
}

void Builder::lookAt(const Directive& d) {
  const auto& v = d.nums;
  const D3 pos{v[0], v[1], v[2]}, look{v[3], v[4], v[5]}, up{v[6], v[7], v[8]};
  const D3 dir0 = sub(look, pos);
  if (!(lenD(dir0) > 0)) refuse(d.loc, "LookAt: the eye and the look-at point coincide");
  if (!(lenD(up) > 0)) refuse(d.loc, "LookAt: the up vector is zero");
  const D3 dir = normD(dir0);
  const D3 r = crossD(normD(up), dir);
  if (!(lenD(r) > 1e-12)) refuse(d.loc, "LookAt: the up vector and the viewing direction are parallel");
  const D3 right = normD(r), newUp = crossD(dir, right);
  M4 worldFromCamera;  // columns: right, up, direction, position (pbrt-v4's LookAt)
  const D3 cols[4] = {right, newUp, dir, pos};
  for (int c = 0; c < 4; ++c) worldFromCamera(0, c) = cols[c].x, worldFromCamera(1, c) = cols[c].y, worldFromCamera(2, c) = cols[c].z;
  M4 cameraFromWorld;
  inverse(worldFromCamera, cameraFromWorld);
  gs_.ctm = gs_.ctm * cameraFromWorld;
}

void Builder::attributeDirective(Directive& d) {
  if (d.name == "AttributeBegin") {
    if (stack_.size() >= 4096) refuse(d.loc, "AttributeBegin nested more than 4096 deep");
    stack_.push_back(gs_);
  } else if (d.name == "AttributeEnd") {
    if (stack_.empty()) refuse(d.loc, "AttributeEnd without AttributeBegin");
    if (object_ >= 0 && stack_.size() == objectDepth_)
      refuse(d.loc, "AttributeEnd inside ObjectBegin '" + s_.prototypes[size_t(object_)].name + "' closes the object's block (ObjectEnd)");
    gs_ = std::move(stack_.back());
    stack_.pop_back();
  } else {
    const std::string& t = d.strs[0];
    if (t != "shape" && t != "light" && t != "material")
      refuse(d.loc, "Attribute \"" + t + "\" is not supported (shape, light, material)");
    ParamList& pl = gs_.attributes[t];
    for (Param& p : d.params.params) {
      std::erase_if(pl.params, [&](const Param& q) { return q.name == p.name; });
      pl.params.push_back(p);
    }
  }
}

void Builder::materialDirective(Directive& d, const std::string& type, const std::string& name) {
  withAttributes(d, "material");
  Material m;
  m.name = name.empty() ? type + " (" + d.loc.str() + ")" : name;
  auto refuseLobe = [&] {
    refuse(d.loc, "material '" + type + "' is not supported (supported: diffuse, dielectric, thindielectric, diffusetransmission, conductor, coateddiffuse, coatedconductor)");
  };
  bool dielectric = false;
  if (type == "diffuse") {
    colourParam(m, "diffuse", d.params, "reflectance", V3(0.5f));
  } else if (type == "diffusetransmission") {
    const auto ts = boundTexture<float>(d.params, "scale");
    const auto tr = boundTexture<V3>(d.params, "reflectance"), tt = boundTexture<V3>(d.params, "transmittance");
    if (ts || tr || tt) {  // pbrt-v4 scales both by the (float texture) scale
      const auto sc = ts ? ts : textureParam<float>(d.params, "scale", 1.0f);
      bindKey(m, "diffuse", tex::TexturePtr<V3>(std::make_shared<tex::ScaleTexture<V3>>(textureParam<V3>(d.params, "reflectance", V3(0.25f)), sc)));
      bindKey(m, "translucent", tex::TexturePtr<V3>(std::make_shared<tex::ScaleTexture<V3>>(textureParam<V3>(d.params, "transmittance", V3(0.25f)), sc)));
    } else {
      const float sc = floatOrTexture(d.params, "scale", 1);
      m.set("diffuse", sc * reflectance(d.params, "reflectance", V3(0.25f)));
      m.set("translucent", sc * reflectance(d.params, "transmittance", V3(0.25f)));
    }
  } else if (type == "dielectric") {
    dielectric = true;
    const bool remap = d.params.getBool("remaproughness", true);
    const Roughness r = roughness(d.params, "", d.loc);
    const float ior = etaParam(d.params, "eta", 1.5f);
    if (!(ior >= 0.25f && ior <= 4.0f)) refuse(d.loc, "material 'dielectric': eta must be in [0.25, 4] (the renderer's range)");
    setKey(m, "ior", ior);
    // pbrt-v4 (TrowbridgeReitzDistribution): alpha = sqrt(roughness) when remapped; below 1e-3 the
    // surface is smooth, which is the smooth dielectric lobe (a textured roughness: the rough one).
    const float au = remap ? std::sqrt(r.u) : r.u, av = remap ? std::sqrt(r.v) : r.v;
    if (r.textured() || !(std::max(au, av) < 1e-3f)) {
      setRoughness(m, r, "dielectric.");
      setKey(m, "dielectric.remaproughness", remap ? 1.0f : 0.0f);
    }
  } else if (type == "thindielectric") {
    // pbrt-v4's ThinDielectricBxDF is the renderer's thin dielectric (renderer/lobes/thin_dielectric.h).
    const float ior = etaParam(d.params, "eta", 1.5f);
    if (!(ior >= 0.01f && ior <= 100.0f)) refuse(d.loc, "material 'thindielectric': eta must be in [0.01, 100] (the renderer's range)");
    setKey(m, "thindielectric.ior", ior);
  } else if (type == "conductor") {
    V3 eta, k;
    conductorIndex(d.params, "", eta, k);
    setKey(m, "conductor.eta", eta), setKey(m, "conductor.k", k);
    setRoughness(m, roughness(d.params, "", d.loc), "conductor.");
    setKey(m, "conductor.remaproughness", d.params.getBool("remaproughness", true) ? 1.0f : 0.0f);
  } else if (type == "coateddiffuse" || type == "coatedconductor") {
    layered(d, m, type == "coatedconductor");
  } else {
    refuseLobe();
  }
  if (const Param* p = d.params.find("displacement")) refuse(p->loc, "parameter " + p->decl() + ": displacement is not supported");
  if (!d.params.getString("normalmap", "").empty()) refuse(d.loc, "parameter 'normalmap': normal maps are not supported");
  d.params.checkAllUsed("material '" + type + "'");
  pmats_.push_back(m);
  pmatDielectric_.push_back(dielectric);
  if (name.empty()) gs_.material = int(pmats_.size()) - 1;
  else namedMaterials_[name] = int(pmats_.size()) - 1;
}

// pbrt-v4's coated diffuse and coated conductor (materials.cpp: a dielectric interface over a
// diffuse or conductor base, with a slab of thickness, albedo and g between, evaluated by
// nsamples random walks of at most maxdepth events).
void Builder::layered(Directive& d, Material& m, bool conductorBase) {
  const ParamList& pl = d.params;
  const float remap = pl.getBool("remaproughness", true) ? 1.0f : 0.0f;
  const auto tThick = boundTexture<float>(pl, "thickness"), tG = boundTexture<float>(pl, "g");
  const auto tAlbedo = boundTexture<V3>(pl, "albedo");
  const float thickness = tThick ? 0.01f : floatOrTexture(pl, "thickness", 0.01f), g = tG ? 0.0f : floatOrTexture(pl, "g", 0);
  const V3 albedo = tAlbedo ? V3(0.0f) : reflectance(pl, "albedo", V3(0.0f));
  const int maxDepth = pl.getInt("maxdepth", 10), nSamples = pl.getInt("nsamples", 1);
  if (!(thickness > 0) || !(g > -1 && g < 1) || maxDepth < 1 || maxDepth > 100 || nSamples < 1 || nSamples > 64)
    refuse(d.loc, "material: thickness > 0, -1 < g < 1, maxdepth in [1, 100] and nsamples in [1, 64] are needed");
  const std::string lobe = conductorBase ? "coatedconductor." : "coateddiffuse.";
  auto common = [&] {
    setKey(m, (lobe + "thickness").c_str(), thickness), setKey(m, (lobe + "albedo").c_str(), albedo);
    setKey(m, (lobe + "g").c_str(), g), setKey(m, (lobe + "maxdepth").c_str(), float(maxDepth));
    setKey(m, (lobe + "nsamples").c_str(), float(nSamples)), setKey(m, (lobe + "remaproughness").c_str(), remap);
    if (tThick) bindKey(m, (lobe + "thickness").c_str(), tThick);
    if (tG) bindKey(m, (lobe + "g").c_str(), tG);
    if (tAlbedo) bindKey(m, (lobe + "albedo").c_str(), tAlbedo);
  };
  if (!conductorBase) {
    const Roughness r = roughness(pl, "", d.loc);
    colourParam(m, "coateddiffuse.reflectance", pl, "reflectance", V3(0.5f));
    setRoughness(m, r, "coateddiffuse.");
    setKey(m, "coateddiffuse.eta", etaParam(pl, "eta", 1.5f));
    return common();
  }
  setRoughness(m, roughness(pl, "interface.", d.loc), "coatedconductor.interface.");
  setKey(m, "coatedconductor.interface.eta", etaParam(pl, "interface.eta", 1.5f));
  setRoughness(m, roughness(pl, "conductor.", d.loc), "coatedconductor.conductor.");
  V3 eta, k;
  conductorIndex(pl, "conductor.", eta, k);
  setKey(m, "coatedconductor.conductor.eta", eta), setKey(m, "coatedconductor.conductor.k", k);
  common();
}

// pbrt-v4's Texture directive (textures.cpp): constant textures stay constants of the material;
// imagemap, checkerboard (2-D), scale and mix become textures bound to the lobe parameter.
void Builder::textureDirective(Directive& d) {
  const std::string &name = d.strs[0], &type = d.strs[1], &cls = d.strs[2];
  if (type != "float" && type != "spectrum") refuse(d.loc, "Texture '" + name + "': type '" + type + "' (float or spectrum)");
  const bool isFloat = type == "float";
  // A name defined again: the later definition counts (pbrt-v4 warns and keeps the first).
  if (isFloat) floatTextures_.erase(name), floatTex_.erase(name);
  else spectrumTextures_.erase(name), spectrumTex_.erase(name);
  if (cls == "constant") {
    if (isFloat) floatTextures_[name] = d.params.getFloat("value", 1);
    else spectrumTextures_[name] = reflectance(d.params, "value", V3(1.0f));
  } else if (cls == "imagemap" || cls == "checkerboard" || cls == "scale" || cls == "mix") {
    if (isFloat) floatTex_[name] = makeTexture<float>(d, cls);
    else spectrumTex_[name] = makeTexture<V3>(d, cls);
  } else {
    refuse(d.loc, "Texture '" + name + "': class '" + cls +
                      "' is not supported (supported: constant, imagemap, checkerboard, scale, mix)");
  }
  d.params.checkAllUsed("Texture '" + name + "'");
}

// pbrt-v4's "uv" texture mapping (TextureMapping2D::Create): uscale, vscale, udelta, vdelta.
tex::UvMapping uvMapping(const Directive& d) {
  const std::string mapping = d.params.getString("mapping", "uv");
  if (mapping != "uv")
    throw ParseError(d.params.find("mapping")->loc, "parameter 'mapping': '" + mapping +
                                                        "' is not supported (only \"uv\"; spherical, cylindrical and planar are not)");
  tex::UvMapping m;
  m.su = float(d.params.getFloat("uscale", 1)), m.sv = float(d.params.getFloat("vscale", 1));
  m.du = float(d.params.getFloat("udelta", 0)), m.dv = float(d.params.getFloat("vdelta", 0));
  if (!std::isfinite(m.su) || !std::isfinite(m.sv) || !std::isfinite(m.du) || !std::isfinite(m.dv))
    throw ParseError(d.loc, "Texture '" + d.strs[0] + "': uscale, vscale, udelta and vdelta must be finite");
  return m;
}

template <class T>
tex::TexturePtr<T> Builder::makeTexture(const Directive& d, const std::string& cls) {
  const ParamList& pl = d.params;
  if (cls == "imagemap") return imageMap<T>(d);
  if (cls == "checkerboard") {
    if (pl.getInt("dimension", 2) != 2)
      refuse(pl.find("dimension")->loc, "parameter 'dimension': only 2-D checkerboards are supported");
    const tex::UvMapping map = uvMapping(d);
    return std::make_shared<tex::CheckerboardTexture<T>>(map, textureParam<T>(pl, "tex1", T(1.0f)), textureParam<T>(pl, "tex2", T(0.0f)));
  }
  if (cls == "scale") return std::make_shared<tex::ScaleTexture<T>>(textureParam<T>(pl, "tex", T(1.0f)), textureParam<float>(pl, "scale", 1.0f));
  return std::make_shared<tex::MixTexture<T>>(textureParam<T>(pl, "tex1", T(0.0f)), textureParam<T>(pl, "tex2", T(1.0f)),
                                              textureParam<float>(pl, "amount", 0.5f));
}

// pbrt-v4's "imagemap" (textures.cpp ImageTextureBase): filename, filter (bilinear), wrap
// (repeat), scale, invert, encoding (sRGB for PNG, linear otherwise), maxanisotropy (EWA only).
template <class T>
tex::TexturePtr<T> Builder::imageMap(const Directive& d) {
  const ParamList& pl = d.params;
  const std::string file = pl.getString("filename", "");
  if (file.empty()) refuse(d.loc, "Texture '" + d.strs[0] + "': imagemap needs \"string filename\"");
  auto parsed = [&](const char* name, const std::string& def, auto parse) {
    const std::string v = pl.getString(name, def);
    try {
      return parse(v);
    } catch (const std::invalid_argument& e) {
      refuse(pl.find(name)->loc, std::string("parameter '") + name + "': " + e.what());
    }
  };
  tex::ImageMapOptions o;
  o.mapping = uvMapping(d);
  o.filter = parsed("filter", "bilinear", tex::parseImageFilter);
  o.wrap = parsed("wrap", "repeat", tex::parseWrapMode);
  const bool png = fs::path(file).extension() == ".png" || fs::path(file).extension() == ".PNG";
  const tex::ImageEncoding enc = parsed("encoding", png ? "sRGB" : "linear", tex::parseImageEncoding);
  o.scale = float(pl.getFloat("scale", 1));
  o.invert = pl.getBool("invert", false);
  pl.getFloat("maxanisotropy", 8);
  if (!std::isfinite(o.scale)) refuse(pl.find("scale")->loc, "parameter 'scale': must be finite");
  const std::string path = resolve(file);
  auto& img = images_[{path, int(enc)}];
  if (!img) {
    try {
      img = tex::loadTexelImage(path, enc);
    } catch (const std::exception& e) {
      images_.erase({path, int(enc)});
      refuse(pl.find("filename")->loc, std::string("parameter 'filename': ") + e.what());
    }
    s_.inputs.push_back(path);
  }
  return std::make_shared<tex::ImageTexture<T>>(img, o);
}

// A texture parameter of a texture (tex1, tex2, amount, scale, ...): a texture by name, or a value.
template <class T>
tex::TexturePtr<T> Builder::textureParam(const ParamList& pl, const std::string& name, T def) const {
  const Param* p = pl.find(name);
  if (p && p->type == "texture") {
    p->used = true;
    const std::string& n = p->strs.at(0);
    if constexpr (std::is_same_v<T, float>) {
      if (const auto it = floatTex_.find(n); it != floatTex_.end()) return it->second;
      if (const auto it = floatTextures_.find(n); it != floatTextures_.end())
        return std::make_shared<tex::ConstantTexture<float>>(float(it->second));
      refuse(p->loc, "parameter " + p->decl() + ": no float texture '" + n + "'");
    } else {
      if (const auto it = spectrumTex_.find(n); it != spectrumTex_.end()) return it->second;
      if (const auto it = spectrumTextures_.find(n); it != spectrumTextures_.end())
        return std::make_shared<tex::ConstantTexture<V3>>(it->second);
      refuse(p->loc, "parameter " + p->decl() + ": no spectrum texture '" + n + "'");
    }
  }
  if constexpr (std::is_same_v<T, float>) {
    const double v = pl.getFloat(name, def);
    if (!std::isfinite(v)) refuse(p->loc, "parameter " + p->decl() + ": must be finite");
    return std::make_shared<tex::ConstantTexture<float>>(float(v));
  } else {
    return std::make_shared<tex::ConstantTexture<V3>>(reflectance(pl, name, def));
  }
}

// The varying texture a material parameter names (null: none, a value or a constant texture).
template <class T>
tex::TexturePtr<T> Builder::boundTexture(const ParamList& pl, const std::string& name) const {
  const Param* p = pl.find(name);
  if (!p || p->type != "texture") return nullptr;
  const auto& map = [&]() -> const auto& {
    if constexpr (std::is_same_v<T, float>) return floatTex_;
    else return spectrumTex_;
  }();
  const auto it = map.find(p->strs.at(0));
  if (it == map.end()) return nullptr;
  p->used = true;
  return it->second;
}

// A colour parameter of a material: a varying texture bound to the lobe's `key`, or its value.
void Builder::colourParam(Material& m, const char* key, const ParamList& pl, const std::string& name, V3 def) const {
  if (const auto t = boundTexture<V3>(pl, name)) return bindKey(m, key, t);
  setKey(m, key, reflectance(pl, name, def));
}

void Builder::areaLightDirective(Directive& d) {
  withAttributes(d, "light");
  if (d.strs[0] != "diffuse") refuse(d.loc, "AreaLightSource '" + d.strs[0] + "' is not supported (only diffuse)");
  if (d.params.find("filename")) refuse(d.loc, "AreaLightSource: image area lights (\"filename\") are not supported");
  AreaLight a;
  double photometric = 1;
  const V3 L = emission(d.params, "L", photometric);
  const double sc = d.params.getFloat("scale", 1);
  a.twoSided = d.params.getBool("twosided", false);
  a.power = float(d.params.getFloat("power", -1));
  a.L = L * float(sc / photometric);
  d.params.checkAllUsed("AreaLightSource 'diffuse'");
  areas_.push_back(a);
  gs_.area = int(areas_.size()) - 1;
}

void Builder::lightDirective(Directive& d) {
  withAttributes(d, "light");
  const std::string& type = d.strs[0];
  double photometric = 1;
  if (type == "point") {
    const V3 I = emission(d.params, "I", photometric);
    double sc = d.params.getFloat("scale", 1) / photometric;
    const double power = d.params.getFloat("power", -1);
    if (power > 0) sc *= power / (4 * M_PI);  // pbrt-v4: the intensity whose power over 4 pi is `power`
    const auto from = d.params.getNums("from", {"point3", "point"}, 3);
    const D3 f = from.empty() ? D3{} : D3{from[0], from[1], from[2]};
    d.params.checkAllUsed("LightSource 'point'");
    s_.pointLights.push_back({toV3(applyPoint(gs_.ctm, f)), I * float(sc)});
  } else if (type == "infinite") {
    if (d.params.find("portal")) refuse(d.loc, "LightSource 'infinite': portals are not supported");
    if (d.params.find("filename")) return imageInfinite(d);
    const V3 L = emission(d.params, "L", photometric);
    double sc = d.params.getFloat("scale", 1) / photometric;
    const double e = d.params.getFloat("illuminance", -1);
    if (e > 0) sc *= e / M_PI;  // pbrt-v4: the radiance giving that illuminance on an upward surface
    d.params.checkAllUsed("LightSource 'infinite'");
    if (s_.envMap) refuse(d.loc, "LightSource 'infinite': a constant environment besides an image one is not supported");
    s_.hasEnv = true;
    s_.envRadiance += L * float(sc);
  } else if (type == "spot" || type == "distant") {
    spotOrDistant(d, type == "spot");
  } else {
    refuse(d.loc, "LightSource '" + type + "' is not supported (supported: point, spot, distant, infinite without an image)");
  }
}

// pbrt-v4's spot light (I, scale, power, from, to, coneangle, conedelta) and distant light (L,
// scale, illuminance, from, to), from and to under the CTM.
void Builder::spotOrDistant(Directive& d, bool spot) {
  double photometric = 1;
  const V3 e = emission(d.params, spot ? "I" : "L", photometric);
  double sc = d.params.getFloat("scale", 1) / photometric;
  const auto from = d.params.getNums("from", {"point3", "point"}, 3), to = d.params.getNums("to", {"point3", "point"}, 3);
  const D3 f = from.empty() ? D3{0, 0, 0} : D3{from[0], from[1], from[2]};
  const D3 t = to.empty() ? D3{0, 0, 1} : D3{to[0], to[1], to[2]};
  const V3 wf = toV3(applyPoint(gs_.ctm, f)), wt = toV3(applyPoint(gs_.ctm, t));
  if (!(length(wt - wf) > 0) || !isFinite(wt - wf)) refuse(d.loc, std::string("LightSource '") + (spot ? "spot" : "distant") + "': 'from' and 'to' coincide");
  if (!spot) {
    const double ev = d.params.getFloat("illuminance", -1);
    if (ev > 0) sc *= ev;  // pbrt-v4: unit radiance gives unit illuminance facing the light
    d.params.checkAllUsed("LightSource 'distant'");
    s_.distantLights.push_back(makeDistantLight(wf, wt, e * float(sc)));
    return;
  }
  const double angle = d.params.getFloat("coneangle", 30), delta = d.params.getFloat("conedelta", 5);
  if (!(angle > 0 && angle <= 180) || !(delta >= 0 && delta <= angle))
    refuse(d.loc, "LightSource 'spot': needs 0 < coneangle <= 180 and 0 <= conedelta <= coneangle");
  const M4& m = gs_.ctm;
  const D3 cx = applyVector(m, {1, 0, 0}), cy = applyVector(m, {0, 1, 0}), cz = applyVector(m, {0, 0, 1});
  const double sx = lenD(cx);
  if (std::fabs(lenD(cy) - sx) > 1e-5 * sx || std::fabs(lenD(cz) - sx) > 1e-5 * sx)
    refuse(d.loc, "LightSource 'spot' under a non-uniform scale (a distorted cone) is not supported");
  const double power = d.params.getFloat("power", -1);
  if (power > 0) {  // pbrt-v4: k_e = 2 pi ((1 - cos start) + (cos start - cos end) / 2)
    const double ce = std::cos(angle * M_PI / 180), cs = std::cos((angle - delta) * M_PI / 180);
    sc *= power / (2 * M_PI * ((1 - cs) + (cs - ce) / 2));
  }
  d.params.checkAllUsed("LightSource 'spot'");
  s_.spotLights.push_back(makeSpotLight(wf, wt, e * float(sc), float(angle), float(delta)));
}

// pbrt-v4's image infinite light (lights.cpp, ImageInfiniteLight): a square equal-area
// octahedral map (Clarberg's mapping, renderer/env.h) in the light's frame (the CTM, which must be
// a rotation up to a uniform scale), radiance = scale x texel, the nearest texel looked up.
// "illuminance" scales by E over pbrt-v4's own estimate of the map's upper-hemisphere
// illuminance, which weighs each texel by 2 pi / (w h) (half its solid angle 4 pi / (w h)): the
// map then gives twice E, as it does in pbrt-v4; docs/scene-formats.md says so.
void Builder::imageInfinite(Directive& d) {
  if (d.params.find("L")) refuse(d.loc, "LightSource 'infinite': both \"L\" and \"filename\" given (pbrt-v4 refuses this too)");
  const std::string file = d.params.getString("filename", "");
  const double sc = d.params.getFloat("scale", 1), ev = d.params.getFloat("illuminance", -1);
  d.params.checkAllUsed("LightSource 'infinite'");
  if (s_.hasEnv) refuse(d.loc, "LightSource 'infinite': only one image environment, and none besides a constant one, is supported");
  const M4& m = gs_.ctm;
  V3 axes[3];
  for (int i = 0; i < 3; ++i) axes[i] = toV3(applyVector(m, {i == 0 ? 1.0 : 0.0, i == 1 ? 1.0 : 0.0, i == 2 ? 1.0 : 0.0}));
  const float s0 = length(axes[0]);
  for (int i = 0; i < 3; ++i) {
    if (!(std::fabs(length(axes[i]) - s0) <= 1e-4f * s0) || !(s0 > 0))
      refuse(d.loc, "LightSource 'infinite': the transform must be a rotation (up to a uniform scale)");
    axes[i] = axes[i] / s0;
  }
  for (int i = 0; i < 3; ++i)
    if (std::fabs(dot(axes[i], axes[(i + 1) % 3])) > 1e-4f) refuse(d.loc, "LightSource 'infinite': the transform must be a rotation (no shear)");
  Frame toWorld;
  toWorld.t = axes[0], toWorld.b = axes[1], toWorld.n = axes[2];
  std::shared_ptr<EnvironmentMap> map;
  try {
    image::Image img = image::readLinearImage(input(file), kMaxEnvironmentPixels);
    if (img.width != img.height)
      refuse(d.loc, "LightSource 'infinite': '" + file + "' is " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                        "; an equal-area environment map is square");
    map = std::make_shared<EnvironmentMap>(std::move(img), EnvMapping::EqualArea, toWorld);
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {
    refuse(d.loc, "LightSource 'infinite': " + std::string(e.what()));
  }
  double gain = sc;
  if (ev > 0) {
    const image::Image& t = map->texels();
    double e = 0;
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const V3 w = equalAreaSquareToSphere({(float(x) + 0.5f) / float(t.width), (float(y) + 0.5f) / float(t.height)});
        if (w.z > 0) e += double(luminance({t.at(x, y, 0), t.at(x, y, 1), t.at(x, y, 2)})) * w.z;
      }
    e *= 2 * M_PI / (double(t.width) * double(t.height));
    if (!(e > 0)) refuse(d.loc, "LightSource 'infinite': \"illuminance\" needs a map that lights its upper hemisphere");
    gain *= ev / e;
  }
  if (!(gain >= 0) || !std::isfinite(gain)) refuse(d.loc, "LightSource 'infinite': \"scale\" must be finite and >= 0");
  s_.hasEnv = true;
  s_.envRadiance = V3(float(gain));
  s_.envMap = std::move(map);
}

// ---- shapes ----

// The Scene material of the current material under the current area light; `area` (world) is
// the emitting shape's, needed when the light gives its "power" (pbrt-v4 scales each shape's
// radiance to it: L power / (pi area), halved for two-sided lights).
uint32_t Builder::sceneMaterialFor(const Loc& l, float area) {
  const AreaLight* a = gs_.area >= 0 ? &areas_[size_t(gs_.area)] : nullptr;
  const bool perArea = a && a->power > 0;
  const auto key = std::make_pair(gs_.material, perArea ? -2 - int(s_.materials.size()) : gs_.area);
  if (!perArea)
    if (const auto it = sceneMaterial_.find(key); it != sceneMaterial_.end()) return it->second;
  Material m = pmats_[size_t(gs_.material)];
  if (a) {
    m.emission = a->L;
    if (perArea) m.emission *= float(a->power / ((a->twoSided ? 2.0 : 1.0) * M_PI * double(area)));
    m.twoSidedEmission = a->twoSided;
    m.name += a->twoSided ? " + area light (two-sided)" : " + area light";
    if (!isFinite(m.emission)) throw ParseError(l, "the area light's radiance is not finite");
  }
  if (s_.materials.size() >= (size_t(1) << 20)) throw ParseError(l, "more than 2^20 materials (an area light's \"power\" needs one per triangle area)");
  m.finalize();
  s_.materials.push_back(m);
  const uint32_t id = uint32_t(s_.materials.size() - 1);
  if (!perArea) sceneMaterial_[key] = id;
  return id;
}

void Builder::checkAlpha(const Directive& d) {
  if (const Param* p = d.params.find("alpha")) {
    if (p->type == "texture") refuse(p->loc, "parameter " + p->decl() + ": alpha textures are not supported");
    if (d.params.getFloat("alpha", 1) != 1) refuse(p->loc, "parameter " + p->decl() + ": alpha other than 1 is not supported");
  }
  for (const char* ignored : {"emissionfilename"})
    if (d.params.find(ignored)) refuse(d.loc, std::string("parameter '") + ignored + "' is not supported");
}

// Object-space triangles to the world: positions by the CTM, normals by its inverse transpose,
// each triangle's winding set so that its geometric normal is pbrt-v4's: flipped by
// ReverseOrientation and by a handedness-swapping transform, or (with normals) on the side of its
// vertex normals' sum.
// uvs: 3 per triangle in the order of idx, or empty (pbrt-v4's default parameterisation).
void Builder::addTriangles(const Directive& d, std::vector<V3> P, std::vector<V3> N, std::vector<uint32_t> idx, bool haveN,
                           std::vector<tex::TexCoord> uvs) {
  Mesh mesh;
  mesh.name = d.loc.str() + " " + d.strs[0];
  const M4& m = gs_.ctm;
  M4 inv;
  if (!inverse(m, inv)) refuse(d.loc, "Shape: the transform is singular");
  for (V3& p : P) p = toV3(applyPoint(m, {p.x, p.y, p.z}));
  if (haveN)
    for (V3& n : N) {  // (M^-1)^T n
      const D3 t{inv(0, 0) * n.x + inv(1, 0) * n.y + inv(2, 0) * n.z, inv(0, 1) * n.x + inv(1, 1) * n.y + inv(2, 1) * n.z,
                 inv(0, 2) * n.x + inv(1, 2) * n.y + inv(2, 2) * n.z};
      const double l = lenD(t);
      n = l > 0 ? toV3({t.x / l, t.y / l, t.z / l}) : V3(0.0f);
    }
  const bool flip = gs_.reverse != (det3(m) < 0);
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const V3 a = P[idx[t]], b = P[idx[t + 1]], c = P[idx[t + 2]];
    const V3 g = cross(b - a, c - a);
    const bool swap = haveN ? dot(g, N[idx[t]] + N[idx[t + 1]] + N[idx[t + 2]]) < 0 : flip;
    if (!swap) continue;
    std::swap(idx[t + 1], idx[t + 2]);
    // The corners keep their texture coordinates (pbrt-v4 keeps the winding and flips the normal).
    if (uvs.empty())
      for (size_t k = 0; k < idx.size() / 3; ++k) uvs.insert(uvs.end(), {{0, 0}, {1, 0}, {1, 1}});
    std::swap(uvs[t + 1], uvs[t + 2]);
  }
  mesh.positions = std::move(P);
  if (haveN) mesh.normals = std::move(N);
  mesh.materials.resize(idx.size() / 3);
  const bool perArea = gs_.area >= 0 && areas_[size_t(gs_.area)].power > 0;
  std::map<float, uint32_t> byArea;  // a light's "power" is per triangle (each is a pbrt-v4 shape)
  for (size_t t = 0; t < mesh.materials.size(); ++t) {
    if (!perArea) {
      mesh.materials[t] = sceneMaterialFor(d.loc, 0);
      continue;
    }
    const V3 a = mesh.positions[idx[3 * t]], b = mesh.positions[idx[3 * t + 1]], c = mesh.positions[idx[3 * t + 2]];
    const float area = 0.5f * length(cross(b - a, c - a));
    auto it = byArea.find(area);
    if (it == byArea.end()) it = byArea.emplace(area, sceneMaterialFor(d.loc, area)).first;
    mesh.materials[t] = it->second;
  }
  mesh.indices = std::move(idx);
  mesh.uvs = std::move(uvs);
  (object_ >= 0 ? s_.prototypes[size_t(object_)].meshes : s_.meshes).push_back(std::move(mesh));
}

// Per-corner texture coordinates of the triangles idx from 2 numbers per vertex (none: empty).
std::vector<tex::TexCoord> cornerUvs(const std::vector<uint32_t>& idx, const std::vector<double>& uv) {
  std::vector<tex::TexCoord> c;
  if (uv.empty()) return c;
  c.reserve(idx.size());
  for (uint32_t i : idx) c.push_back({float(uv[2 * size_t(i)]), float(uv[2 * size_t(i) + 1])});
  return c;
}

std::vector<V3> toPoints(const std::vector<double>& v) {
  std::vector<V3> p(v.size() / 3);
  for (size_t i = 0; i < p.size(); ++i) p[i] = {float(v[3 * i]), float(v[3 * i + 1]), float(v[3 * i + 2])};
  return p;
}

void checkIndices(const Directive& d, const std::vector<uint32_t>& idx, size_t n) {
  for (uint32_t i : idx)
    if (i >= n) throw ParseError(d.loc, "Shape '" + d.strs[0] + "': vertex index " + std::to_string(i) + " out of range (" +
                                            std::to_string(n) + " vertices)");
}

std::vector<uint32_t> toIndices(const Directive& d, const std::vector<double>& v) {
  std::vector<uint32_t> idx(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (!(v[i] >= 0 && v[i] < 4294967295.0) || v[i] != std::floor(v[i]))
      throw ParseError(d.params.find("indices")->loc, "parameter 'indices': " + std::to_string(v[i]) + " is not a vertex index");
    idx[i] = uint32_t(v[i]);
  }
  return idx;
}

void Builder::meshShape(Directive& d) {
  std::vector<V3> P = toPoints(d.params.getNums("P", {"point3", "point"}, 3));
  if (P.empty()) refuse(d.loc, "Shape 'trianglemesh': no \"point3 P\"");
  std::vector<double> iv = d.params.getNums("indices", {"integer"}, 3);
  if (iv.empty()) {
    if (P.size() != 3) refuse(d.loc, "Shape 'trianglemesh': no \"integer indices\" (allowed only for exactly 3 points)");
    iv = {0, 1, 2};
  }
  std::vector<uint32_t> idx = toIndices(d, iv);
  checkIndices(d, idx, P.size());
  std::vector<V3> N = toPoints(d.params.getNums("N", {"normal", "normal3"}, 3));
  if (!N.empty() && N.size() != P.size()) refuse(d.params.find("N")->loc, "parameter 'N': one normal per point expected");
  const auto uv = d.params.getNums("uv", {"point2"}, 2);
  if (!uv.empty() && uv.size() != 2 * P.size()) refuse(d.params.find("uv")->loc, "parameter 'uv': one per point expected");
  d.params.getNums("S", {"vector3", "vector"}, 3);          // tangents: no anisotropic lobes use them
  d.params.getNums("faceIndices", {"integer"}, 1);          // ptex face ids: no ptex textures
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'trianglemesh'");
  const bool haveN = !N.empty();
  std::vector<tex::TexCoord> corners = cornerUvs(idx, uv);
  addTriangles(d, std::move(P), std::move(N), std::move(idx), haveN, std::move(corners));
}

void Builder::plyShape(Directive& d) {
  const std::string file = d.params.getString("filename", "");
  if (file.empty()) refuse(d.loc, "Shape 'plymesh': no \"string filename\"");
  if (d.params.find("displacement")) refuse(d.loc, "Shape 'plymesh': displacement is not supported");
  d.params.getFloat("edgelength", 1);  // used only with displacement
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'plymesh'");
  ply::PlyMesh m;
  try {
    m = ply::readPly(input(file));
  } catch (const std::exception& e) {
    refuse(d.loc, std::string("Shape 'plymesh': ") + e.what());
  }
  if (m.skippedFaces) warn(d.loc, file + ": ignored " + std::to_string(m.skippedFaces) + " face(s) that are neither triangles nor quads");
  if (const size_t np = ply::nonPlanarQuads(m))
    warn(d.loc, file + ": " + std::to_string(np) + " non-planar quad(s) approximated by two triangles each");
  const bool haveN = !m.normals.empty();
  std::vector<uint32_t> tris = ply::takeTriangles(m);
  std::vector<tex::TexCoord> corners = cornerUvs(tris, std::vector<double>(m.uv.begin(), m.uv.end()));
  addTriangles(d, std::move(m.positions), std::move(m.normals), std::move(tris), haveN, std::move(corners));
}

void Builder::bilinearShape(Directive& d) {
  std::vector<V3> P = toPoints(d.params.getNums("P", {"point3", "point"}, 3));
  if (P.empty()) refuse(d.loc, "Shape 'bilinearmesh': no \"point3 P\"");
  std::vector<double> iv = d.params.getNums("indices", {"integer"}, 4);
  if (iv.empty()) {
    if (P.size() != 4) refuse(d.loc, "Shape 'bilinearmesh': no \"integer indices\" (allowed only for exactly 4 points)");
    iv = {0, 1, 2, 3};
  }
  const std::vector<uint32_t> q = toIndices(d, iv);
  checkIndices(d, q, P.size());
  std::vector<V3> N = toPoints(d.params.getNums("N", {"normal", "normal3"}, 3));
  if (!N.empty() && N.size() != P.size()) refuse(d.params.find("N")->loc, "parameter 'N': one normal per point expected");
  const auto uv = d.params.getNums("uv", {"point2"}, 2);
  if (!uv.empty() && uv.size() != 2 * P.size()) refuse(d.params.find("uv")->loc, "parameter 'uv': one per point expected");
  d.params.getNums("faceIndices", {"integer"}, 1);
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'bilinearmesh'");
  // Patch p00 p10 p01 p11 -> triangles p00 p10 p11 and p00 p11 p01 (exact when planar).
  ply::PlyMesh tmp;
  tmp.positions = P;
  std::vector<uint32_t> idx;
  // Texture coordinates: the vertices' uv, or the patch's own (u, v) (pbrt-v4's BilinearPatch).
  std::vector<tex::TexCoord> corners;
  for (size_t i = 0; i + 3 < q.size(); i += 4) {
    idx.insert(idx.end(), {q[i], q[i + 1], q[i + 3], q[i], q[i + 3], q[i + 2]});
    if (uv.empty()) corners.insert(corners.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}});
    tmp.quads.insert(tmp.quads.end(), {q[i], q[i + 1], q[i + 3], q[i + 2]});
  }
  if (const size_t np = ply::nonPlanarQuads(tmp))
    warn(d.loc, "bilinearmesh: " + std::to_string(np) + " non-planar patch(es) approximated by two triangles each");
  const bool haveN = !N.empty();
  if (!uv.empty()) corners = cornerUvs(idx, uv);
  addTriangles(d, std::move(P), std::move(N), std::move(idx), haveN, std::move(corners));
}

void Builder::sphere(const Directive& d) {
  const double r = d.params.getFloat("radius", 1);
  const double zmin = d.params.getFloat("zmin", -r), zmax = d.params.getFloat("zmax", r), phimax = d.params.getFloat("phimax", 360);
  if (!(r > 0)) refuse(d.loc, "Shape 'sphere': the radius must be positive");
  // pbrt-v4's clamps: zmin, zmax ordered and within [-r, r], phimax within [0, 360].
  const double z0 = std::clamp(std::min(zmin, zmax), -r, r), z1 = std::clamp(std::max(zmin, zmax), -r, r);
  const double phi = std::clamp(phimax, 0.0, 360.0);
  const bool partial = z0 > -r || z1 < r || phi < 360;
  if (partial && !(z1 > z0 && phi > 0)) refuse(d.loc, "Shape 'sphere': zmin, zmax and phimax leave no surface");
  if (partial && gs_.area >= 0) refuse(d.loc, "Shape 'sphere': a partial sphere (zmin, zmax, phimax) as an area light is not supported");
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'sphere'");
  // Centre and radius under the CTM: exact only for a similarity (rotation x uniform scale).
  const M4& m = gs_.ctm;
  const D3 cx = applyVector(m, {1, 0, 0}), cy = applyVector(m, {0, 1, 0}), cz = applyVector(m, {0, 0, 1});
  const double sx = lenD(cx), sy = lenD(cy), sz = lenD(cz);
  auto dotD = [](D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; };
  const double tol = 1e-5 * sx;
  if (std::fabs(sx - sy) > tol || std::fabs(sx - sz) > tol || std::fabs(dotD(cx, cy)) > tol * sx ||
      std::fabs(dotD(cx, cz)) > tol * sx || std::fabs(dotD(cy, cz)) > tol * sx || m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0)
    refuse(d.loc, "Shape 'sphere' under a non-uniform scale, shear or projection (an ellipsoid) is not supported");
  if (!(r * sx > 0) || !std::isfinite(r * sx)) refuse(d.loc, "Shape 'sphere': the transformed radius is zero or not finite");
  const bool inward = gs_.reverse != (det3(m) < 0);
  const bool oneSidedLight = gs_.area >= 0 && !areas_[size_t(gs_.area)].twoSided;
  if (inward && (pmatDielectric_[size_t(gs_.material)] || oneSidedLight))
    refuse(d.loc, "Shape 'sphere' with its normal turned inwards (ReverseOrientation or a mirroring transform) under a "
                  "dielectric or one-sided area light is not supported");
  Sphere s;
  s.center = toV3(applyPoint(m, {0, 0, 0}));
  s.radius = float(r * sx);
  s.axisX = toV3(normD(cx)), s.axisY = toV3(normD(cy)), s.axisZ = toV3(normD(cz));  // the uv's object frame
  if (partial) {  // the height range in world units
    s.partial = true;
    // An uncut end keeps everything beyond it (a rounded point just past a pole stays).
    s.zMin = z0 > -r ? float(z0 * sx) : -INFINITY, s.zMax = z1 < r ? float(z1 * sx) : INFINITY;
    s.phiMax = float(phi * M_PI / 180);
  }
  s.material = sceneMaterialFor(d.loc, float(4 * M_PI * (r * sx) * (r * sx)));
  s_.spheres.push_back(s);
}

// pbrt-v4's disk (radius, innerradius, height, phimax) under the CTM, exact (renderer/disk.cpp);
// its normal +z in object space, flipped by ReverseOrientation and by a mirroring transform.
void Builder::disk(const Directive& d) {
  const double r = d.params.getFloat("radius", 1), ri = d.params.getFloat("innerradius", 0);
  const double h = d.params.getFloat("height", 0), phimax = d.params.getFloat("phimax", 360);
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'disk'");
  if (!(r > ri && ri >= 0) || !std::isfinite(r)) refuse(d.loc, "Shape 'disk': needs radius > innerradius >= 0");
  if (!(phimax > 0)) refuse(d.loc, "Shape 'disk': phimax must be positive");
  if (!std::isfinite(h)) refuse(d.loc, "Shape 'disk': height must be finite");
  const M4& m = gs_.ctm;
  if (m(3, 0) != 0 || m(3, 1) != 0 || m(3, 2) != 0 || m(3, 3) != 1)
    refuse(d.loc, "Shape 'disk' under a projective transform is not supported");
  double a[12];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) a[4 * i + j] = m(i, j);
  const float phi = float(std::min(phimax, 360.0) * M_PI / 180);  // pbrt-v4 clamps phimax to 360
  Disk dk;
  try {
    dk = makeDisk(a, float(r), float(ri), float(h), std::min(phi, 2 * kPi), gs_.reverse != (det3(m) < 0), 0);
  } catch (const std::invalid_argument& e) {
    refuse(d.loc, std::string("Shape 'disk': ") + e.what());
  }
  dk.material = sceneMaterialFor(d.loc, dk.area);
  s_.disks.push_back(dk);
}

// pbrt-v4's loopsubdiv (levels, indices, P): refined into its limit-surface triangle mesh with
// limit normals (readers/loop_subdiv), which then enters as a trianglemesh with N would.
void Builder::loopSubdiv(Directive& d) {
  const int levels = d.params.getInt("levels", 3);
  std::vector<V3> P = toPoints(d.params.getNums("P", {"point3", "point"}, 3));
  if (P.empty()) refuse(d.loc, "Shape 'loopsubdiv': no \"point3 P\"");
  const std::vector<double> iv = d.params.getNums("indices", {"integer"}, 3);
  if (iv.empty()) refuse(d.loc, "Shape 'loopsubdiv': no \"integer indices\"");
  std::vector<uint32_t> idx = toIndices(d, iv);
  checkIndices(d, idx, P.size());
  checkAlpha(d);
  d.params.checkAllUsed("Shape 'loopsubdiv'");
  // A few hundred bytes per triangle in the scene (mesh, faces, Embree BVH): about 0.5 GB.
  constexpr size_t kMaxTriangles = size_t(1) << 21;
  SubdividedMesh m;
  try {
    m = loopSubdivide(levels, idx, P, kMaxTriangles);
  } catch (const std::invalid_argument& e) {
    refuse(d.loc, std::string("Shape 'loopsubdiv': ") + e.what());
  }
  addTriangles(d, std::move(m.positions), std::move(m.normals), std::move(m.indices), true);
}

void Builder::shapeDirective(Directive& d) {
  withAttributes(d, "shape");
  const std::string& t = d.strs[0];
  if (object_ >= 0) {
    const std::string obj = "Shape '" + t + "' inside ObjectBegin '" + s_.prototypes[size_t(object_)].name + "'";
    // pbrt-v4 ignores area lights in instances (with a warning); light sampling here sees only
    // the scene's own emitters, so such a shape is refused rather than drawn dark.
    if (gs_.area >= 0) refuse(d.loc, obj + " under an AreaLightSource: emitters inside instanced objects are not supported (write the emitter out as a shape of its own)");
    if (t == "sphere") refuse(d.loc, obj + ": spheres inside instanced objects are not supported (a trianglemesh or plymesh is)");
  }
  if (t == "trianglemesh") return meshShape(d);
  if (t == "plymesh") return plyShape(d);
  if (t == "sphere") return sphere(d);
  if (t == "bilinearmesh") return bilinearShape(d);
  if (t == "disk") return disk(d);
  if (t == "loopsubdiv") return loopSubdiv(d);
  refuse(d.loc, "Shape '" + t + "' is not supported (supported: trianglemesh, plymesh, sphere, disk, bilinearmesh, loopsubdiv)");
}

// ---- camera, film, sampler, integrator, options ----

void Builder::cameraDirective(Directive& d) {
  if (d.strs[0] != "perspective") refuse(d.loc, "Camera '" + d.strs[0] + "' is not supported (only perspective)");
  M4 inv;
  if (!inverse(gs_.ctm, inv)) refuse(d.loc, "Camera: the camera transform is singular");
  cameraFromWorld_ = gs_.ctm;
  cameraLoc_ = d.loc;
  namedCoordSys_["camera"] = inv;
  haveCamera_ = true;
  fov_ = d.params.getFloat("fov", 90);
  if (!(fov_ > 0 && fov_ < 180)) refuse(d.params.find("fov")->loc, "parameter 'float fov': must be in (0, 180) degrees");
  if (d.params.getFloat("lensradius", 0) != 0) refuse(d.params.find("lensradius")->loc, "parameter 'float lensradius': depth of field is not supported");
  d.params.getFloat("focaldistance", 1e6);  // used only with a lens radius
  frameAspect_ = d.params.getFloat("frameaspectratio", 0);
  if (d.params.find("screenwindow")) refuse(d.params.find("screenwindow")->loc, "parameter 'screenwindow' is not supported");
  const double open = d.params.getFloat("shutteropen", 0), close = d.params.getFloat("shutterclose", 1);
  if (!(close >= open)) refuse(d.loc, "Camera: shutterclose before shutteropen");
  shutter_ = close - open;  // pbrt-v4's exposure time: a factor of the imaging ratio
  d.params.checkAllUsed("Camera 'perspective'");
}

void Builder::filmDirective(Directive& d) {
  const std::string& t = d.strs[0];
  if (t == "gbuffer") warn(d.loc, "Film 'gbuffer': only its RGB image is rendered");
  else if (t != "rgb") refuse(d.loc, "Film '" + t + "' is not supported (rgb, gbuffer)");
  xres_ = d.params.getInt("xresolution", 1280);
  yres_ = d.params.getInt("yresolution", 720);
  for (const char* r : {"xresolution", "yresolution"})
    if (const Param* p = d.params.find(r); p && !(p->nums[0] >= 1 && p->nums[0] <= (1 << 15)))
      refuse(p->loc, std::string("parameter 'integer ") + r + "': must be in [1, 32768]");
  if (d.params.find("filename")) warn(d.params.find("filename")->loc, "Film \"filename\" ignored (the output is render's -o)");
  d.params.getString("filename", "");
  const auto crop = d.params.getNums("cropwindow", {"float"}, 4);
  if (!crop.empty() && (crop[0] != 0 || crop[1] != 1 || crop[2] != 0 || crop[3] != 1))
    refuse(d.params.find("cropwindow")->loc, "parameter 'cropwindow' is not supported");
  if (d.params.find("pixelbounds")) refuse(d.params.find("pixelbounds")->loc, "parameter 'pixelbounds' is not supported");
  const double iso = d.params.getFloat("iso", 100);
  if (!(iso > 0)) refuse(d.params.find("iso")->loc, "parameter 'float iso': must be positive");
  imagingRatio_ = iso / 100;  // times the exposure time (Camera shutter) in finish()
  if (d.params.getFloat("whitebalance", 0) != 0) refuse(d.params.find("whitebalance")->loc, "parameter 'whitebalance' is not supported");
  if (d.params.getString("sensor", "cie1931") != "cie1931") refuse(d.params.find("sensor")->loc, "parameter 'sensor': only cie1931");
  if (std::isfinite(d.params.getFloat("maxcomponentvalue", INFINITY)))
    refuse(d.params.find("maxcomponentvalue")->loc, "parameter 'maxcomponentvalue' (sample clamping) is not supported");
  d.params.getFloat("diagonal", 35);   // sensor size: no effect on a perspective image
  d.params.getBool("savefp16", true);  // output precision: the EXR is float32
  d.params.getBool("writefp16", true);
  d.params.checkAllUsed("Film '" + t + "'");
}

void Builder::samplerDirective(Directive& d) {
  const std::string& t = d.strs[0];
  PathSamplerKind k = PathSamplerKind::SobolOwen;
  std::string how = "sobol-owen (nearest)";
  if (t == "independent") k = PathSamplerKind::Independent, how = "independent";
  else if (t == "zsobol") k = PathSamplerKind::ZSobol, how = "zsobol";
  else if (t == "sobol" || t == "paddedsobol") how = "sobol-owen";
  else if (t != "halton" && t != "pmj02bn" && t != "stratified") refuse(d.loc, "Sampler '" + t + "' is not known to pbrt-v4");
  int spp = d.params.getInt("pixelsamples", 16);
  if (t == "stratified") {
    spp = d.params.getInt("xsamples", 4) * d.params.getInt("ysamples", 4);
    d.params.getBool("jitter", true);
  }
  if (!(spp >= 1 && spp <= (1 << 24))) refuse(d.loc, "Sampler: pixel samples must be in [1, 2^24]");
  if (d.params.find("seed")) warn(d.params.find("seed")->loc, "Sampler \"seed\" ignored (render's --seed)");
  d.params.getInt("seed", 0);
  d.params.getString("randomization", "");
  d.params.checkAllUsed("Sampler '" + t + "'");
  s_.fileSettings.spp = spp;
  s_.fileSettings.pathSampler = k;
  summary_.push_back("sampler " + t + " -> " + how);
}

void Builder::integratorDirective(Directive& d) {
  const std::string& t = d.strs[0];
  const bool same = t == "path" || t == "volpath";
  if (!same && t != "bdpt" && t != "mlt" && t != "sppm" && t != "simplepath" && t != "lightpath" && t != "randomwalk" && t != "simplevolpath")
    refuse(d.loc, "Integrator '" + t + "' is not supported (its image differs from a path tracer's)");
  const int depth = d.params.getInt("maxdepth", 5);
  if (!(depth >= 0 && depth <= 1024)) refuse(d.params.find("maxdepth")->loc, "parameter 'integer maxdepth': must be in [0, 1024]");
  if (d.params.getBool("regularize", false)) refuse(d.params.find("regularize")->loc, "parameter 'regularize' is not supported");
  // pbrt-v4's light samplers are the renderer's light selections (--light-selection).
  const std::string ls = d.params.getString("lightsampler", "bvh");
  if (ls != "bvh" && ls != "power" && ls != "uniform")
    refuse(d.params.find("lightsampler")->loc, "parameter 'string lightsampler': '" + ls + "' (bvh, power, uniform)");
  s_.fileSettings.lightSelection = parseLightSelection(ls);
  // Parameters that change only the noise of an unbiased estimate.
  for (const char* p : {"samplelights", "samplebsdf", "visualizestrategies", "visualizeweights"}) d.params.getBool(p, false);
  for (const char* p : {"bootstrapsamples", "chains", "mutationsperpixel", "iterations", "photonsperiteration", "seed"})
    d.params.getInt(p, 0);
  for (const char* p : {"largestepprobability", "sigma", "radius"}) d.params.getFloat(p, 0);
  d.params.checkAllUsed("Integrator '" + t + "'");
  s_.fileSettings.maxDepth = depth;
  summary_.push_back("integrator " + t + (same ? "" : " -> path") + " (maxdepth " + std::to_string(depth) + ")");
  summary_.push_back("lightsampler " + ls + (d.params.find("lightsampler") ? "" : " (default)"));
}

void Builder::optionDirective(Directive& d) {
  const Param& p = d.params.params[0];
  p.used = true;
  const bool on = !p.bools.empty() && p.bools[0];
  if ((p.name == "disablepixeljitter" || p.name == "forcediffuse" || p.name == "disabletexturefiltering" ||
       p.name == "disablewavelengthjitter") && !on)
    return;
  if (p.name == "seed" || p.name == "wavefront" || p.name == "rendercoordsys" || p.name == "displacementedgescale" ||
      p.name == "msereferenceimage" || p.name == "msereferenceout" || p.name == "disabletexturefiltering" ||
      p.name == "disablewavelengthjitter")
    return warn(p.loc, "Option " + p.decl() + " ignored (no effect on the expected image here)");
  refuse(p.loc, "Option " + p.decl() + " is not supported");
}

// ---- the pixel filter ----

// pbrt-v4's filters (filters.h/.cpp): the 1-D factor of each separable filter.
double filter1D(const std::string& f, double x, double r, const ParamList& pl) {
  if (f == "gaussian") {
    const double s = pl.getFloat("sigma", 0.5);
    auto g = [&](double v) { return std::exp(-v * v / (2 * s * s)) / std::sqrt(2 * M_PI * s * s); };
    return std::max(0.0, g(x) - g(r));
  }
  if (f == "mitchell") {
    const double B = pl.getFloat("B", 1.0 / 3), C = pl.getFloat("C", 1.0 / 3), a = std::fabs(2 * x / r);
    if (a <= 1) return ((12 - 9 * B - 6 * C) * a * a * a + (-18 + 12 * B + 6 * C) * a * a + (6 - 2 * B)) / 6;
    if (a <= 2) return ((-B - 6 * C) * a * a * a + (6 * B + 30 * C) * a * a + (-12 * B - 48 * C) * a + (8 * B + 24 * C)) / 6;
    return 0;
  }
  // sinc: pbrt-v4's Lanczos-windowed sinc
  const double tau = pl.getFloat("tau", 3);
  auto sinc = [](double v) { return std::fabs(v) < 1e-5 ? 1.0 : std::sin(M_PI * v) / (M_PI * v); };
  return std::fabs(x) > r ? 0.0 : sinc(x) * sinc(x / tau);
}

PixelFilter makeFilter(const std::string& f, const ParamList& pl, const Loc& at, std::string& how) {
  PixelFilter pf;
  const double def = f == "box" ? 0.5 : f == "gaussian" ? 1.5 : f == "sinc" ? 4 : 2;
  if (f != "box" && f != "gaussian" && f != "triangle" && f != "mitchell" && f != "sinc")
    throw ParseError(at, "PixelFilter '" + f + "' is not known to pbrt-v4");
  const double rx = pl.getFloat("xradius", def), ry = pl.getFloat("yradius", def);
  if (!(rx > 0 && ry > 0 && rx <= 64 && ry <= 64)) throw ParseError(at, "PixelFilter: radii must be in (0, 64] pixels");
  pf.rx = float(rx), pf.ry = float(ry);
  pf.name = f;
  if (f == "box") {
    how = "box (exact)";
    return pf;
  }
  if (f == "triangle") {
    pf.kind = PixelFilter::Triangle;
    how = "triangle (exact)";
    return pf;
  }
  // pbrt-v4's FilterSampler: the filter tabulated at the centres of 32 cells per unit radius,
  // sampled piecewise constant; the filters are separable, so per axis.
  pf.kind = PixelFilter::Tabulated;
  for (int axis = 0; axis < 2; ++axis) {
    const double r = axis == 0 ? rx : ry;
    const int n = std::max(1, int(32 * r));
    std::vector<float>& cdf = axis == 0 ? pf.cdfX : pf.cdfY;
    std::vector<double> c(size_t(n) + 1, 0.0);
    for (int i = 0; i < n; ++i) c[size_t(i) + 1] = c[size_t(i)] + std::max(0.0, filter1D(f, -r + (i + 0.5) * 2 * r / n, r, pl));
    cdf.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) cdf[i] = c.back() > 0 ? float(c[i] / c.back()) : float(i) / float(n);
    cdf.back() = 1.0f;
  }
  how = f == "gaussian" ? "gaussian (exact: pbrt-v4's tabulated sampling)"
                        : f + " (approximated: its positive part, tabulated as pbrt-v4 samples it, weight 1)";
  return pf;
}

void Builder::finish() {
  if (object_ >= 0) refuse(objectLoc_, "ObjectBegin '" + s_.prototypes[size_t(object_)].name + "' without ObjectEnd");
  std::string how;
  const Loc& at = filterLoc_;
  s_.camera.filter = makeFilter(filterName_, filterParams_, at, how);
  filterParams_.checkAllUsed("PixelFilter '" + filterName_ + "'");
  summary_.push_back("filter " + how);
  M4 w;
  inverse(cameraFromWorld_, w);
  Camera& c = s_.camera;
  c.explicitAxes = true;
  c.fovShorterAxis = true;
  c.fovDeg = float(fov_);
  c.position = toV3(applyPoint(w, {0, 0, 0}));
  c.axisX = toV3(applyVector(w, {1, 0, 0}));
  c.axisY = toV3(applyVector(w, {0, 1, 0}));
  c.axisZ = toV3(applyVector(w, {0, 0, 1}));
  c.lookAt = c.position + c.axisZ;
  s_.width = xres_, s_.height = yres_;
  if (frameAspect_ != 0 && std::fabs(frameAspect_ - double(xres_) / yres_) > 1e-6 * frameAspect_)
    throw ParseError(cameraLoc_, "Camera \"frameaspectratio\" other than the film's is not supported");
  // The film's imaging ratio (exposure time x ISO / 100) scales every emitter: light transport is linear.
  const float k = float(shutter_ * imagingRatio_);
  if (k != 1) {
    for (Material& m : s_.materials) m.emission *= k;
    for (PointLight& p : s_.pointLights) p.intensity *= k;
    for (SpotLight& p : s_.spotLights) p.intensity *= k;
    for (DistantLight& p : s_.distantLights) p.radiance *= k;
    s_.envRadiance *= k;
    summary_.push_back("imaging ratio " + std::to_string(k));
  }
  if (!s_.fileSettings.spp) s_.fileSettings.spp = 16, s_.fileSettings.pathSampler = PathSamplerKind::ZSobol,
                            summary_.push_back("sampler zsobol (default)");
  if (!s_.fileSettings.maxDepth) s_.fileSettings.maxDepth = 5, summary_.push_back("integrator path (default, maxdepth 5)");
  if (!s_.fileSettings.lightSelection)
    s_.fileSettings.lightSelection = LightSelection::Bvh, summary_.push_back("lightsampler bvh (default)");
  std::string line = "pbrt-v4:";
  for (const std::string& x : summary_) line += " " + x + ";";
  line.pop_back();
  s_.fileSettings.summary = line;
}

}  // namespace

std::shared_ptr<Scene> loadPbrtScene(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  scene->path = path;
  Builder b(*scene, fs::path(path).parent_path().string());
  const std::string* lastFile = nullptr;
  parseFile(path, [&](Directive& d) {
    if (d.loc.file && d.loc.file.get() != lastFile) {  // the main file and every Include / Import
      lastFile = d.loc.file.get();
      if (std::find(scene->inputs.begin(), scene->inputs.end(), *lastFile) == scene->inputs.end())
        scene->inputs.push_back(*lastFile);
    }
    b.directive(d);
  });
  b.finish();
  scene->hash = "pbrt-v4";  // with the bytes of every file read (loadScene)
  return scene;
}

std::shared_ptr<Scene> loadPlyModel(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  scene->path = path;
  ply::PlyMesh m = ply::readPly(path);
  Mesh mesh;
  mesh.name = path;
  mesh.indices = ply::takeTriangles(m);
  mesh.positions = std::move(m.positions);
  mesh.normals = std::move(m.normals);
  Material grey;
  grey.name = "ply default diffuse";
  grey.set("diffuse", V3(0.5f));
  grey.finalize();
  scene->materials.push_back(grey);
  mesh.materials.assign(mesh.indices.size() / 3, 0);
  if (mesh.indices.empty()) throw std::runtime_error(path + ": PLY has no faces");
  scene->meshes.push_back(std::move(mesh));
  if (m.skippedFaces)
    scene->warnings.push_back(path + ": ignored " + std::to_string(m.skippedFaces) + " face(s) that are neither triangles nor quads");
  readers::frameBareModel(*scene);
  scene->inputs.push_back(path);
  scene->hash = "ply model";  // with the file's bytes (loadScene)
  return scene;
}

}  // namespace sph::render::pbrt

namespace sph::render::readers {

std::shared_ptr<Scene> readPbrtScene(const std::string& path) { return pbrt::loadPbrtScene(path); }

std::shared_ptr<Scene> readPlyScene(const std::string& path) {
  if (path.size() < 7 || path.compare(path.size() - 7, 7, ".ply.gz") != 0)
    if (std::filesystem::path(path).extension() != ".ply") throw std::runtime_error(path + ":0: a gzip file is read only as a PLY model (.ply.gz)");
  return pbrt::loadPlyModel(path);
}

}  // namespace sph::render::readers
