// The command-line conventions every CLI11 tool shares: one exit status for bad input (never
// CLI11's own 100+ codes), one seed parser, one strict "X,Y" pixel parser.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "common/cli.h"

namespace sph {

// Parses the command line. On --help (or --version) prints CLI11's text and returns 0; on a parse
// error prints CLI11's message and returns `badInputStatus`, the status the tool gives any other
// bad input (1 for most tools; imgcheck keeps 1 for a failed check, so it passes 2). Returns
// nullopt when the tool should run.
inline std::optional<int> parseCommandLine(CLI::App& app, int argc, char** argv, int badInputStatus) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : badInputStatus;
  }
  return std::nullopt;
}

// A --seed style option parsed by parseU64 (common/cli.h) when the command line is read: "-1",
// "2^64" or "1e23" are errors naming the option, never a wrapped or saturated seed.
inline CLI::Option* addSeedOption(CLI::App* app, const std::string& name, uint64_t& seed, const std::string& help) {
  auto* opt = app->add_option_function<std::string>(
      name,
      [&seed, name](const std::string& text) {
        try {
          seed = parseU64(text, name);
        } catch (const UserError& e) {
          throw CLI::ValidationError(e.what());
        }
      },
      help);
  opt->default_str(std::to_string(seed));
  return opt;
}

// "X,Y" with X and Y non-negative decimal integers below 2^31 and nothing else (no third field, no
// sign, no blanks); anything else is a UserError naming `option`.
inline std::pair<int, int> parsePixel(const std::string& text, const std::string& option) {
  const size_t comma = text.find(',');
  const auto bad = [&] {
    return UserError(option + ": expected X,Y (two non-negative integers), got '" + text + "'");
  };
  if (comma == std::string::npos) throw bad();
  uint64_t x = 0, y = 0;
  try {
    x = parseU64(std::string_view(text).substr(0, comma), option);
    y = parseU64(std::string_view(text).substr(comma + 1), option);
  } catch (const UserError&) {
    throw bad();
  }
  if (x > uint64_t(INT32_MAX) || y > uint64_t(INT32_MAX)) throw bad();
  return {int(x), int(y)};
}

}  // namespace sph
