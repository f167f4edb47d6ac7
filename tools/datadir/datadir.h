// Where the installed tools find their data (the paper's tables, the bundled scenes, the plot
// scripts) and the Python interpreter for the plots. The data folder mirrors the source tree's
// layout (data/, scenes/, tools/plot_*.py), so a checkout works as a data folder too.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace sph {

// $SPH_DATA_DIR if set and non-empty, else <folder of the running executable>/<relative path from
// the install's bin folder to its share/spheresample folder> (the build tree mirrors that layout).
std::filesystem::path dataDir();

// dataDir() / rel; throws std::runtime_error naming the path and the lookup if the file is missing.
std::filesystem::path dataFile(const std::string& rel);

// $SPH_PYTHON if set and non-empty, else the interpreter found when the project was configured
// (if it still exists), else "python3" from PATH.
std::string pythonInterpreter();

// Runs `python script args...` through the shell, every word quoted; a failure is a UserError
// "OPTION: the plot script failed (COMMAND)", `option` being the one that asked for the plot.
void runPlotScript(const std::string& option, const std::string& python, const std::string& script,
                   const std::vector<std::string>& args);

}  // namespace sph
