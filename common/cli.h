// Command-line error handling shared by the tools: a UserError is bad input that the tool reports
// as "tool: error: ..." with a non-zero exit (never a crash), and forOption turns a library's
// std::invalid_argument into one that names the option which carried the bad value.
#pragma once
#include <stdexcept>
#include <string>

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

}  // namespace sph
