// pbrt-v4 scene files: the tokenizer, the parameter lists ("type name" value...) and the parser
// that turns a file and its Include/Import files into a stream of directives (see the pbrt-v4 file
// format documentation, pbrt.org/fileformat-v4). The meaning of the directives is the scene
// builder's (pbrt_scene.h).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sph::render::pbrt {

// Where a token is: its file and 1-based line.
struct Loc {
  std::shared_ptr<const std::string> file;
  int line = 0;
  std::string str() const { return (file ? *file : std::string("?")) + ":" + std::to_string(line); }
};

// An error of the scene description; what() is "file:line: message".
struct ParseError : std::runtime_error {
  ParseError(const Loc& l, const std::string& msg) : std::runtime_error(l.str() + ": " + msg) {}
};

struct Token {
  enum Kind : uint8_t { Word, String, Open, Close } kind = Word;
  std::string text;  // a String without its quotes, escapes resolved
  Loc loc;
};

// Splits a file's text into tokens: words (directives, numbers, true/false), quoted strings,
// brackets; '#' starts a comment to the end of the line.
class Tokenizer {
 public:
  Tokenizer(std::shared_ptr<const std::string> file, std::string text);
  // False at the end of the text. Throws ParseError on an unterminated string.
  bool next(Token& t);

 private:
  std::shared_ptr<const std::string> file_;
  std::string text_;
  size_t pos_ = 0;
  int line_ = 1;
};

// One parameter: "type name" and its values (numbers, strings or booleans, by type).
struct Param {
  std::string type, name;
  std::vector<double> nums;
  std::vector<std::string> strs;
  std::vector<bool> bools;
  Loc loc;
  mutable bool used = false;
  std::string decl() const { return "'" + type + " " + name + "'"; }
};

// The parameter list of a directive, with typed look-ups that mark a parameter used. Looking a
// parameter up with a type it does not have is an error naming it.
class ParamList {
 public:
  std::vector<Param> params;

  const Param* find(std::string_view name) const;
  // The single value of a float/integer/bool/string parameter, or `def` when absent.
  double getFloat(std::string_view name, double def) const;
  int getInt(std::string_view name, int def) const;
  bool getBool(std::string_view name, bool def) const;
  std::string getString(std::string_view name, const std::string& def) const;
  // Numbers of a parameter of one of `types` (empty when absent); the count must divide by `per`.
  std::vector<double> getNums(std::string_view name, std::initializer_list<std::string_view> types, size_t per) const;
  // Throws naming the first parameter never looked up (pbrt-v4 refuses unused parameters too).
  void checkAllUsed(const std::string& what) const;
};

// One directive as written: its name, its bare arguments (numbers; strings before the parameter
// list) and its parameters.
struct Directive {
  std::string name;
  Loc loc;
  std::vector<double> nums;
  std::vector<std::string> strs;
  ParamList params;
};

// Limits of the parser (bounded memory and time on hostile input).
inline constexpr int kMaxIncludeDepth = 32;
inline constexpr uint64_t kMaxSceneBytes = uint64_t(1) << 30;  // all files read, in total

// Parses `path` and every file it includes, calling `on` for each directive in order. Include and
// Import are resolved here, relative to the directory of `path` (as pbrt-v4 resolves every relative
// file name against the main file's directory); a cycle of includes is an error naming it.
void parseFile(const std::string& path, const std::function<void(Directive&)>& on);
// Parses text given in memory (`name` in messages; includes relative to baseDir).
void parseString(const std::string& name, std::string text, const std::string& baseDir,
                 const std::function<void(Directive&)>& on);

}  // namespace sph::render::pbrt
