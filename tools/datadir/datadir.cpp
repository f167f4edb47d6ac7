#include "tools/datadir/datadir.h"

#include "common/cli.h"
#include "common/strings.h"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;

namespace sph {
namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

}  // namespace

fs::path dataDir() {
  if (std::string d = env("SPH_DATA_DIR"); !d.empty()) return fs::path(d);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot locate the running executable (" + ec.message() + "); set SPH_DATA_DIR");
  return (exe.parent_path() / SPH_DATA_FROM_BINDIR).lexically_normal();
}

fs::path dataFile(const std::string& rel) {
  fs::path p = dataDir() / rel;  // not const: returned by move
  std::error_code ec;
  if (!fs::is_regular_file(p, ec))
    throw std::runtime_error("data file '" + p.string() + "' not found (" +
                             (env("SPH_DATA_DIR").empty() ? "looked beside the executable; install the project or "
                                                            "set SPH_DATA_DIR to a folder holding data/, scenes/, tools/"
                                                          : "from SPH_DATA_DIR") +
                             ")");
  return p;
}

std::string pythonInterpreter() {
  if (std::string p = env("SPH_PYTHON"); !p.empty()) return p;
  std::error_code ec;
  std::string configured = SPH_CONFIGURED_PYTHON;  // not const: returned by move
  if (!configured.empty() && fs::exists(configured, ec)) return configured;
  return "python3";
}

void runPlotScript(const std::string& option, const std::string& python, const std::string& script,
                   const std::vector<std::string>& args) {
  std::string cmd = shellQuote(python) + " " + shellQuote(script);
  for (const std::string& a : args) cmd.append(" ").append(shellQuote(a));
  if (std::system(cmd.c_str()) != 0) throw UserError(option + ": the plot script failed (" + cmd + ")");
}

}  // namespace sph
