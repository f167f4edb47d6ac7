// JSON scene files (nlohmann-json), with errors that name file:line: nlohmann-json keeps no
// positions, so a walk of the text finds them (LineMap).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "renderer/readers/material_rules.h"
#include "renderer/readers/obj.h"
#include "renderer/readers/readers.h"
#include "renderer/readers/text_input.h"
#include "renderer/textures/checkerboard.h"
#include "renderer/textures/constant.h"
#include "renderer/textures/imagemap.h"
#include "renderer/textures/mix.h"
#include "renderer/textures/scale.h"

namespace sph::render::readers {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMaxJsonDepth = 64;  // the format itself needs 5 levels

// Before nlohmann-json sees the text: nesting depth (capped, so no recursion anywhere can run
// deep) and numbers a double cannot hold (nlohmann reports those without a position).
void prescanJson(const std::string& file, const std::string& t) {
  int depth = 0, line = 1;
  for (size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      for (++i; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\') ++i;
        else if (t[i] == '\n') ++line;
      }
    } else if (c == '{' || c == '[') {
      if (++depth > kMaxJsonDepth)
        failAt(file, line, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels (the limit)");
    } else if (c == '}' || c == ']') {
      --depth;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      size_t j = i;
      while (j < t.size() && std::strchr("+-.eE0123456789", t[j]) && t[j] != '\0') ++j;
      const std::string tok = t.substr(i, j - i);
      if (std::isinf(std::strtod(tok.c_str(), nullptr)))
        failAt(file, line, "number " + shown(tok) + " is too large for a double");
      i = j - 1;
    }
  }
}

// Positions of JSON values: nlohmann-json keeps none, so this walks the (already validated) text
// iteratively — memory is the current path, never the document — and reports where the value at
// a JSON pointer ("/materials/white/diffuse", keys unescaped) starts (for a member: its key's
// line). A pointer that does not exist reports its deepest existing ancestor. The constructor's
// walk also finds duplicate keys (nlohmann-json would silently keep the last).
class LineMap {
 public:
  LineMap(std::string file, const std::string& text) : file_(std::move(file)), t_(text) {
    walk(true, [](const std::string&, int) { return false; });
  }
  int line(const std::string& ptr) const {
    int best = 1;
    walk(false, [&](const std::string& p, int ln) {
      if (p == ptr) {
        best = ln;
        return true;
      }
      if (ptr.size() > p.size() && ptr.compare(0, p.size(), p) == 0 && ptr[p.size()] == '/') best = ln;
      return false;
    });
    return best;
  }

 private:
  std::string file_;
  const std::string& t_;

  // JSON string at t_[i] (the opening quote), decoded; i ends after the closing quote.
  std::string str(size_t& i) const {
    std::string out;
    auto hex4 = [&](size_t at) {
      unsigned v = 0;
      for (size_t k = at; k < at + 4 && k < t_.size(); ++k) {
        const char h = t_[k];
        v = v * 16 + unsigned(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
      }
      return v;
    };
    auto utf8 = [&](unsigned cp) {
      if (cp < 0x80) {
        out += char(cp);
      } else if (cp < 0x800) {
        out += char(0xc0 | (cp >> 6)), out += char(0x80 | (cp & 0x3f));
      } else if (cp < 0x10000) {
        out += char(0xe0 | (cp >> 12)), out += char(0x80 | ((cp >> 6) & 0x3f)), out += char(0x80 | (cp & 0x3f));
      } else {
        out += char(0xf0 | (cp >> 18)), out += char(0x80 | ((cp >> 12) & 0x3f));
        out += char(0x80 | ((cp >> 6) & 0x3f)), out += char(0x80 | (cp & 0x3f));
      }
    };
    ++i;
    while (i < t_.size() && t_[i] != '"') {
      if (t_[i] != '\\') {
        out += t_[i++];
        continue;
      }
      const char e = i + 1 < t_.size() ? t_[i + 1] : '\\';
      i += 2;
      if (e == 'u') {
        unsigned cp = hex4(i);
        i += 4;
        if (cp >= 0xd800 && cp < 0xdc00 && i + 6 <= t_.size() && t_[i] == '\\' && t_[i + 1] == 'u') {
          cp = 0x10000 + ((cp - 0xd800) << 10) + (hex4(i + 2) - 0xdc00);
          i += 6;
        }
        utf8(cp);
      } else {
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e == 'r' ? '\r' : e == 'b' ? '\b' : e == 'f' ? '\f' : e;
      }
    }
    ++i;
    return out;
  }

  // Calls visit(pointer, line) for every value in document order; stops when it returns true.
  template <class Visit>
  void walk(bool checkDuplicates, Visit visit) const {
    struct Frame {
      bool object;
      size_t ptrLen;
      long index = 0;
      std::map<std::string, int> keys;  // key -> line (duplicate check only)
    };
    std::vector<Frame> stack;
    std::string ptr;
    size_t i = 0;
    int line = 1;
    auto ws = [&] {
      while (i < t_.size() && std::isspace(static_cast<unsigned char>(t_[i]))) {
        if (t_[i] == '\n') ++line;
        ++i;
      }
    };
    ws();
    if (visit(ptr, line)) return;
    bool needValue = true;
    while (true) {
      if (needValue) {
        ws();
        if (i >= t_.size()) return;
        const char c = t_[i];
        if (c == '{' || c == '[') {
          stack.push_back({c == '{', ptr.size(), 0, {}});
          ++i;
        } else if (c == '"') {
          (void)str(i);
        } else {
          while (i < t_.size() && !std::strchr(",}] \t\r\n", t_[i])) ++i;
        }
        needValue = false;
      }
      if (stack.empty()) return;
      Frame& f = stack.back();
      ws();
      if (i >= t_.size()) return;
      const char c = t_[i];
      if (c == ',') {
        ++i;
        continue;
      }
      if (c == '}' || c == ']') {
        ++i;
        ptr.resize(f.ptrLen);
        stack.pop_back();
        continue;
      }
      ptr.resize(f.ptrLen);
      int at = line;
      if (f.object) {
        const std::string key = str(i);
        ws();
        ++i;  // ':'
        if (checkDuplicates) {
          auto [it, fresh] = f.keys.emplace(key, at);
          if (!fresh)
            failAt(file_, at, "duplicate key " + shown(key) + " (first at line " + std::to_string(it->second) + ")");
        }
        ptr += '/';
        ptr += key;
      } else {
        ws();
        at = line;
        ptr += '/';
        ptr += std::to_string(f.index++);
      }
      if (visit(ptr, at)) return;
      needValue = true;
    }
  }
};

// "/materials/white/diffuse/0" -> "'materials/white/diffuse/0'": the key a message names.
std::string keyOf(const std::string& ptr) { return shown(ptr.empty() ? std::string("(root)") : ptr.substr(1)); }

class JsonCtx {
 public:
  JsonCtx(std::string file, const LineMap& lines) : file_(std::move(file)), lines_(lines) {}
  [[noreturn]] void fail(const std::string& ptr, const std::string& msg) const {
    failAt(file_, lines_.line(ptr), msg);
  }
  void allowKeys(const json& j, const std::string& ptr, std::initializer_list<const char*> keys,
                 const char* what) const {
    allowKeys(j, ptr, std::vector<const char*>(keys), what);
  }
  void allowKeys(const json& j, const std::string& ptr, const std::vector<const char*>& keys, const char* what) const {
    if (!j.is_object()) fail(ptr, std::string(what) + " must be an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool ok = false;
      for (const char* k : keys) ok |= it.key() == k;
      if (!ok) fail(ptr + "/" + it.key(), "unknown " + std::string(what) + " parameter " + shown(it.key()) + " (valid: " + validKeys(keys, it.key()) + ")");
    }
  }
  // The keys to suggest for `given`: dotted keys ("conductor.eta") are shown as their prefix
  // ("conductor.*") unless `given` has that prefix, which keeps the list short.
  static std::string validKeys(const std::vector<const char*>& keys, const std::string& given) {
    std::string valid;
    std::set<std::string> prefixes;
    for (const std::string k : keys) {
      const size_t dot = k.find('.');
      const std::string prefix = dot == std::string::npos ? "" : k.substr(0, dot + 1);
      std::string shownKey = k;
      if (!prefix.empty() && given.compare(0, prefix.size(), prefix) != 0) {
        if (!prefixes.insert(prefix).second) continue;
        shownKey = prefix + "*";
      }
      valid += (valid.empty() ? "" : ", ") + shownKey;
    }
    return valid;
  }
  float num(const json& j, const std::string& ptr, float lo = -INFINITY, float hi = INFINITY) const {
    if (!j.is_number()) fail(ptr, keyOf(ptr) + ": expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || !std::isfinite(float(v)))
      fail(ptr, keyOf(ptr) + ": " + fmtNum(v) + " is not finite as a 32-bit float (the renderer's type)");
    if (float(v) < lo || float(v) > hi)
      fail(ptr, keyOf(ptr) + ": " + fmtNum(v) + " is out of range [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
    return float(v);
  }
  int integer(const json& j, const std::string& ptr, int lo, int hi) const {
    if (!j.is_number_integer()) fail(ptr, keyOf(ptr) + ": expected an integer");
    if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(INT64_MAX))
      fail(ptr, keyOf(ptr) + ": out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const auto v = j.get<int64_t>();
    if (v < lo || v > hi)
      fail(ptr, keyOf(ptr) + ": " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(v);
  }
  V3 vec(const json& j, const std::string& ptr, float lo = -INFINITY, float hi = INFINITY) const {
    if (j.is_number()) {  // a single number means a grey colour / uniform vector
      const float v = num(j, ptr, lo, hi);
      return V3(v);
    }
    if (!j.is_array() || j.size() != 3) fail(ptr, keyOf(ptr) + ": expected an array of 3 numbers");
    return {num(j[0], ptr + "/0", lo, hi), num(j[1], ptr + "/1", lo, hi), num(j[2], ptr + "/2", lo, hi)};
  }
  std::string string(const json& j, const std::string& ptr) const {
    if (!j.is_string()) fail(ptr, keyOf(ptr) + ": expected a string");
    return j.get<std::string>();
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  const LineMap& lines_;
};

// ---------------------------------------------------------------- JSON

// The material keys: the parameter keys of the lobe tables (renderer/lobes/), then "emission".
const std::vector<const char*>& materialKeys() {
  static const std::vector<const char*> keys = [] {
    std::vector<const char*> out;
    for (const ParamKey& k : paramKeys()) out.push_back(k.key);
    out.push_back("emission");
    return out;
  }();
  return keys;
}

// Where texture files are read from (relative to the scene file) and recorded.
struct TextureFiles {
  fs::path dir;
  Scene& scene;
};

template <class T>
tex::TexturePtr<T> parseTexture(const JsonCtx& c, const json& j, const std::string& ptr, const TextureFiles& files, float lo,
                                float hi, int depth);

// A texture's value parameter (tex1, tex2, tex, scale, amount): a value or a texture object.
template <class T>
tex::TexturePtr<T> textureValue(const JsonCtx& c, const json& t, const char* key, T def, const std::string& ptr,
                                const TextureFiles& files, float lo, float hi, int depth) {
  if (!t.contains(key)) return std::make_shared<tex::ConstantTexture<T>>(def);
  const json& v = t[key];
  const std::string kp = ptr + "/" + key;
  if (v.is_object()) return parseTexture<T>(c, v, kp, files, lo, hi, depth + 1);
  if constexpr (std::is_same_v<T, V3>) return std::make_shared<tex::ConstantTexture<V3>>(c.vec(v, kp, lo, hi));
  else return std::make_shared<tex::ConstantTexture<float>>(c.num(v, kp, lo, hi));
}

// A texture object (docs/renderer.md, "Textures"): {"texture": "imagemap" | "checkerboard" |
// "scale" | "mix", ...} with pbrt-v4's parameters and defaults.
template <class T>
tex::TexturePtr<T> parseTexture(const JsonCtx& c, const json& t, const std::string& ptr, const TextureFiles& files, float lo,
                                float hi, int depth) {
  if (depth > 8) c.fail(ptr, keyOf(ptr) + ": textures nested more than 8 deep");
  if (!t.contains("texture")) c.fail(ptr, keyOf(ptr) + ": a texture object needs 'texture' (imagemap, checkerboard, scale, mix)");
  const std::string kind = c.string(t["texture"], ptr + "/texture");
  tex::UvMapping map;
  auto mapping = [&] {
    if (t.contains("uscale")) map.su = c.num(t["uscale"], ptr + "/uscale");
    if (t.contains("vscale")) map.sv = c.num(t["vscale"], ptr + "/vscale");
    if (t.contains("udelta")) map.du = c.num(t["udelta"], ptr + "/udelta");
    if (t.contains("vdelta")) map.dv = c.num(t["vdelta"], ptr + "/vdelta");
  };
  if (kind == "imagemap") {
    c.allowKeys(t, ptr, {"texture", "file", "filter", "wrap", "encoding", "scale", "invert", "uscale", "vscale", "udelta", "vdelta"}, "imagemap texture");
    if (!t.contains("file")) c.fail(ptr, keyOf(ptr) + ": an imagemap needs 'file'");
    mapping();
    tex::ImageMapOptions o;
    o.mapping = map;
    const fs::path file = files.dir / c.string(t["file"], ptr + "/file");
    auto parsed = [&](const char* key, const char* def, auto parse) {
      const std::string v = t.contains(key) ? c.string(t[key], ptr + "/" + key) : def;
      try {
        return parse(v);
      } catch (const std::invalid_argument& e) {
        c.fail(ptr + "/" + key, keyOf(ptr + "/" + key) + ": " + e.what());
      }
    };
    o.filter = parsed("filter", "bilinear", tex::parseImageFilter);
    o.wrap = parsed("wrap", "repeat", tex::parseWrapMode);
    const bool png = file.extension() == ".png" || file.extension() == ".PNG";
    const tex::ImageEncoding enc = parsed("encoding", png ? "sRGB" : "linear", tex::parseImageEncoding);
    if (t.contains("scale")) o.scale = c.num(t["scale"], ptr + "/scale");
    if (t.contains("invert")) {
      if (!t["invert"].is_boolean()) c.fail(ptr + "/invert", keyOf(ptr + "/invert") + ": expected true or false");
      o.invert = t["invert"].get<bool>();
    }
    std::shared_ptr<const tex::TexelImage> img;
    try {
      img = tex::loadTexelImage(file.string(), enc);
    } catch (const std::exception& e) {
      c.fail(ptr + "/file", keyOf(ptr + "/file") + ": " + e.what());
    }
    files.scene.inputs.push_back(file.string());
    return std::make_shared<tex::ImageTexture<T>>(img, o);
  }
  if (kind == "checkerboard") {
    c.allowKeys(t, ptr, {"texture", "tex1", "tex2", "uscale", "vscale", "udelta", "vdelta"}, "checkerboard texture");
    mapping();
    return std::make_shared<tex::CheckerboardTexture<T>>(map, textureValue<T>(c, t, "tex1", T(1.0f), ptr, files, lo, hi, depth),
                                                         textureValue<T>(c, t, "tex2", T(0.0f), ptr, files, lo, hi, depth));
  }
  const float inf = INFINITY;
  if (kind == "scale") {
    c.allowKeys(t, ptr, {"texture", "tex", "scale"}, "scale texture");
    return std::make_shared<tex::ScaleTexture<T>>(textureValue<T>(c, t, "tex", T(1.0f), ptr, files, lo, inf, depth),
                                                  textureValue<float>(c, t, "scale", 1.0f, ptr, files, -inf, inf, depth));
  }
  if (kind == "mix") {
    c.allowKeys(t, ptr, {"texture", "tex1", "tex2", "amount"}, "mix texture");
    return std::make_shared<tex::MixTexture<T>>(textureValue<T>(c, t, "tex1", T(0.0f), ptr, files, lo, hi, depth),
                                                textureValue<T>(c, t, "tex2", T(1.0f), ptr, files, lo, hi, depth),
                                                textureValue<float>(c, t, "amount", 0.5f, ptr, files, 0, 1, depth));
  }
  c.fail(ptr + "/texture", keyOf(ptr + "/texture") + ": unknown texture " + shown(kind) + " (valid: imagemap, checkerboard, scale, mix)");
}

Material parseMaterial(const JsonCtx& c, const json& j, const std::string& ptr, const std::string& name, const TextureFiles& files) {
  c.allowKeys(j, ptr, materialKeys(), "material");
  Material m;
  m.name = name;
  for (const ParamKey& k : paramKeys()) {
    if (!j.contains(k.key)) continue;
    const std::string kp = ptr + "/" + k.key;
    if (j[k.key].is_object()) {  // a texture; its values are clamped to [lo, hi] where evaluated
      if (k.colour) m.bind(k.key, parseTexture<V3>(c, j[k.key], kp, files, -INFINITY, INFINITY, 0));
      else m.bind(k.key, parseTexture<float>(c, j[k.key], kp, files, -INFINITY, INFINITY, 0));
    } else if (k.colour) {
      m.set(k.key, c.vec(j[k.key], kp, k.lo, k.hi));
    } else {
      m.set(k.key, c.num(j[k.key], kp, k.lo, k.hi));
    }
  }
  if (j.contains("emission")) m.emission = c.vec(j["emission"], ptr + "/emission", 0, kMaxEmitted);
  const FieldFail fail = [&](std::string_view key, const std::string& msg) {
    const std::string kp = key.empty() ? ptr : ptr + "/" + std::string(key);
    c.fail(kp, (key.empty() ? "material " + shown(name) + " " : keyOf(kp) + ": ") + msg);
  };
  checkRequests(m, [&](std::string_view key) { return j.contains(std::string(key)); }, [&](std::string_view key, const std::string& msg) {
    c.fail(ptr + "/" + std::string(key), msg);
  });
  m.finalize();
  checkMaterial(m, fail);
  return m;
}

void parseCamera(const JsonCtx& c, const json& j, const std::string& ptr, Camera& cam) {
  c.allowKeys(j, ptr, {"position", "look_at", "up", "fov"}, "camera");
  if (j.contains("position")) cam.position = c.vec(j["position"], ptr + "/position");
  if (j.contains("look_at")) cam.lookAt = c.vec(j["look_at"], ptr + "/look_at");
  if (j.contains("up")) cam.up = c.vec(j["up"], ptr + "/up");
  if (j.contains("fov")) cam.fovDeg = c.num(j["fov"], ptr + "/fov", 0.01f, 179);
  const V3 f = cam.lookAt - cam.position;
  if (!(length(f) > 0)) c.fail(ptr, "camera position equals look_at");
  if (!(length(cross(f, cam.up)) > 1e-6f * length(f) * length(cam.up))) c.fail(ptr + "/up", "camera up is parallel to the view direction");
}

// The parsed document; syntax errors name the line and quote at most 40 bytes of the token.
json parseDocument(const std::string& path, const std::string& text) {
  prescanJson(path, text);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Byte offset -> line.
    const size_t at = std::min<size_t>(e.byte, text.size());
    const int line = 1 + int(std::count(text.begin(), text.begin() + long(at == 0 ? 0 : at - 1), '\n'));
    std::string what = e.what();
    const auto pos = what.find("syntax error");
    what = pos == std::string::npos ? what : what.substr(pos);
    // nlohmann quotes the whole token it was reading (unbounded, raw bytes): shorten it.
    const std::string mark = "; last read: '";
    if (const size_t lr = what.find(mark); lr != std::string::npos) {
      const size_t end = what.rfind('\'');
      const size_t from = lr + mark.size();
      what = what.substr(0, lr) + "; last read: " + shown(what.substr(from, end > from ? end - from : 0));
    }
    failAt(path, line, "JSON " + what);
  } catch (const json::exception& e) {
    failFile(path, std::string("JSON: ") + e.what());
  }
}

// The scene's parts after the camera: materials, then what refers to them by name.
// The digest of a binary input's bytes (an image the loader has already decoded, so its size is
// known to be bounded), read in chunks.
uint64_t hashFile(uint64_t h, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) failFile(path, "cannot open");
  std::string chunk(size_t(1) << 20, '\0');
  uint64_t part = 0;
  while (in) {
    in.read(chunk.data(), std::streamsize(chunk.size()));
    const auto n = in.gcount();
    if (n <= 0) break;
    part = hashBytes(part, chunk.substr(0, size_t(n)));
  }
  return hashBytes(h, std::to_string(part));  // folds the chunks' digest like one more input
}


// {"type": "environment", "radiance": RGB} or {"type": "environment", "image": FILE, "mapping":
// "equal-area" | "latlong" | "mitsuba-latlong", "to_world": 3x3 or 4x4 rows (rotation part)}, both with optional
// "scale" (number or RGB) and "illuminance" (pbrt-v4: scaled to give this illuminance to a
// surface facing the map's up axis). docs/renderer.md, "Environment lights".
void loadEnvironment(const JsonCtx& c, const json& l, const std::string& ptr, const fs::path& dir, Scene& s, uint64_t& hash) {
  c.allowKeys(l, ptr, {"type", "radiance", "image", "mapping", "scale", "illuminance", "to_world"}, "environment light");
  if (l.contains("radiance") == l.contains("image")) c.fail(ptr, "an environment light needs either 'radiance' or 'image'");
  V3 scale(1.0f);
  if (l.contains("scale")) scale = c.vec(l["scale"], ptr + "/scale", 0, kMaxEmitted);
  const float illuminance = l.contains("illuminance") ? c.num(l["illuminance"], ptr + "/illuminance", 1e-30f, kMaxEmitted) : 0;
  s.hasEnv = true;
  if (l.contains("radiance")) {
    for (const char* k : {"mapping", "to_world"})
      if (l.contains(k)) c.fail(ptr + "/" + k, std::string("'") + k + "' applies to an image environment only");
    s.envRadiance = c.vec(l["radiance"], ptr + "/radiance", 0, kMaxEmitted) * scale;
    if (illuminance > 0) {
      const float lum = luminance(s.envRadiance);
      if (!(lum > 0)) c.fail(ptr + "/illuminance", "'illuminance' needs a radiance of non-zero luminance");
      s.envRadiance *= illuminance / (kPi * lum);  // a constant L gives E = pi L on any surface
    }
    return;
  }
  if (!l.contains("mapping")) c.fail(ptr, "an image environment needs 'mapping' (equal-area | latlong | mitsuba-latlong)");
  EnvMapping mapping;
  try {
    mapping = parseEnvMapping(c.string(l["mapping"], ptr + "/mapping"));
  } catch (const std::invalid_argument& e) {
    c.fail(ptr + "/mapping", e.what());
  }
  Frame toWorld;
  toWorld.t = {1, 0, 0}, toWorld.b = {0, 1, 0}, toWorld.n = {0, 0, 1};
  if (l.contains("to_world")) {
    const json& m = l["to_world"];
    const std::string mp = ptr + "/to_world";
    if (!m.is_array() || (m.size() != 3 && m.size() != 4)) c.fail(mp, "'to_world' must be 3 or 4 rows of a matrix");
    float r[3][3];
    for (size_t i = 0; i < 3; ++i) {
      const std::string rp = mp + "/" + std::to_string(i);
      if (!m[i].is_array() || m[i].size() != m.size()) c.fail(rp, "expected a row of " + std::to_string(m.size()) + " numbers");
      for (size_t j = 0; j < 3; ++j) r[i][j] = c.num(m[i][j], rp + "/" + std::to_string(j));
    }
    toWorld.t = {r[0][0], r[1][0], r[2][0]}, toWorld.b = {r[0][1], r[1][1], r[2][1]}, toWorld.n = {r[0][2], r[1][2], r[2][2]};
    const V3 cols[3] = {toWorld.t, toWorld.b, toWorld.n};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (std::fabs(dot(cols[i], cols[j]) - (i == j ? 1.0f : 0.0f)) > 1e-4f)
          c.fail(mp, "'to_world' must be a rotation (orthonormal 3x3 part; an environment is not scaled or sheared)");
  }
  const std::string f = c.string(l["image"], ptr + "/image");
  const fs::path fp = fs::path(f).is_absolute() ? fs::path(f) : dir / f;
  std::shared_ptr<EnvironmentMap> map;
  try {
    map = std::make_shared<EnvironmentMap>(image::readLinearImage(fp.string(), kMaxEnvironmentPixels), mapping, toWorld);
  } catch (const std::exception& e) {
    c.fail(ptr + "/image", e.what());
  }
  hash = hashFile(hash, fp.string());
  s.inputs.push_back(fp.string());
  float gain = 1;
  if (illuminance > 0) {
    const double e = map->upIlluminance();
    if (!(e > 0)) c.fail(ptr + "/illuminance", "'illuminance' needs a map that lights its upper hemisphere");
    gain = float(illuminance / e);
  }
  s.envRadiance = scale * gain;
  s.envMap = std::move(map);
}

class SceneParser {
 public:
  SceneParser(const JsonCtx& c, Scene& s, uint64_t& hash) : c_(c), s_(s), hash_(hash) {}

  void materials(const json& mats, const fs::path& dir) {
    if (!mats.is_object()) c_.fail("/materials", "'materials' must be an object of name -> material");
    const TextureFiles files{dir, s_};
    for (auto it = mats.begin(); it != mats.end(); ++it) {
      matIds_[it.key()] = int(s_.materials.size());
      s_.materials.push_back(parseMaterial(c_, it.value(), "/materials/" + it.key(), it.key(), files));
    }
  }

  void meshes(const json& meshes, const fs::path& dir) {
    if (!meshes.is_array()) c_.fail("/meshes", "'meshes' must be an array");
    for (size_t i = 0; i < meshes.size(); ++i) mesh(meshes[i], "/meshes/" + std::to_string(i), i, dir);
  }

  // Named sets of meshes (entries as in 'meshes', in the prototype's own space) for 'instances'.
  void prototypes(const json& ps, const fs::path& dir) {
    if (!ps.is_object()) c_.fail("/prototypes", "'prototypes' must be an object of name -> {\"meshes\": [...]}");
    for (auto it = ps.begin(); it != ps.end(); ++it) {
      const std::string ptr = "/prototypes/" + it.key();
      c_.allowKeys(it.value(), ptr, {"meshes"}, "prototype");
      if (!it.value().contains("meshes") || !it.value()["meshes"].is_array())
        c_.fail(ptr, "a prototype needs 'meshes' (an array of meshes)");
      const json& ms = it.value()["meshes"];
      const size_t first = s_.meshes.size();
      for (size_t i = 0; i < ms.size(); ++i) mesh(ms[i], ptr + "/meshes/" + std::to_string(i), i, dir);
      Prototype pr;
      pr.name = it.key();
      for (size_t i = first; i < s_.meshes.size(); ++i) {
        for (uint32_t m : s_.meshes[i].materials)
          if (s_.materials[m].emissive())
            c_.fail(ptr + "/meshes/" + std::to_string(i - first),
                    "material " + shown(s_.materials[m].name) +
                        " emits: emitters inside prototypes are not supported (light sampling sees only the scene's own "
                        "meshes and spheres)");
        pr.meshes.push_back(std::move(s_.meshes[i]));
      }
      s_.meshes.resize(first);
      prototypeIds_[it.key()] = uint32_t(s_.prototypes.size());
      s_.prototypes.push_back(std::move(pr));
    }
  }

  // Placements of prototypes: p -> T R S p (translate, rotate [degrees, axis], scale: a number or
  // per axis), or a 'matrix' of 3 rows [a b c t].
  void instances(const json& is) {
    if (!is.is_array()) c_.fail("/instances", "'instances' must be an array");
    s_.instances.reserve(is.size());
    for (size_t i = 0; i < is.size(); ++i) s_.instances.push_back(instance(is[i], "/instances/" + std::to_string(i)));
  }

  void spheres(const json& sp) {
    if (!sp.is_array()) c_.fail("/spheres", "'spheres' must be an array");
    for (size_t i = 0; i < sp.size(); ++i) {
      const std::string ptr = "/spheres/" + std::to_string(i);
      c_.allowKeys(sp[i], ptr, {"center", "radius", "material"}, "sphere");
      Sphere sph;
      if (!sp[i].contains("center") || !sp[i].contains("radius") || !sp[i].contains("material"))
        c_.fail(ptr, "a sphere needs 'center', 'radius' and 'material'");
      sph.center = c_.vec(sp[i]["center"], ptr + "/center");
      sph.radius = c_.num(sp[i]["radius"], ptr + "/radius", 1e-30f);
      sph.material = uint32_t(matRef(sp[i]["material"], ptr + "/material"));
      s_.spheres.push_back(sph);
    }
  }

  // pbrt-v4's spot and distant lights: a direction from -> to, a spot's cone in degrees.
  void spotOrDistant(const json& l, const std::string& ptr, bool spot) {
    if (spot) c_.allowKeys(l, ptr, {"type", "from", "to", "intensity", "coneangle", "conedelta"}, "spot light");
    else c_.allowKeys(l, ptr, {"type", "from", "to", "radiance"}, "distant light");
    const std::string power = spot ? "intensity" : "radiance";
    if (!l.contains("from") || !l.contains("to") || !l.contains(power))
      c_.fail(ptr, std::string("a ") + (spot ? "spot" : "distant") + " light needs 'from', 'to' and '" + power + "'");
    const V3 from = c_.vec(l["from"], ptr + "/from"), to = c_.vec(l["to"], ptr + "/to");
    if (!(length(to - from) > 0) || !std::isfinite(length(to - from)))
      c_.fail(ptr + "/to", "'to' must differ from 'from' (they give the light's direction)");
    const V3 e = c_.vec(l[power], ptr + "/" + power, 0, kMaxEmitted);
    if (!spot) {
      s_.distantLights.push_back(makeDistantLight(from, to, e));
      return;
    }
    // pbrt-v4's defaults: a 30 degree cone whose last 5 degrees fade out.
    const float angle = l.contains("coneangle") ? c_.num(l["coneangle"], ptr + "/coneangle", 1e-3f, 180) : 30;
    const float delta = l.contains("conedelta") ? c_.num(l["conedelta"], ptr + "/conedelta", 0, angle) : std::min(5.0f, angle);
    s_.spotLights.push_back(makeSpotLight(from, to, e, angle, delta));
  }

  void lights(const json& ls, const fs::path& dir) {
    if (!ls.is_array()) c_.fail("/lights", "'lights' must be an array");
    for (size_t i = 0; i < ls.size(); ++i) {
      const std::string ptr = "/lights/" + std::to_string(i);
      const json& l = ls[i];
      if (!l.is_object() || !l.contains("type")) c_.fail(ptr, "a light needs a 'type' (point | spot | distant | environment)");
      const std::string type = c_.string(l["type"], ptr + "/type");
      if (type == "point") {
        c_.allowKeys(l, ptr, {"type", "position", "intensity"}, "point light");
        if (!l.contains("position") || !l.contains("intensity")) c_.fail(ptr, "a point light needs 'position' and 'intensity'");
        s_.pointLights.push_back({c_.vec(l["position"], ptr + "/position"), c_.vec(l["intensity"], ptr + "/intensity", 0, kMaxEmitted)});
      } else if (type == "spot" || type == "distant") {
        spotOrDistant(l, ptr, type == "spot");
      } else if (type == "environment") {
        if (s_.hasEnv) c_.fail(ptr, "only one environment light is supported");
        loadEnvironment(c_, l, ptr, dir, s_, hash_);
      } else {
        c_.fail(ptr + "/type", "unknown light type " + shown(type) + " (valid: point, spot, distant, environment; area lights are emissive materials)");
      }
    }
  }

 private:
  const JsonCtx& c_;
  Scene& s_;
  uint64_t& hash_;
  std::map<std::string, int> matIds_;
  std::map<std::string, uint32_t> prototypeIds_;

  Instance instance(const json& j, const std::string& ptr) const {
    c_.allowKeys(j, ptr, {"prototype", "matrix", "translate", "rotate", "scale"}, "instance");
    if (!j.contains("prototype")) c_.fail(ptr, "an instance needs a 'prototype'");
    const std::string name = c_.string(j["prototype"], ptr + "/prototype");
    const auto it = prototypeIds_.find(name);
    if (it == prototypeIds_.end()) c_.fail(ptr + "/prototype", "unknown prototype " + shown(name));
    Instance in;
    in.prototype = it->second;
    if (j.contains("matrix")) {
      if (j.contains("translate") || j.contains("rotate") || j.contains("scale"))
        c_.fail(ptr, "an instance has either a 'matrix' or 'translate'/'rotate'/'scale'");
      const json& m = j["matrix"];
      if (!m.is_array() || m.size() != 3) c_.fail(ptr + "/matrix", "'matrix' must be 3 rows of 4 numbers [a, b, c, t]");
      for (int r = 0; r < 3; ++r) {
        const std::string rp = ptr + "/matrix/" + std::to_string(r);
        if (!m[size_t(r)].is_array() || m[size_t(r)].size() != 4) c_.fail(rp, "expected a row of 4 numbers");
        for (int k = 0; k < 4; ++k) in.xfm[r][k] = c_.num(m[size_t(r)][size_t(k)], rp + "/" + std::to_string(k));
      }
      return in;
    }
    const V3 sc = j.contains("scale") ? c_.vec(j["scale"], ptr + "/scale") : V3(1.0f);
    double rot[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    if (j.contains("rotate")) rotation(j["rotate"], ptr + "/rotate", rot);
    const V3 t = j.contains("translate") ? c_.vec(j["translate"], ptr + "/translate") : V3(0.0f);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) in.xfm[r][k] = float(rot[r][k] * double(sc[k]));
      in.xfm[r][3] = t[r];
    }
    return in;
  }

  // [degrees, x, y, z]: Rodrigues' rotation about the (normalised) axis.
  void rotation(const json& j, const std::string& ptr, double r[3][3]) const {
    if (!j.is_array() || j.size() != 4) c_.fail(ptr, "'rotate' must be [degrees, x, y, z] (an angle and an axis)");
    const double deg = c_.num(j[0], ptr + "/0");
    double a[3] = {c_.num(j[1], ptr + "/1"), c_.num(j[2], ptr + "/2"), c_.num(j[3], ptr + "/3")};
    const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(len > 0) || !std::isfinite(len)) c_.fail(ptr, "'rotate': the axis must be a non-zero vector");
    for (double& x : a) x /= len;
    const double th = deg * M_PI / 180, c = std::cos(th), s = std::sin(th);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) r[i][k] = (i == k ? c : 0) + (1 - c) * a[i] * a[k];
    r[0][1] -= s * a[2], r[0][2] += s * a[1], r[1][0] += s * a[2], r[1][2] -= s * a[0], r[2][0] -= s * a[1], r[2][1] += s * a[0];
  }

  int matRef(const json& j, const std::string& ptr) const {
    const std::string name = c_.string(j, ptr);
    auto it = matIds_.find(name);
    if (it == matIds_.end()) c_.fail(ptr, "unknown material " + shown(name));
    return it->second;
  }

  void mesh(const json& m, const std::string& ptr, size_t i, const fs::path& dir) {
    c_.allowKeys(m, ptr, {"file", "material", "overrides", "scale", "translate", "vertices", "triangles", "uv", "name"}, "mesh");
    ObjOptions opt;
    if (m.contains("scale")) opt.xf.scale = c_.num(m["scale"], ptr + "/scale", 1e-30f);
    if (m.contains("translate")) opt.xf.translate = c_.vec(m["translate"], ptr + "/translate");
    opt.overrideAll = m.contains("material") ? matRef(m["material"], ptr + "/material") : -1;
    if (m.contains("overrides")) {
      const json& o = m["overrides"];
      if (!o.is_object()) c_.fail(ptr + "/overrides", "'overrides' must map MTL material names to scene materials");
      for (auto it = o.begin(); it != o.end(); ++it) opt.overrides[it.key()] = matRef(it.value(), ptr + "/overrides/" + it.key());
    }
    if (m.contains("file")) {
      if (m.contains("vertices") || m.contains("triangles")) c_.fail(ptr, "a mesh has either 'file' or inline 'vertices'/'triangles'");
      const std::string f = c_.string(m["file"], ptr + "/file");
      const fs::path fp = fs::path(f).is_absolute() ? fs::path(f) : dir / f;
      opt.failRead = [&](const std::string& why) { c_.fail(ptr + "/file", "mesh file: " + why); };
      opt.failOverride = [&](const std::string& name) {
        c_.fail(ptr + "/overrides/" + name, "override for material " + shown(name) + " which " + fp.string() + " does not define");
      };
      loadObj(s_, fp.string(), opt, hash_);
      if (m.contains("name")) s_.meshes.back().name = c_.string(m["name"], ptr + "/name");
    } else {
      inlineMesh(m, ptr, i, opt);
    }
  }

  void inlineMesh(const json& m, const std::string& ptr, size_t i, const ObjOptions& opt) {
    if (!m.contains("vertices") || !m.contains("triangles")) c_.fail(ptr, "a mesh needs 'file', or 'vertices' and 'triangles'");
    const int all = opt.overrideAll;
    if (all < 0) c_.fail(ptr, "an inline mesh needs a 'material'");
    if (!opt.overrides.empty()) c_.fail(ptr + "/overrides", "'overrides' applies only to OBJ files");
    Mesh mesh;
    mesh.name = m.contains("name") ? c_.string(m["name"], ptr + "/name") : "mesh" + std::to_string(i);
    const json& vs = m["vertices"];
    if (!vs.is_array()) c_.fail(ptr + "/vertices", "'vertices' must be an array of [x,y,z]");
    for (size_t k = 0; k < vs.size(); ++k) mesh.positions.push_back(opt.xf.apply(c_.vec(vs[k], ptr + "/vertices/" + std::to_string(k))));
    const json& ts = m["triangles"];
    if (!ts.is_array()) c_.fail(ptr + "/triangles", "'triangles' must be an array of [a,b,c] or [a,b,c,d] (quad)");
    for (size_t k = 0; k < ts.size(); ++k) {
      const std::string tp = ptr + "/triangles/" + std::to_string(k);
      if (!ts[k].is_array() || (ts[k].size() != 3 && ts[k].size() != 4)) c_.fail(tp, "expected 3 or 4 vertex indices");
      uint32_t id[4];
      for (size_t q = 0; q < ts[k].size(); ++q)
        id[q] = uint32_t(c_.integer(ts[k][q], tp + "/" + std::to_string(q), 0, int(mesh.positions.size()) - 1));
      for (uint32_t q : {id[0], id[1], id[2]}) mesh.indices.push_back(q);
      mesh.materials.push_back(uint32_t(all));
      if (ts[k].size() == 4) {
        for (uint32_t q : {id[0], id[2], id[3]}) mesh.indices.push_back(q);
        mesh.materials.push_back(uint32_t(all));
      }
    }
    if (m.contains("uv")) {  // [u, v] per vertex
      const json& uv = m["uv"];
      if (!uv.is_array() || uv.size() != mesh.positions.size()) c_.fail(ptr + "/uv", "'uv' must be an array of [u, v], one per vertex");
      std::vector<tex::TexCoord> perVertex;
      for (size_t k = 0; k < uv.size(); ++k) {
        const std::string up = ptr + "/uv/" + std::to_string(k);
        if (!uv[k].is_array() || uv[k].size() != 2) c_.fail(up, keyOf(up) + ": expected [u, v]");
        perVertex.push_back({c_.num(uv[k][0], up + "/0"), c_.num(uv[k][1], up + "/1")});
      }
      for (uint32_t q : mesh.indices) mesh.uvs.push_back(perVertex[q]);
    }
    s_.meshes.push_back(std::move(mesh));
  }
};

}  // namespace

std::shared_ptr<Scene> readJsonScene(const std::string& path) {
  auto scene = std::make_shared<Scene>();
  Scene& s = *scene;
  s.path = path;
  const std::string text = readText(path, "scene file", "a", kMaxJsonBytes);
  s.inputs.push_back(path);
  uint64_t hash = hashBytes(0, text);
  const json root = parseDocument(path, text);
  const LineMap lines(path, text);
  const JsonCtx c(path, lines);
  c.allowKeys(root, "", {"image", "camera", "materials", "meshes", "prototypes", "instances", "spheres", "lights", "comment"}, "scene");
  if (root.contains("image")) {
    const json& im = root["image"];
    c.allowKeys(im, "/image", {"width", "height"}, "image");
    if (im.contains("width")) s.width = c.integer(im["width"], "/image/width", 1, 1 << 15);
    if (im.contains("height")) s.height = c.integer(im["height"], "/image/height", 1, 1 << 15);
  }
  if (!root.contains("camera")) c.fail("", "scene needs a 'camera'");
  parseCamera(c, root["camera"], "/camera", s.camera);
  SceneParser parts(c, s, hash);
  if (root.contains("materials")) parts.materials(root["materials"], fs::path(path).parent_path());
  if (root.contains("meshes")) parts.meshes(root["meshes"], fs::path(path).parent_path());
  if (root.contains("prototypes")) parts.prototypes(root["prototypes"], fs::path(path).parent_path());
  if (root.contains("instances")) parts.instances(root["instances"]);
  if (root.contains("spheres")) parts.spheres(root["spheres"]);
  if (root.contains("lights")) parts.lights(root["lights"], fs::path(path).parent_path());
  s.hash = hashHex(hash);
  return scene;
}

}  // namespace sph::render::readers
