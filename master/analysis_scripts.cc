#include "master/analysis_scripts.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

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
  std::vector<std::string> argv_strings{python, script};
  argv_strings.insert(argv_strings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_strings) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fds[2];  // reports an exec failure back to the parent (close-on-exec: silent on success)
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) return Status::IoError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    close(pipe_fds[0]);
    execv(python.c_str(), argv.data());
    const int error = errno;
    (void)!write(pipe_fds[1], &error, sizeof error);
    _exit(127);
  }
  close(pipe_fds[1]);
  int exec_error = 0;
  const bool exec_failed = read(pipe_fds[0], &exec_error, sizeof exec_error) == sizeof exec_error;
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (exec_failed) {
    return Status::NotFound("cannot run " + python + ": " + std::strerror(exec_error) +
                            " (install python3 with numpy, scipy and matplotlib, e.g. deploy/install-deps.sh, "
                            "or set CHAINLAB_PYTHON)");
  }
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

}  // namespace chainlab
