// --log-file: `chainlab run` writes the master's and its workers' lines to one file, appended to
// session after session, the progress line included; a command's closing error ends up in it; a
// file that cannot be opened is an error before anything starts. Every line has the time in UTC with
// its zone, whatever the machine's zone; --log-format json makes every line one JSON object; SIGHUP
// reopens the log file (logrotate's habit) and, without one, stops the master as SIGTERM does.
#include <signal.h>
#include <stdlib.h>

#include <ctime>
#include <set>
#include <thread>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

std::size_t Count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

TEST(LogFile, RunWritesTheMastersAndItsWorkersLinesAndAppendsSessionAfterSession) {
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string db = dir.File("campaign.db"), log = dir.File("campaign.log");
  RunResult first = RunChainlab({"run", "--db", db, "--config", dir.File("small.toml"), "-j", "2", "-q",
                                 "--log-file", log}, 180s);
  ASSERT_EQ(first.code(), 0) << first.Describe();
  const std::string text = ReadFile(log);
  // The master's lines, its supervisor's and both evaluators' (each line's role says whose).
  EXPECT_NE(text.find("[info] created campaign 'small'"), std::string::npos) << text;
  EXPECT_NE(text.find("campaign complete"), std::string::npos) << text;
  EXPECT_NE(text.find("[worker supervisor "), std::string::npos) << text;
  EXPECT_GE(Count(text, "joined campaign 'small'"), 2u) << text;
  // Every stderr line of the master is in the file too, once (no line copied by a fork).
  EXPECT_EQ(Count(text, "created campaign 'small'"), 1u) << text;
  EXPECT_EQ(Count(first.err, "created campaign 'small'"), 1u) << first.Describe();

  // A second session (the campaign is complete: it resumes and ends at once) appends.
  RunResult second = RunChainlab({"run", "--db", db, "-j", "1", "-q", "--log-file", log}, 60s);
  ASSERT_EQ(second.code(), 0) << second.Describe();
  const std::string both = ReadFile(log);
  ASSERT_GE(both.size(), text.size());
  EXPECT_EQ(both.substr(0, text.size()), text) << "the first session's lines were rewritten";
  EXPECT_NE(both.find("resuming campaign 'small'", text.size()), std::string::npos) << both;
}

TEST(LogFile, ACommandsClosingErrorIsInTheFile) {
  TempDir dir;
  const std::string log = dir.File("master.log");
  RunResult r = RunChainlab({"master", "--db", dir.File("c.db"), "--create", "--config", dir.File("missing.toml"), "--log-file", log},
                            30s);
  EXPECT_EQ(r.code(), 2) << r.Describe();
  const std::string text = ReadFile(log);
  EXPECT_NE(text.find("[error] chainlab master: error: "), std::string::npos) << text;
  EXPECT_NE(text.find("missing.toml"), std::string::npos) << text;
}

TEST(LogFile, AFileThatCannotBeOpenedIsAnErrorBeforeAnythingStarts) {
  TempDir dir;
  RunResult r = RunChainlab({"run", "--db", dir.File("c.db"), "--config", "demo", "--log-file",
                             dir.File("no-such-folder/x.log")}, 30s);
  EXPECT_EQ(r.code(), 2) << r.Describe();
  EXPECT_NE(r.err.find("--log-file " + dir.File("no-such-folder/x.log") + ": cannot open it for appending"),
            std::string::npos) << r.Describe();
  EXPECT_FALSE(FileExists(dir.File("c.db"))) << "a database was made before the log file was checked";
  RunResult w = RunChainlab({"worker", "--connect", "tcp://127.0.0.1:9", "--log-file", dir.File("no-such-folder/w.log")},
                            30s);
  EXPECT_EQ(w.code(), 2) << w.Describe();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// "2026-12-24T21:22:37.700Z" as Unix seconds (UTC), or -1.
double UtcSeconds(const std::string& stamp) {
  std::tm tm{};
  if (strptime(stamp.c_str(), "%Y-%m-%dT%H:%M:%S", &tm) == nullptr) return -1;
  return static_cast<double>(timegm(&tm));
}

// The machine's zone set far from UTC for the chainlab processes this test starts (they inherit it).
class FarZone {
 public:
  FarZone() { setenv("TZ", "Asia/Kathmandu", 1); }  // UTC+05:45: no hour of it is UTC's
  ~FarZone() { unsetenv("TZ"); }
};

TEST(LogFile, EveryLineHasItsTimeInUtcWithTheZoneAndTheProgressLineIsInTheFile) {
  FarZone zone;
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string log = dir.File("campaign.log");
  const double before = static_cast<double>(std::time(nullptr));
  // No -q: the progress line every 2 s, and the last one at the end.
  RunResult run = RunChainlab({"run", "--db", dir.File("c.db"), "--config", dir.File("small.toml"), "-j", "2",
                               "--log-file", log}, 180s);
  const double after = static_cast<double>(std::time(nullptr));
  ASSERT_EQ(run.code(), 0) << run.Describe();
  const std::regex stamped(R"(^\[(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d)\.\d{3}Z\] .*)");
  const std::vector<std::string> lines = Lines(ReadFile(log));
  ASSERT_GE(lines.size(), 5u);
  for (const std::string& line : lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, stamped)) << line;
    const double at = UtcSeconds(m[1].str());
    EXPECT_GE(at, before - 2) << "not UTC: " << line;
    EXPECT_LE(at, after + 2) << "not UTC: " << line;
  }
  // stderr's lines are stamped the same way (the master's and the workers' alike).
  for (const std::string& line : Lines(run.err)) EXPECT_TRUE(std::regex_match(line, stamped)) << line;
  EXPECT_FALSE(LinesWith(ReadFile(log), {"[info] [master] runs: 0 active, 8 done | "}).empty()) << ReadFile(log);
}

TEST(LogFile, JsonFormatMakesEveryLineOneObjectWithTimeLevelComponentMessageAndTheLinesFields) {
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string log = dir.File("campaign.log");
  RunResult run = RunChainlab({"run", "--db", dir.File("c.db"), "--config", dir.File("small.toml"), "-j", "2",
                               "--log-file", log, "--log-format", "json"}, 180s);
  ASSERT_EQ(run.code(), 0) << run.Describe();
  std::set<std::string> components;
  bool progress_seen = false;
  for (const std::string& line : Lines(ReadFile(log) + run.err)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << "not one JSON object: " << line;
    for (const char* key : {"time", "level", "component", "pid", "message"}) {
      EXPECT_TRUE(j.contains(key)) << key << " missing: " << line;
    }
    EXPECT_TRUE(std::regex_match(j.value("time", ""), std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)"))) << line;
    components.insert(j.value("component", ""));
    if (j.value("message", "").rfind("[master] runs: 0 active, 8 done", 0) == 0) {
      progress_seen = true;
      EXPECT_EQ(j.value("runs_done", -1), 8) << line;
      EXPECT_EQ(j.value("runs_active", -1), 0) << line;
      EXPECT_GT(j.value("evaluations", 0), 0) << line;
      EXPECT_TRUE(j.contains("budget_share")) << line;
    }
  }
  EXPECT_TRUE(progress_seen) << ReadFile(log);
  EXPECT_EQ(components, (std::set<std::string>{"master", "worker supervisor", "worker"}));
  // stdout keeps the summary table: only the log is JSON.
  EXPECT_NE(run.out.find("8 of 8 runs done"), std::string::npos) << run.Describe();
}

TEST(LogFile, SighupReopensTheLogFileAndTheMasterAndItsWorkersGoOn) {
  ProcessGuard guard;
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string db = dir.File("c.db"), log = dir.File("campaign.log");
  // A long campaign (the small one at 50 times its budget), so that it is still running after the
  // rotation; no -q: a progress line every 2 s.
  std::string config = SmallConfig();
  const std::size_t per_run = config.find("per_run");
  ASSERT_NE(per_run, std::string::npos);
  config.insert(config.find('\n', per_run), "00");
  WriteFile(dir.File("long.toml"), config);
  Process run = SpawnChainlab({"run", "--db", db, "--config", dir.File("long.toml"), "-j", "2", "--log-file", log},
                              dir.File("run.out"), dir.File("run.err"));
  ASSERT_TRUE(WaitForText(log, "joined campaign", 60s)) << run.Log();
  ASSERT_TRUE(WaitForText(log, "[master] runs:", 30s)) << run.Log();
  // logrotate: rename, then SIGHUP.
  std::filesystem::rename(log, log + ".1");
  run.Signal(SIGHUP);
  EXPECT_TRUE(WaitForText(log, "log file " + log + " reopened (SIGHUP)", 30s)) << run.Log();
  EXPECT_TRUE(WaitForText(log, "[master] runs:", 30s)) << ReadFile(log);
  const std::string rotated = ReadFile(log + ".1");
  EXPECT_EQ(rotated.find("reopened (SIGHUP)"), std::string::npos) << "the note belongs to the new file";
  EXPECT_TRUE(run.Running()) << "SIGHUP with a log file stopped the campaign: " << run.Log();
  run.Signal(SIGTERM);
  auto exit = run.Wait(60s);
  ASSERT_TRUE(exit.has_value());
  EXPECT_EQ(exit->code, 130) << run.Log();
  const std::string text = ReadFile(log);
  EXPECT_NE(text.find("database committed"), std::string::npos) << text;
  // The local workers (passed the SIGHUP) reopened theirs too: their stopping lines are in the new
  // file, after a note of their own.
  EXPECT_GE(CountOccurrences(text, "reopened (SIGHUP)"), 2) << text;
  EXPECT_FALSE(LinesWith(text, {"[worker supervisor ", "stopping"}).empty()) << text;
}

TEST(LogFile, SighupStopsAWorkerWithoutALogFileAndNotOneWithIt) {
  ProcessGuard guard;
  TempDir dir;
  for (bool with_file : {false, true}) {
    std::vector<std::string> args = {"worker", "--connect", "tcp://127.0.0.1:9", "-j", "1"};
    if (with_file) args.insert(args.end(), {"--log-file", dir.File("w.log")});
    const std::string err = dir.File(with_file ? "with-file.err" : "without-file.err");
    Process worker = SpawnChainlab(args, "", err);
    ASSERT_TRUE(WaitForText(err, "connecting to tcp://127.0.0.1:9", 30s)) << worker.Log();
    worker.Signal(SIGHUP);
    if (!with_file) {
      auto exit = worker.Wait(30s);
      ASSERT_TRUE(exit.has_value()) << "SIGHUP did not stop a worker without a log file";
      EXPECT_EQ(exit->code, 0) << worker.Log();
      continue;
    }
    // It must go on: its next line (the stop's, below) goes to the reopened file, after the note.
    std::this_thread::sleep_for(1s);
    EXPECT_TRUE(worker.Running()) << "SIGHUP stopped a worker with a log file: " << worker.Log();
    worker.Signal(SIGTERM);
    auto exit = worker.Wait(30s);
    ASSERT_TRUE(exit.has_value());
    EXPECT_EQ(exit->code, 0) << worker.Log();
    EXPECT_NE(ReadFile(dir.File("w.log")).find("reopened (SIGHUP)"), std::string::npos) << ReadFile(dir.File("w.log"));
  }
}

}  // namespace
}  // namespace chainlab::itest
