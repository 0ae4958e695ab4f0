// Process helpers for the tests that start real processes: temporary directories, files,
// processes started with fork/exec and tracked by PID, bounded waits, the process tree read from
// /proc, and a guard that leaves no process behind. (What is chainlab's: process_harness.h.)
//
// Every wait here is bounded. Processes are only ever signalled by PID, and only processes this
// test started (or their orphaned descendants, which the guard adopts as a child subreaper).
#pragma once

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace chainlab::itest {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using namespace std::chrono_literals;

inline double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------
// Files

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "chainlab-itest-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

inline bool FileExists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

inline std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  std::size_t start = 0;
  while (start < s.size() && s[start] == ' ') ++start;
  return s.substr(start);
}

inline int CountOccurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + needle.size())) ++n;
  return n;
}

// The lines of `text` that contain every one of `needles`.
inline std::vector<std::string> LinesWith(const std::string& text, const std::vector<std::string>& needles) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    bool all = true;
    for (const std::string& n : needles) all = all && line.find(n) != std::string::npos;
    if (all) lines.push_back(line);
  }
  return lines;
}

// ---------------------------------------------------------------------------------------------
// Bounded waiting

// Polls `done` every `step` until it returns true (-> true) or `timeout` passes (-> false).
template <typename Predicate>
bool WaitUntil(Predicate&& done, milliseconds timeout, milliseconds step = 20ms) {
  const Clock::time_point deadline = Clock::now() + timeout;
  while (true) {
    if (done()) return true;
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(step);
  }
}

inline bool WaitForText(const std::string& path, const std::string& needle, milliseconds timeout) {
  return WaitUntil([&] { return ReadFile(path).find(needle) != std::string::npos; }, timeout, 50ms);
}

// ---------------------------------------------------------------------------------------------
// The process tree, from /proc/<pid>/stat

struct ProcStat {
  char state = '?';
  pid_t ppid = 0;
};

inline std::optional<ProcStat> ReadProcStat(pid_t pid) {
  const std::string text = ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = text.rfind(')');  // the command name may hold spaces and parentheses
  if (paren == std::string::npos || paren + 2 >= text.size()) return std::nullopt;
  std::istringstream in(text.substr(paren + 2));
  ProcStat stat;
  if (!(in >> stat.state >> stat.ppid)) return std::nullopt;
  return stat;
}

// A process that exists and is not a zombie.
inline bool IsAlive(pid_t pid) {
  auto stat = ReadProcStat(pid);
  return stat && stat->state != 'Z' && stat->state != 'X';
}

// The children of `parent` (live ones; with include_zombies, also the unreaped dead ones).
inline std::vector<pid_t> ChildrenOf(pid_t parent, bool include_zombies = false) {
  std::vector<pid_t> children;
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return children;
  while (dirent* entry = readdir(proc)) {
    char* end = nullptr;
    const long pid = std::strtol(entry->d_name, &end, 10);
    if (end == entry->d_name || *end != '\0' || pid <= 0) continue;
    auto stat = ReadProcStat(static_cast<pid_t>(pid));
    if (!stat || stat->ppid != parent) continue;
    if (!include_zombies && (stat->state == 'Z' || stat->state == 'X')) continue;
    children.push_back(static_cast<pid_t>(pid));
  }
  closedir(proc);
  return children;
}

// Waits until `parent` has no live children, bounded.
inline bool WaitNoChildren(pid_t parent, milliseconds timeout) {
  return WaitUntil([&] { return ChildrenOf(parent).empty(); }, timeout, 50ms);
}

// ---------------------------------------------------------------------------------------------
// Processes

struct Exit {
  bool exited = false;  // exited normally with `code`
  int code = -1;
  int signal = 0;  // killed by this signal
  std::string Describe() const {
    if (exited) return "exit " + std::to_string(code);
    if (signal) return "signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
    return "unknown";
  }
};

inline Exit DecodeWaitStatus(int status) {
  Exit e;
  if (WIFEXITED(status)) {
    e.exited = true;
    e.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    e.signal = WTERMSIG(status);
  }
  return e;
}

// A child process started with fork/exec, tracked by PID. The destructor SIGKILLs and reaps it if
// it is still there. stdout and stderr go to files (appended), stdin is /dev/null. The child gets
// PR_SET_PDEATHSIG SIGKILL, so that it does not outlive a test process that dies abruptly.
class Process {
 public:
  Process() = default;
  Process(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path)
      : out_path_(out_path), err_path_(err_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const std::string out = out_path.empty() ? "/dev/null" : out_path;
    const std::string err = err_path.empty() ? "/dev/null" : err_path;
    int report[2];
    if (pipe2(report, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      // Only async-signal-safe calls from here to exec.
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      const int in_fd = open("/dev/null", O_RDONLY);
      const int out_fd = open(out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      const int err_fd = open(err.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (in_fd < 0 || out_fd < 0 || err_fd < 0 || dup2(in_fd, 0) < 0 || dup2(out_fd, 1) < 0 || dup2(err_fd, 2) < 0) {
        const int e = errno;
        (void)!write(report[1], &e, sizeof e);
        _exit(127);
      }
      execv(argv[0], argv.data());
      const int e = errno;
      (void)!write(report[1], &e, sizeof e);
      _exit(127);
    }
    close(report[1]);
    int child_errno = 0;
    ssize_t n;
    do n = read(report[0], &child_errno, sizeof child_errno);
    while (n < 0 && errno == EINTR);
    close(report[0]);
    pid_ = pid;
    if (n > 0) {
      Kill();
      throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(child_errno));
    }
  }
  ~Process() { Kill(); }

  Process(Process&& other) noexcept { *this = std::move(other); }
  Process& operator=(Process&& other) noexcept {
    if (this != &other) {
      Kill();
      pid_ = std::exchange(other.pid_, -1);
      exit_ = std::move(other.exit_);
      out_path_ = std::move(other.out_path_);
      err_path_ = std::move(other.err_path_);
    }
    return *this;
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& out_path() const { return out_path_; }
  const std::string& err_path() const { return err_path_; }
  std::string Out() const { return out_path_.empty() ? "" : ReadFile(out_path_); }
  std::string Err() const { return err_path_.empty() ? "" : ReadFile(err_path_); }
  // chainlab's log: spdlog's default logger writes to stdout, the master's progress line to
  // stderr; both together.
  std::string Log() const { return Out() + Err(); }

  // True while the process has not exited (reaps it if it has).
  bool Running() {
    Poll();
    return pid_ > 0 && !exit_;
  }

  // The exit, if the process ends within `timeout`.
  std::optional<Exit> Wait(milliseconds timeout) {
    WaitUntil([&] { return !Running(); }, timeout, 10ms);
    return exit_;
  }
  const std::optional<Exit>& exit() const { return exit_; }

  void Signal(int sig) {
    if (Running()) kill(pid_, sig);
  }

  // SIGKILL (if still running) and reap, bounded.
  void Kill() {
    if (pid_ <= 0 || exit_) return;
    Poll();
    if (exit_) return;
    kill(pid_, SIGKILL);
    WaitUntil([&] { return !Running(); }, 10s, 5ms);
  }

 private:
  void Poll() {
    if (pid_ <= 0 || exit_) return;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) exit_ = DecodeWaitStatus(status);
    else if (r < 0 && errno == ECHILD) exit_ = Exit{};  // reaped elsewhere
  }

  pid_t pid_ = -1;
  std::optional<Exit> exit_;
  std::string out_path_, err_path_;
};

// Makes this test process a child subreaper (so that the orphaned descendants of the processes it
// started, e.g. a killed supervisor's evaluators, become its children) and, on destruction,
// SIGKILLs and reaps every child it has left, bounded. Declare it first in a test, so that it is
// destroyed last (after the Process objects).
class ProcessGuard {
 public:
  ProcessGuard() { subreaper_ = prctl(PR_SET_CHILD_SUBREAPER, 1) == 0; }
  ~ProcessGuard() { KillAll(15s); }
  ProcessGuard(const ProcessGuard&) = delete;
  ProcessGuard& operator=(const ProcessGuard&) = delete;

  bool subreaper() const { return subreaper_; }

  // SIGKILLs and reaps every child of this process (including adopted orphans), until there is
  // none left or `timeout` passes. Returns true if none is left.
  static bool KillAll(milliseconds timeout) {
    return WaitUntil(
        [] {
          const std::vector<pid_t> children = ChildrenOf(getpid(), /*include_zombies=*/true);
          for (pid_t child : children) {
            kill(child, SIGKILL);
            int status;
            waitpid(child, &status, WNOHANG);
          }
          return children.empty();
        },
        timeout, 20ms);
  }

  // Reaps the children of this process that are not in `keep` (adopted orphans), waiting for
  // them to exit by themselves for at most `timeout`. Returns true if none is left.
  static bool ReapOrphans(const std::set<pid_t>& keep, milliseconds timeout) {
    return WaitUntil(
        [&] {
          bool left = false;
          for (pid_t child : ChildrenOf(getpid(), /*include_zombies=*/true)) {
            if (keep.count(child)) continue;
            int status;
            if (waitpid(child, &status, WNOHANG) != child) left = true;
          }
          return !left;
        },
        timeout, 50ms);
  }

 private:
  bool subreaper_ = false;
};

}  // namespace chainlab::itest
