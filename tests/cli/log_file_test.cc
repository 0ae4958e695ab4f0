// --log-file: `chainlab run` writes the master's and its workers' lines to one file, appended to
// session after session; a command's closing error ends up in it; a file that cannot be opened is
// an error before anything starts.
#include <string>

#include <gtest/gtest.h>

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
  RunResult r = RunChainlab({"master", "--db", dir.File("c.db"), "--config", dir.File("missing.toml"), "--log-file", log},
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

}  // namespace
}  // namespace chainlab::itest
