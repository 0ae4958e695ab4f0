#include "common/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;

// In the child, first thing: die with the parent. Returns false if the parent is already gone.
bool DieWithParent(pid_t parent) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  return getppid() == parent;
}

// In the child: points `fd` at the file `path` (created or truncated); an empty path leaves it.
bool RedirectTo(const std::string& path, int fd) {
  if (path.empty()) return true;
  const int file = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (file < 0) return false;
  const bool ok = dup2(file, fd) == fd;  // the duplicate is not close-on-exec
  close(file);
  return ok;
}

}  // namespace

Result<pid_t> SpawnProgram(const std::string& path, const std::vector<std::string>& argv) {
  return SpawnProgramWithOutput(path, argv, "", "");
}

Result<pid_t> SpawnProgramWithOutput(const std::string& path, const std::vector<std::string>& argv,
                                     const std::string& stdout_path, const std::string& stderr_path) {
  std::vector<std::string> strings = argv;
  std::vector<char*> args;
  for (std::string& a : strings) args.push_back(a.data());
  args.push_back(nullptr);
  int pipe_fds[2];  // reports an exec failure back to the parent (close-on-exec: silent on success)
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    const int error = errno;
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    return Status::IoError(std::string("fork: ") + std::strerror(error));
  }
  if (pid == 0) {
    close(pipe_fds[0]);
    if (!DieWithParent(parent)) _exit(0);
    if (!RedirectTo(stdout_path, STDOUT_FILENO) || !RedirectTo(stderr_path, STDERR_FILENO)) {
      const int error = errno;
      (void)!write(pipe_fds[1], &error, sizeof error);
      _exit(127);
    }
    execv(path.c_str(), args.data());
    const int error = errno;
    (void)!write(pipe_fds[1], &error, sizeof error);
    _exit(127);
  }
  close(pipe_fds[1]);
  int exec_error = 0;
  ssize_t got;
  while ((got = read(pipe_fds[0], &exec_error, sizeof exec_error)) < 0 && errno == EINTR) {
  }
  close(pipe_fds[0]);
  if (got == static_cast<ssize_t>(sizeof exec_error)) {
    (void)WaitChild(pid);
    std::string what = "cannot run " + path;
    if (!stdout_path.empty() || !stderr_path.empty())
      what += " (with output to " + stdout_path + " " + stderr_path + ")";
    return Status::NotFound(what + ": " + std::strerror(exec_error));
  }
  return pid;
}

Result<pid_t> SpawnFunction(const std::function<int()>& body) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return Status::IoError(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    if (!DieWithParent(parent)) _exit(0);
    _exit(body());
  }
  return pid;
}

int ExitCodeOf(int wait_status) {
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return WEXITSTATUS(wait_status);
}

Result<int> WaitChild(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return Status::IoError("waitpid " + std::to_string(pid) + ": " + std::strerror(errno));
  }
  return ExitCodeOf(status);
}

Result<std::optional<int>> WaitChildFor(pid_t pid, std::chrono::milliseconds timeout) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (true) {
    int status = 0;
    const pid_t got = waitpid(pid, &status, WNOHANG);
    if (got == pid) return std::optional<int>(ExitCodeOf(status));
    if (got < 0 && errno != EINTR)
      return Status::IoError("waitpid " + std::to_string(pid) + ": " + std::strerror(errno));
    if (Clock::now() >= deadline) return std::optional<int>();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::optional<ChildEnd> StopChild(pid_t pid, std::chrono::milliseconds grace) {
  const Clock::time_point start = Clock::now();
  Clock::time_point last_term = start - std::chrono::seconds(1);
  while (Clock::now() - start < grace) {
    if (Clock::now() - last_term >= std::chrono::seconds(1)) {
      kill(pid, SIGTERM);
      last_term = Clock::now();
    }
    int status = 0;
    const pid_t got = waitpid(pid, &status, WNOHANG);
    if (got == pid) return ChildEnd{ExitCodeOf(status), false};
    if (got < 0 && errno != EINTR) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  kill(pid, SIGKILL);
  auto code = WaitChild(pid);
  if (!code.ok()) return std::nullopt;
  return ChildEnd{code.value(), true};
}

}  // namespace chainlab
