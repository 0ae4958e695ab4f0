// Tests of common/subprocess.h with real child processes: exit codes, an exec failure reported by
// the spawn, children that die with their parent, and the bounded stop (SIGTERM, then SIGKILL).
#include "common/subprocess.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

namespace chainlab {
namespace {

using namespace std::chrono_literals;

TEST(SpawnProgram, ReturnsTheChildsExitCode) {
  auto pid = SpawnProgram("/bin/sh", {"sh", "-c", "exit 7"});
  ASSERT_TRUE(pid.ok()) << pid.status().message();
  auto code = WaitChild(pid.value());
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(code.value(), 7);
}

TEST(SpawnProgram, AProgramThatCannotRunIsAnErrorOfTheSpawn) {
  auto pid = SpawnProgram("/nonexistent/chainlab-no-such-program", {"x"});
  ASSERT_FALSE(pid.ok());
  EXPECT_NE(pid.status().message().find("/nonexistent/chainlab-no-such-program"), std::string::npos);
  EXPECT_NE(pid.status().message().find("No such file"), std::string::npos) << pid.status().message();
}

TEST(SpawnProgram, TheChildSeesItsArgv) {
  const std::string out = ::testing::TempDir() + "/subprocess_argv.txt";
  auto pid = SpawnProgram("/bin/sh", {"sh", "-c", "printf '%s|%s' \"$0\" \"$1\" > " + out, "name0", "one"});
  ASSERT_TRUE(pid.ok());
  ASSERT_EQ(WaitChild(pid.value()).value(), 0);
  std::ifstream in(out);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "name0|one");
  std::remove(out.c_str());
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(SpawnProgramWithOutput, StdoutAndStderrGoToTheirFiles) {
  const std::string out = ::testing::TempDir() + "/subprocess_out.txt";
  const std::string err = ::testing::TempDir() + "/subprocess_err.txt";
  auto pid = SpawnProgramWithOutput("/bin/sh", {"sh", "-c", "echo to-out; echo to-err >&2"}, out, err);
  ASSERT_TRUE(pid.ok()) << pid.status().message();
  ASSERT_EQ(WaitChild(pid.value()).value(), 0);
  EXPECT_EQ(Slurp(out), "to-out\n");
  EXPECT_EQ(Slurp(err), "to-err\n");
  std::remove(out.c_str());
  std::remove(err.c_str());
}

TEST(SpawnProgramWithOutput, AnOutputFileThatCannotBeMadeIsAnErrorOfTheSpawn) {
  auto pid = SpawnProgramWithOutput("/bin/true", {"true"}, "/nonexistent-dir/out.txt", "");
  ASSERT_FALSE(pid.ok());
  EXPECT_NE(pid.status().message().find("/nonexistent-dir/out.txt"), std::string::npos) << pid.status().message();
}

TEST(WaitChildFor, ReturnsTheExitCodeOfAChildThatEndsInTime) {
  auto pid = SpawnProgram("/bin/sh", {"sh", "-c", "exit 3"});
  ASSERT_TRUE(pid.ok());
  auto code = WaitChildFor(pid.value(), 5s);
  ASSERT_TRUE(code.ok()) << code.status().message();
  ASSERT_TRUE(code.value().has_value());
  EXPECT_EQ(*code.value(), 3);
}

TEST(WaitChildFor, LeavesAChildThatIsStillRunningAfterTheTimeout) {
  auto pid = SpawnProgram("/bin/sleep", {"sleep", "30"});
  ASSERT_TRUE(pid.ok());
  const auto start = std::chrono::steady_clock::now();
  auto code = WaitChildFor(pid.value(), 200ms);
  ASSERT_TRUE(code.ok());
  EXPECT_FALSE(code.value().has_value());
  EXPECT_GE(std::chrono::steady_clock::now() - start, 200ms);
  ASSERT_TRUE(StopChild(pid.value(), 5s).has_value());
}

TEST(SpawnFunction, RunsTheBodyAndExitsWithItsValue) {
  auto pid = SpawnFunction([] { return 42; });
  ASSERT_TRUE(pid.ok());
  EXPECT_EQ(WaitChild(pid.value()).value(), 42);
}

TEST(StopChild, AChildThatHonoursSigtermIsNotKilled) {
  auto pid = SpawnProgram("/bin/sleep", {"sleep", "30"});
  ASSERT_TRUE(pid.ok());
  auto end = StopChild(pid.value(), 5s);
  ASSERT_TRUE(end.has_value());
  EXPECT_FALSE(end->killed);
  EXPECT_EQ(end->exit_code, 128 + SIGTERM);
}

TEST(StopChild, AChildThatIgnoresSigtermIsKilledAfterTheGrace) {
  int ready[2];  // the child says when it ignores SIGTERM
  ASSERT_EQ(pipe(ready), 0);
  auto pid = SpawnFunction([&] {
    signal(SIGTERM, SIG_IGN);
    (void)!write(ready[1], "x", 1);
    std::this_thread::sleep_for(30s);
    return 0;
  });
  ASSERT_TRUE(pid.ok());
  close(ready[1]);
  char byte;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  close(ready[0]);
  const auto start = std::chrono::steady_clock::now();
  auto end = StopChild(pid.value(), 1500ms);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(end.has_value());
  EXPECT_TRUE(end->killed);
  EXPECT_EQ(end->exit_code, 128 + SIGKILL);
  EXPECT_GE(seconds, 1.4);
  EXPECT_LT(seconds, 10.0);
}

TEST(StopChild, APidThatIsNotAChildIsNotWaitedFor) {
  auto pid = SpawnFunction([] { return 0; });
  ASSERT_TRUE(pid.ok());
  ASSERT_TRUE(WaitChild(pid.value()).ok());  // reaped: no longer a child
  EXPECT_FALSE(StopChild(pid.value(), 200ms).has_value());
}

// A grandchild spawned by a child dies (SIGTERM) when that child is SIGKILLed.
TEST(SpawnProgram, TheChildDiesWithItsParent) {
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  auto parent = SpawnFunction([&] {
    close(pipe_fds[0]);
    auto child = SpawnProgram("/bin/sleep", {"sleep", "30"});
    const pid_t pid = child.ok() ? child.value() : -1;
    (void)!write(pipe_fds[1], &pid, sizeof pid);
    std::this_thread::sleep_for(30s);
    return 0;
  });
  ASSERT_TRUE(parent.ok());
  close(pipe_fds[1]);
  pid_t grandchild = -1;
  ASSERT_EQ(read(pipe_fds[0], &grandchild, sizeof grandchild), static_cast<ssize_t>(sizeof grandchild));
  close(pipe_fds[0]);
  ASSERT_GT(grandchild, 0);
  ASSERT_EQ(kill(grandchild, 0), 0) << "the grandchild is not running";
  kill(parent.value(), SIGKILL);
  ASSERT_TRUE(WaitChild(parent.value()).ok());
  // The grandchild was reparented (to init or a subreaper) and got SIGTERM: gone within seconds.
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    std::this_thread::sleep_for(50ms);
    gone = kill(grandchild, 0) != 0;
    if (!gone) {  // a zombie of a subreaper counts as gone: check its state
      std::ifstream stat("/proc/" + std::to_string(grandchild) + "/stat");
      std::string pid_text, comm, state;
      stat >> pid_text >> comm >> state;
      gone = state == "Z";
    }
  }
  EXPECT_TRUE(gone) << "the grandchild outlived its parent";
  if (!gone) kill(grandchild, SIGKILL);
}

}  // namespace
}  // namespace chainlab
