#include "cli/analysis_scripts.h"

#include <cstdlib>
#include <filesystem>

#include "common/subprocess.h"

namespace chainlab {
namespace {

constexpr const char* kDefaultPython = "/usr/bin/python3";

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? value : fallback;
}

}  // namespace

std::string SelfExecutable() {
  std::error_code ec;
  const auto path = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "chainlab" : path.string();
}

Result<std::string> FindAnalysisScript(const std::string& name) {
  namespace fs = std::filesystem;
  std::vector<fs::path> places;
  if (const char* dir = std::getenv("CHAINLAB_ANALYSIS_DIR"); dir != nullptr && *dir != '\0') places.emplace_back(dir);
  places.push_back(fs::path(SelfExecutable()).parent_path() / ".." / "share" / "chainlab" / "analysis");
  places.emplace_back(CHAINLAB_SOURCE_ANALYSIS_DIR);
  std::string tried;
  for (const fs::path& dir : places) {
    const fs::path script = dir / name;
    std::error_code ec;
    if (fs::is_regular_file(script, ec)) return fs::weakly_canonical(script, ec).string();
    tried += (tried.empty() ? "" : ", ") + script.string();
  }
  return Status::NotFound("analysis script " + name + " not found (looked at " + tried +
                          "); set CHAINLAB_ANALYSIS_DIR to the folder that holds it");
}

Result<int> RunPythonScript(const std::string& script, const std::vector<std::string>& args) {
  const std::string python = EnvOr("CHAINLAB_PYTHON", kDefaultPython);
  std::vector<std::string> argv{python, script};
  argv.insert(argv.end(), args.begin(), args.end());
  auto pid = SpawnProgram(python, argv);
  if (!pid.ok()) {
    return Status::NotFound(pid.status().message() +
                            " (install python3 with numpy, scipy and matplotlib, e.g. deploy/install-deps.sh, "
                            "or set CHAINLAB_PYTHON)");
  }
  return WaitChild(pid.value());
}

}  // namespace chainlab
