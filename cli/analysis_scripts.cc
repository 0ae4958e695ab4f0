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

namespace {

// The first of $`env`, <exe>/../share/chainlab/`share`, `source_dir` that holds file `name`: the
// file's path. NotFound names `what`, every place tried and `env`.
Result<std::string> FindInstalledFile(const char* env, const char* share, const char* source_dir,
                                      const std::string& name, const std::string& what) {
  namespace fs = std::filesystem;
  std::vector<fs::path> places;
  if (const char* dir = std::getenv(env); dir != nullptr && *dir != '\0') places.emplace_back(dir);
  places.push_back(fs::path(SelfExecutable()).parent_path() / ".." / "share" / "chainlab" / share);
  places.emplace_back(source_dir);
  std::string tried;
  for (const fs::path& dir : places) {
    const fs::path file = dir / name;
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) return fs::weakly_canonical(file, ec).string();
    tried += (tried.empty() ? "" : ", ") + file.string();
  }
  return Status::NotFound(what + " not found (looked at " + tried + "); set " + env + " to the folder that holds it");
}

}  // namespace

Result<std::string> FindAnalysisScript(const std::string& name) {
  return FindInstalledFile("CHAINLAB_ANALYSIS_DIR", "analysis", CHAINLAB_SOURCE_ANALYSIS_DIR, name,
                           "analysis script " + name);
}

Result<std::string> FindFig4Sql() {
  return FindInstalledFile("CHAINLAB_STORE_DIR", "store", CHAINLAB_SOURCE_STORE_DIR, "fig4.sql",
                           "Fig. 4's views (fig4.sql)");
}

Result<std::string> FindDashboardWebDir() {
  auto index = FindInstalledFile("CHAINLAB_DASHBOARD_DIR", "dashboard", CHAINLAB_SOURCE_DASHBOARD_DIR, "index.html",
                                 "the dashboard's page (index.html)");
  if (!index.ok()) return index.status();
  return std::filesystem::path(index.value()).parent_path().string();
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
