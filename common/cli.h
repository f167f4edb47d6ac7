// Command-line error handling shared by the tools: a UserError is bad input that the tool reports
// as "tool: error: ..." with a non-zero exit (never a crash), and forOption turns a library's
// std::invalid_argument into one that names the option which carried the bad value.
#pragma once
#include <charconv>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sph {

struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// f(), with a std::invalid_argument from the library turned into a UserError naming `option`
// ("" for none).
template <class F>
auto forOption(const std::string& option, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw UserError(option.empty() ? std::string(e.what()) : option + ": " + e.what());
  }
}

// The value of `option` as a 64-bit unsigned decimal (a seed); anything else (empty, sign,
// overflow, trailing text) is a UserError naming the option and the text.
inline uint64_t parseU64(std::string_view s, const std::string& option) {
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    throw UserError(option + ": expected an integer in [0, 2^64 - 1], got '" + std::string(s) + "'");
  return v;
}

}  // namespace sph
