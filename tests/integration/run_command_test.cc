// `chainlab run` end to end on the small campaign (master and local worker processes, a real
// SQLite file, real ODE), and the errors of `run`, `status` and `master` that a user meets first.
#include <regex>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

class RunCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string db_ = dir_.File("campaign.db");
};

TEST_F(RunCommandTest, RunsTheSmallCampaignToCompletionAndResumesAFinishedOneAtOnce) {
  RunResult run = RunChainlab({"run", "--db", db_, "--config", config_, "-j", "2", "-q"}, 90s);
  ASSERT_EQ(run.code(), 0) << run.Describe();

  // The summary table: a header, a line per regime and trial, the total. The trials at 0.0 and 1.0 m
  // are the paper's trials 1 and 3 (campaign/campaign_config.h TrialNumbers).
  EXPECT_NE(run.out.find("campaign 'small' (seed 7"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("regime"), std::string::npos) << run.out;
  for (const char* line : {R"(I\s+quadruped\s+1\s+0\.00\s+2\s+2\s)", R"(I\s+quadruped\s+3\s+1\.00\s+2\s+2\s)",
                           R"(II\s+hexapod\s+1\s+0\.00\s+2\s+2\s)", R"(II\s+hexapod\s+3\s+1\.00\s+2\s+2\s)"}) {
    EXPECT_TRUE(std::regex_search(run.out, std::regex(std::string("(^|\n)") + line)))
        << "no line /" << line << "/ in:\n"
        << run.out;
  }
  EXPECT_NE(run.out.find("8 of 8 runs done"), std::string::npos) << run.out;

  // The database answers SQL.
  std::string error;
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM run_state WHERE status = 'done'", &error), 8) << error;
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM run_state", &error), 8) << error;
  EXPECT_GT(QueryInt(db_, "SELECT sum(evaluations) FROM run_state", &error).value_or(0), 0) << error;
  EXPECT_EQ(QueryText(db_, "PRAGMA integrity_check"), "ok");

  RunResult status = RunChainlab({"status", "--db", db_}, 30s);
  ASSERT_EQ(status.code(), 0) << status.Describe();
  EXPECT_NE(status.out.find("8 of 8 runs done"), std::string::npos) << status.out;
  const std::string hash = LineageHash(db_, &error);
  ASSERT_FALSE(hash.empty()) << error;

  // Running the finished campaign again: nothing to do, exit 0 at once, nothing changed.
  RunResult again = RunChainlab({"run", "--db", db_, "-j", "2", "-q"}, 30s);
  EXPECT_EQ(again.code(), 0) << again.Describe();
  EXPECT_LT(again.seconds, 5.0) << again.Describe();
  EXPECT_NE(again.out.find("8 of 8 runs done"), std::string::npos) << again.out;
  EXPECT_EQ(LineageHash(db_), hash);

  // Another config on this database is refused, naming the problem.
  RunResult demo = RunChainlab({"run", "--db", db_, "--config", "demo", "-j", "1", "-q"}, 30s);
  EXPECT_NE(demo.code(), 0) << demo.Describe();
  EXPECT_NE(demo.err.find("another config"), std::string::npos) << demo.Describe();
  EXPECT_EQ(LineageHash(db_), hash);
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM run_state WHERE status = 'done'"), 8);
}

TEST_F(RunCommandTest, StatusOfAMissingDatabaseFailsClearly) {
  for (const std::string& missing : {std::string("/nonexistent"), dir_.File("missing.db")}) {
    RunResult status = RunChainlab({"status", "--db", missing}, 30s);
    EXPECT_EQ(status.code(), 2) << status.Describe();
    EXPECT_NE(status.err.find("no database at '" + missing + "'"), std::string::npos) << status.Describe();
    EXPECT_FALSE(FileExists(missing)) << "status created " << missing;
  }
}

TEST_F(RunCommandTest, AConfigWithAnUnknownKeyFailsWithExit2NamingTheKey) {
  const std::string broken = dir_.File("broken.toml");
  WriteFile(broken, SmallConfig() + "[rules]\nintegrater = \"rk4\"\n");
  RunResult run = RunChainlab({"run", "--db", db_, "--config", broken, "-j", "1", "-q"}, 30s);
  EXPECT_EQ(run.code(), 2) << run.Describe();
  EXPECT_NE(run.err.find("rules.integrater"), std::string::npos) << run.Describe();
  EXPECT_NE(run.err.find("unknown key"), std::string::npos) << run.Describe();
  EXPECT_FALSE(FileExists(db_)) << "a refused config left a database behind";
}

TEST_F(RunCommandTest, RunRefusesConfirmMachines2WhoseSecondMachineCouldNeverConnect) {
  RunResult run = RunChainlab({"run", "--db", db_, "--config", config_, "--confirm-machines", "2", "-j", "1", "-q"}, 30s);
  EXPECT_EQ(run.code(), 2) << run.Describe();
  EXPECT_NE(run.err.find("--confirm-machines 2: every worker of `chainlab run` is this machine's"), std::string::npos)
      << run.Describe();
  EXPECT_FALSE(FileExists(db_)) << "a refused run left a database behind";
}

TEST_F(RunCommandTest, MasterRefusesANonLoopbackBindWithoutInsecure) {
  RunResult master = RunChainlab({"master", "--bind", "tcp://0.0.0.0:0", "--db", db_, "--create", "--config", config_, "-q"}, 30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("--insecure"), std::string::npos) << master.Describe();
  EXPECT_FALSE(FileExists(db_)) << "a refused master left a database behind";
}

}  // namespace
}  // namespace chainlab::itest
