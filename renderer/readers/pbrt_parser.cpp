#include "renderer/readers/pbrt_parser.h"
#include "renderer/readers/text_input.h"
#include "common/strings.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

namespace sph::render::pbrt {

namespace fs = std::filesystem;

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
bool isDelim(char c) { return isSpace(c) || c == '[' || c == ']' || c == '"' || c == '#'; }

// A token quoted for a message: at most 40 bytes, non-printable bytes as \xNN.
std::string shown(std::string_view s) { return quotedForMessage(s, 40); }

}  // namespace

Tokenizer::Tokenizer(std::shared_ptr<const std::string> file, std::string text)
    : file_(std::move(file)), text_(std::move(text)) {}

bool Tokenizer::next(Token& t) {
  for (;;) {
    while (pos_ < text_.size() && isSpace(text_[pos_])) line_ += text_[pos_++] == '\n';
    if (pos_ >= text_.size()) return false;
    if (text_[pos_] != '#') break;
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  t.loc = {file_, line_};
  t.text.clear();
  const char c = text_[pos_];
  if (c == '[' || c == ']') {
    t.kind = c == '[' ? Token::Open : Token::Close;
    t.text = c;
    ++pos_;
    return true;
  }
  if (c == '"') {
    t.kind = Token::String;
    for (++pos_;; ++pos_) {
      if (pos_ >= text_.size() || text_[pos_] == '\n') throw ParseError(t.loc, "unterminated string");
      char d = text_[pos_];
      if (d == '"') break;
      if (d == '\\') {
        if (++pos_ >= text_.size()) throw ParseError(t.loc, "unterminated string");
        switch (text_[pos_]) {
          case 'n': d = '\n'; break;
          case 't': d = '\t'; break;
          case 'b': d = '\b'; break;
          case 'f': d = '\f'; break;
          case 'r': d = '\r'; break;
          default: d = text_[pos_];  // \\ \" \' and any other character stand for themselves
        }
      }
      t.text += d;
    }
    ++pos_;
    return true;
  }
  t.kind = Token::Word;
  const size_t start = pos_;
  while (pos_ < text_.size() && !isDelim(text_[pos_])) ++pos_;
  t.text.assign(text_, start, pos_ - start);
  return true;
}

// ---- parameter lists ----

const Param* ParamList::find(std::string_view name) const {
  for (const Param& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

namespace {
const Param* single(const ParamList& pl, std::string_view name, std::initializer_list<std::string_view> types) {
  const Param* p = pl.find(name);
  if (!p) return nullptr;
  p->used = true;
  if (std::find(types.begin(), types.end(), p->type) == types.end()) {
    std::string want;
    for (std::string_view t : types) want += (want.empty() ? "" : " or ") + std::string(t);
    throw ParseError(p->loc, "parameter " + p->decl() + ": expected type " + want);
  }
  const size_t n = p->nums.size() + p->strs.size() + p->bools.size();
  if (n != 1) throw ParseError(p->loc, "parameter " + p->decl() + ": expected one value, got " + std::to_string(n));
  return p;
}
}  // namespace

double ParamList::getFloat(std::string_view name, double def) const {
  const Param* p = single(*this, name, {"float"});
  return p ? p->nums[0] : def;
}

int ParamList::getInt(std::string_view name, int def) const {
  const Param* p = single(*this, name, {"integer"});
  return p ? int(p->nums[0]) : def;
}

bool ParamList::getBool(std::string_view name, bool def) const {
  const Param* p = single(*this, name, {"bool"});
  return p ? bool(p->bools[0]) : def;
}

std::string ParamList::getString(std::string_view name, const std::string& def) const {
  const Param* p = single(*this, name, {"string"});
  return p ? p->strs[0] : def;
}

std::vector<double> ParamList::getNums(std::string_view name, std::initializer_list<std::string_view> types,
                                       size_t per) const {
  const Param* p = find(name);
  if (!p) return {};
  p->used = true;
  if (std::find(types.begin(), types.end(), p->type) == types.end())
    throw ParseError(p->loc, "parameter " + p->decl() + ": unexpected type '" + p->type + "'");
  if (!p->strs.empty() || !p->bools.empty()) throw ParseError(p->loc, "parameter " + p->decl() + ": expected numbers");
  if (p->nums.size() % per != 0)
    throw ParseError(p->loc, "parameter " + p->decl() + ": " + std::to_string(p->nums.size()) +
                                 " values, not a multiple of " + std::to_string(per));
  return p->nums;
}

void ParamList::checkAllUsed(const std::string& what) const {
  for (const Param& p : params)
    if (!p.used) throw ParseError(p.loc, what + ": parameter " + p.decl() + " is not supported (or not known to pbrt-v4)");
}

// ---- the parser ----

namespace {

// The parameter types of pbrt-v4 and what their values are.
enum class ValueKind { Number, String, Bool, NumberOrString };
bool valueKind(std::string_view type, ValueKind& k) {
  static constexpr std::string_view kNumbers[] = {"integer", "float",  "point2", "vector2", "point3", "vector3",
                                                  "normal",  "normal3", "point", "vector",  "color",  "rgb",
                                                  "blackbody"};
  for (std::string_view t : kNumbers)
    if (type == t) return k = ValueKind::Number, true;
  if (type == "string" || type == "texture") return k = ValueKind::String, true;
  if (type == "bool") return k = ValueKind::Bool, true;
  if (type == "spectrum") return k = ValueKind::NumberOrString, true;
  return false;
}

double parseNumber(const Token& t, const std::string& what) {
  std::string_view s = t.text;
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec == std::errc::invalid_argument || r.ptr != s.data() + s.size())
    throw ParseError(t.loc, what + ": " + shown(t.text) + " is not a number");
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(v))
    throw ParseError(t.loc, what + ": " + shown(t.text) + " is not a finite number");
  return v;
}

class Parser {
 public:
  explicit Parser(const std::function<void(Directive&)>& on) : on_(on) {}
  std::string baseDir;

  void run(const std::string& name, std::string text, std::vector<std::string>& stack);

 private:
  const std::function<void(Directive&)>& on_;
  uint64_t bytes_ = 0;

  struct Stream {
    Tokenizer tok;
    Token peeked;
    bool havePeek = false;
    bool next(Token& t) {
      if (havePeek) return havePeek = false, t = std::move(peeked), true;
      return tok.next(t);
    }
    const Token* peek() {
      if (!havePeek) havePeek = tok.next(peeked);
      return havePeek ? &peeked : nullptr;
    }
  };

  void directive(Stream& s, const Token& head, std::vector<std::string>& stack);
  void readParams(Stream& s, Directive& d);
  void readValues(Stream& s, Param& p, ValueKind k);
  void readNumbers(Stream& s, Directive& d, size_t n, bool bracketsAllowed);
  std::string readString(Stream& s, const Directive& d, const char* what);
  void include(const Directive& d, std::vector<std::string>& stack);
};

std::string readSceneFile(const std::string& path, const Loc& from, uint64_t budget) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // a FIFO must not block the open
  if (fd < 0) throw ParseError(from, "cannot open " + shown(path) + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw ParseError(from, shown(path) + " is not a regular file");
  }
  if (uint64_t(st.st_size) > budget) {
    ::close(fd);
    throw ParseError(from, shown(path) + ": the scene's files exceed " + std::to_string(kMaxSceneBytes >> 20) + " MiB in total");
  }
  std::string s = readers::readUpTo(fd, size_t(st.st_size));
  ::close(fd);
  if (const size_t z = s.find('\0'); z != std::string::npos)
    throw ParseError({std::make_shared<const std::string>(path), 1 + int(std::count(s.begin(), s.begin() + long(z), '\n'))},
                     "NUL byte: not a text file");
  return s;
}

void Parser::run(const std::string& name, std::string text, std::vector<std::string>& stack) {
  bytes_ += text.size();
  Stream s{Tokenizer(std::make_shared<const std::string>(name), std::move(text)), {}, false};
  Token t;
  while (s.next(t)) {
    if (t.kind != Token::Word) throw ParseError(t.loc, "expected a directive, found " + shown(t.text));
    directive(s, t, stack);
  }
}

void Parser::readValues(Stream& s, Param& p, ValueKind k) {
  Token t;
  if (!s.next(t)) throw ParseError(p.loc, "parameter " + p.decl() + ": missing value");
  const bool list = t.kind == Token::Open;
  for (;;) {
    if (list && !s.next(t)) throw ParseError(p.loc, "parameter " + p.decl() + ": missing ']'");
    if (list && t.kind == Token::Close) break;
    if (t.kind == Token::Open || t.kind == Token::Close) throw ParseError(t.loc, "parameter " + p.decl() + ": unexpected " + shown(t.text));
    const bool str = t.kind == Token::String;
    if (k == ValueKind::Bool) {
      if (t.text != "true" && t.text != "false")
        throw ParseError(t.loc, "parameter " + p.decl() + ": " + shown(t.text) + " is not true or false");
      p.bools.push_back(t.text == "true");
    } else if (str && (k == ValueKind::String || k == ValueKind::NumberOrString)) {
      p.strs.push_back(t.text);
    } else if (!str && (k == ValueKind::Number || k == ValueKind::NumberOrString)) {
      p.nums.push_back(parseNumber(t, "parameter " + p.decl()));
    } else {
      throw ParseError(t.loc, "parameter " + p.decl() + ": " + shown(t.text) + (str ? " is a string" : " is not a quoted string"));
    }
    if (!list) break;
  }
  if (!p.strs.empty() && !p.nums.empty()) throw ParseError(p.loc, "parameter " + p.decl() + ": mixes strings and numbers");
}

void Parser::readParams(Stream& s, Directive& d) {
  while (const Token* t = s.peek()) {
    if (t->kind != Token::String) break;
    Token decl;
    s.next(decl);
    Param p;
    p.loc = decl.loc;
    std::string_view rest = decl.text;
    auto word = [&] {
      while (!rest.empty() && isSpace(rest.front())) rest.remove_prefix(1);
      size_t n = 0;
      while (n < rest.size() && !isSpace(rest[n])) ++n;
      std::string w(rest.substr(0, n));
      rest.remove_prefix(n);
      return w;
    };
    p.type = word();
    p.name = word();
    while (!rest.empty() && isSpace(rest.front())) rest.remove_prefix(1);
    if (p.type.empty() || p.name.empty() || !rest.empty())
      throw ParseError(decl.loc, d.name + ": " + shown(decl.text) + " is not a parameter declaration \"type name\"");
    ValueKind k;
    if (!valueKind(p.type, k)) throw ParseError(decl.loc, d.name + ": parameter " + p.decl() + ": unknown type '" + p.type + "'");
    if (d.params.find(p.name)) throw ParseError(decl.loc, d.name + ": parameter '" + p.name + "' given twice");
    readValues(s, p, k);
    d.params.params.push_back(std::move(p));
  }
}

void Parser::readNumbers(Stream& s, Directive& d, size_t n, bool bracketsAllowed) {
  Token t;
  bool list = false;
  if (bracketsAllowed && s.peek() && s.peek()->kind == Token::Open) list = true, s.next(t);
  for (size_t i = 0; i < n; ++i) {
    if (!s.next(t)) throw ParseError(d.loc, d.name + ": expected " + std::to_string(n) + " numbers");
    if (t.kind != Token::Word)
      throw ParseError(t.loc, d.name + ": expected " + std::to_string(n) + " numbers, found " + shown(t.text));
    d.nums.push_back(parseNumber(t, d.name));
  }
  if (list && (!s.next(t) || t.kind != Token::Close)) throw ParseError(d.loc, d.name + ": expected ']' after " + std::to_string(n) + " numbers");
}

std::string Parser::readString(Stream& s, const Directive& d, const char* what) {
  Token t;
  if (!s.next(t) || t.kind != Token::String) throw ParseError(d.loc, d.name + ": expected " + what + " (a quoted string)");
  return t.text;
}

void Parser::directive(Stream& s, const Token& head, std::vector<std::string>& stack) {
  Directive d;
  d.name = head.text;
  d.loc = head.loc;
  const std::string& n = d.name;
  static const std::set<std::string, std::less<>> kBare = {
      "AttributeBegin", "AttributeEnd", "WorldBegin", "WorldEnd", "ReverseOrientation", "ObjectEnd",
      "TransformBegin", "TransformEnd", "Identity"};
  static const std::set<std::string, std::less<>> kTypeAndParams = {
      "Shape", "Material", "LightSource", "AreaLightSource", "Camera", "Film", "Sampler", "Integrator",
      "PixelFilter", "Accelerator", "MakeNamedMaterial", "MakeNamedMedium", "Attribute"};
  static const std::set<std::string, std::less<>> kOneString = {
      "CoordinateSystem", "CoordSysTransform", "Include", "Import", "NamedMaterial", "ObjectBegin",
      "ObjectInstance", "ColorSpace"};
  if (kBare.count(n)) {
  } else if (n == "Translate" || n == "Scale") {
    readNumbers(s, d, 3, false);
  } else if (n == "Rotate") {
    readNumbers(s, d, 4, false);
  } else if (n == "LookAt") {
    readNumbers(s, d, 9, false);
  } else if (n == "Transform" || n == "ConcatTransform") {
    readNumbers(s, d, 16, true);
  } else if (n == "TransformTimes") {
    readNumbers(s, d, 2, false);
  } else if (n == "ActiveTransform") {
    Token t;
    if (!s.next(t) || t.kind != Token::Word) throw ParseError(d.loc, "ActiveTransform: expected StartTime, EndTime or All");
    d.strs.push_back(t.text);
  } else if (kOneString.count(n)) {
    d.strs.push_back(readString(s, d, "a name"));
  } else if (kTypeAndParams.count(n)) {
    d.strs.push_back(readString(s, d, "a type or name"));
    readParams(s, d);
  } else if (n == "Texture") {
    for (const char* what : {"a texture name", "a texture type", "a texture class"}) d.strs.push_back(readString(s, d, what));
    readParams(s, d);
  } else if (n == "MediumInterface") {
    d.strs.push_back(readString(s, d, "a medium name"));
    if (s.peek() && s.peek()->kind == Token::String) d.strs.push_back(readString(s, d, "a medium name"));
  } else if (n == "Option") {
    readParams(s, d);
    if (d.params.params.size() != 1) throw ParseError(d.loc, "Option: expected one \"type name\" value");
  } else {
    throw ParseError(d.loc, "unknown directive " + shown(n));
  }
  if (n == "Include" || n == "Import") return include(d, stack);
  on_(d);
}

void Parser::include(const Directive& d, std::vector<std::string>& stack) {
  fs::path p = d.strs[0];
  if (p.is_relative()) p = fs::path(baseDir) / p;
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(p, ec);
  const std::string key = ec ? p.string() : canon.string();
  if (std::find(stack.begin(), stack.end(), key) != stack.end()) {
    std::string chain;
    for (const std::string& f : stack) chain += fs::path(f).filename().string() + " -> ";
    throw ParseError(d.loc, d.name + " cycle: " + chain + fs::path(key).filename().string());
  }
  if (int(stack.size()) >= kMaxIncludeDepth)
    throw ParseError(d.loc, d.name + ": more than " + std::to_string(kMaxIncludeDepth) + " nested includes");
  std::string text = readSceneFile(p.string(), d.loc, kMaxSceneBytes - std::min(bytes_, kMaxSceneBytes));
  stack.push_back(key);
  run(p.string(), std::move(text), stack);
  stack.pop_back();
}

}  // namespace

void parseString(const std::string& name, std::string text, const std::string& baseDir,
                 const std::function<void(Directive&)>& on) {
  Parser p(on);
  p.baseDir = baseDir;
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(name, ec);
  std::vector<std::string> stack{ec ? name : canon.string()};
  p.run(name, std::move(text), stack);
}

void parseFile(const std::string& path, const std::function<void(Directive&)>& on) {
  const Loc at{std::make_shared<const std::string>(path), 0};
  std::string text = readSceneFile(path, at, kMaxSceneBytes);
  parseString(path, std::move(text), fs::path(path).parent_path().string(), on);
}

}  // namespace sph::render::pbrt
