// Growing a campaign (campaign/growth.h, `chainlab grow`): real masters and workers run a small
// campaign with a smaller budget, fewer runs per trial or fewer trials, `chainlab grow` raises it, and the resumed
// campaign ends with the lineage hash of the campaign created with the larger numbers, speculation
// and a SIGKILLed master in between. What cannot grow is refused, naming the field, and changes nothing.
#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// The small campaign's TOML with `from` replaced by `to` (e.g. "per_run = 8000" -> "per_run = 4000").
std::string SmallWith(const std::string& from, const std::string& to) {
  std::string text = SmallConfig();
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("small.toml has no '" + from + "'");
  return text.replace(at, from.size(), to);
}

class GrowthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  std::string Reference() {
    return RunForLineageHash(dir_.File("reference.db"), {"--config", config_, "-j", "2", "-q"}, "8 of 8 runs done",
                             240s);
  }

  // `chainlab run --db DB ...` to its end.
  void Run(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"run"};
    all.insert(all.end(), args.begin(), args.end());
    const RunResult run = RunChainlab(all, 240s);
    ASSERT_EQ(run.code(), 0) << run.Describe();
  }

  // Resumes DB, SIGKILLs its master after `kill_after` (if it has not finished), resumes it to the end.
  void ResumeWithAKill(const std::string& db, milliseconds kill_after) {
    Process first = SpawnChainlab({"run", "--db", db, "-j", "2", "-q"}, dir_.File("first.out"), dir_.File("first.err"));
    if (!first.Wait(kill_after).has_value()) {
      first.Signal(SIGKILL);
      ASSERT_TRUE(first.Wait(10s).has_value());
    }
    Run({"--db", db, "-j", "2", "-q"});
  }

  RunResult Grow(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"grow"};
    all.insert(all.end(), args.begin(), args.end());
    return RunChainlab(all, 60s);
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
};

TEST_F(GrowthTest, ALargerStepsBudgetGivesTheLineageOfTheCampaignCreatedWithIt) {
  const std::string reference = Reference();
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("budget.db");
  const std::string half = dir_.File("half.toml");
  WriteFile(half, SmallWith("per_run = 8000", "per_run = 4000"));
  Run({"--db", db, "--config", half, "-j", "2", "-q"});  // every run finishes at 4,000 steps
  const RunResult grow = Grow({"--db", db, "--per-run", "8000"});
  ASSERT_EQ(grow.code(), 0) << grow.Describe();
  EXPECT_NE(grow.out.find("grew budget.per_run: 4000.0 -> 8000.0"), std::string::npos) << grow.out;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE status = 'done'").value_or(-1), 0)
      << "every finished run continues from the phase it stopped in";
  ResumeWithAKill(db, 2s);
  EXPECT_EQ(LineageHash(db), reference);
  const RunResult status = RunChainlab({"status", "--db", db}, 30s);
  EXPECT_NE(status.out.find("budget.per_run 4000.0 -> 8000.0"), std::string::npos) << status.out;
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM campaign_changes").value_or(0), 1);
}

TEST_F(GrowthTest, MoreRunsPerTrialGiveTheLineageOfTheCampaignCreatedWithThem) {
  const std::string reference = Reference();
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("runs.db");
  const std::string one = dir_.File("one.toml");
  WriteFile(one, SmallWith("runs_per_trial = 2", "runs_per_trial = 1"));
  // Stopped half way: some runs done, some not, when the runs are added.
  Process first = SpawnChainlab({"run", "--db", db, "--config", one, "-j", "2", "-q"}, dir_.File("a.out"),
                                dir_.File("a.err"));
  if (!first.Wait(2500ms).has_value()) {
    first.Signal(SIGTERM);
    ASSERT_TRUE(first.Wait(30s).has_value());
  }
  const RunResult grow = Grow({"--db", db, "--runs-per-trial", "2"});
  ASSERT_EQ(grow.code(), 0) << grow.Describe();
  EXPECT_EQ(QueryInt(db, "SELECT total_runs FROM campaign").value_or(0), 8);
  // Ids stay dense (regime, trial, index): old run 1 (regime I, trial 2) is run 2 now.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE run_id = 2 AND trial = 1 AND run_index = 0").value_or(0), 1);
  ResumeWithAKill(db, 2s);
  EXPECT_EQ(LineageHash(db), reference);
}

TEST_F(GrowthTest, AddedTrialsGiveTheLineageOfTheCampaignCreatedWithThem) {
  const std::string reference = Reference();
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("trials.db");
  const std::string one = dir_.File("one-trial.toml");
  WriteFile(one, SmallWith("initial_distances = [0.0, 1.0]", "initial_distances = [0.0]"));
  // Stopped part way (some runs done, some not), then the trial at 1.0 m appended.
  Process first = SpawnChainlab({"run", "--db", db, "--config", one, "-j", "2", "-q"}, dir_.File("t.out"),
                                dir_.File("t.err"));
  if (!first.Wait(2500ms).has_value()) {
    first.Signal(SIGTERM);
    ASSERT_TRUE(first.Wait(30s).has_value());
  }
  const RunResult grow = Grow({"--db", db, "--add-trials", "1.0"});
  ASSERT_EQ(grow.code(), 0) << grow.Describe();
  EXPECT_NE(grow.out.find("grew campaign.initial_distances: [ 0.0 ] -> [ 0.0, 1.0 ]"), std::string::npos) << grow.out;
  EXPECT_EQ(QueryInt(db, "SELECT total_runs FROM campaign").value_or(0), 8);
  // Ids stay dense (regime, trial, index): old run 2 (regime II, trial 1, index 0) is run 4 now, and
  // the new trial's runs of regime I are runs 2 and 3.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE run_id = 4 AND regime = 1 AND trial = 0").value_or(0), 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE run_id IN (2, 3) AND trial = 1 AND initial_distance = 1.0 "
                         "AND status = 'initial' AND generation = 0")
                .value_or(0),
            2);
  const RunResult again = Grow({"--db", db, "--add-trials", "0.0"});
  EXPECT_EQ(again.code(), 2) << again.Describe();
  EXPECT_NE(again.err.find("already has a trial at 0.0 m"), std::string::npos) << again.err;
  ResumeWithAKill(db, 2s);
  EXPECT_EQ(LineageHash(db), reference);
}

TEST_F(GrowthTest, WhatCannotGrowIsRefusedNamingTheFieldAndNothingChanges) {
  const std::string db = dir_.File("refuse.db");
  Run({"--db", db, "--config", config_, "-j", "2", "-q"});
  const std::string before = LineageHash(db);
  struct Case {
    std::string from, to, field;
  };
  const std::vector<Case> cases = {
      {"seed = 7", "seed = 8", "campaign.seed"},
      {"per_run = 8000", "per_run = 6000", "budget.per_run"},
      {"runs_per_trial = 2", "runs_per_trial = 1", "campaign.runs_per_trial"},
      {"initial_distances = [0.0, 1.0]", "initial_distances = [0.0, 1.5]", "campaign.initial_distances"},
      {"failure_generations = 20", "failure_generations = 30", "scaffold.failure_generations"},
      {"unit = \"steps\"\nper_run = 8000", "unit = \"cpu_seconds\"\nper_run = 8000", "budget.unit"},
  };
  for (const Case& c : cases) {
    const std::string path = dir_.File("other.toml");
    WriteFile(path, SmallWith(c.from, c.to));
    const RunResult grow = Grow({"--db", db, "--config", path});
    EXPECT_EQ(grow.code(), 2) << c.field << ": " << grow.Describe();
    EXPECT_NE(grow.err.find(c.field + ":"), std::string::npos) << c.field << ": " << grow.err;
  }
  const RunResult smaller = Grow({"--db", db, "--per-run", "100"});
  EXPECT_EQ(smaller.code(), 2);
  EXPECT_NE(smaller.err.find("budget.per_run: 8000.0 -> 100.0: a budget can only grow"), std::string::npos)
      << smaller.err;
  // A foreign database, and no database at all.
  const std::string foreign = dir_.File("foreign.db");
  ASSERT_EQ(std::system(("sqlite3 " + foreign + " 'CREATE TABLE t (x); INSERT INTO t VALUES (1)'").c_str()), 0);
  const RunResult other = Grow({"--db", foreign, "--per-run", "9000"});
  EXPECT_EQ(other.code(), 2);
  EXPECT_NE(other.err.find("another application"), std::string::npos) << other.err;
  EXPECT_EQ(Grow({"--db", dir_.File("none.db"), "--per-run", "9000"}).code(), 2);
  // A campaign of another robot model (the model fingerprint written over, as an older chainlab's).
  const std::string older = dir_.File("older.db");
  Run({"--db", older, "--config", config_, "-j", "2", "-q"});
  ASSERT_EQ(std::system(("sqlite3 " + older + " \"UPDATE campaign SET model_fingerprint = '00000000000000aa'\"").c_str()),
            0);
  const RunResult model = Grow({"--db", older, "--per-run", "9000"});
  EXPECT_EQ(model.code(), 2);
  EXPECT_NE(model.err.find("made with robot model 00000000000000aa"), std::string::npos) << model.err;
  EXPECT_EQ(LineageHash(db), before);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM campaign_changes").value_or(-1), 0);
}

TEST_F(GrowthTest, AMasterRunningOnTheDatabaseKeepsGrowAndASecondMasterOut) {
  const std::string db = dir_.File("busy.db");
  const std::string endpoint_file = dir_.File("endpoint.txt");
  Process master = SpawnMaster(db, "tcp://127.0.0.1:*", endpoint_file, {"--create", "--config", config_}, dir_.File("m.out"),
                               dir_.File("m.err"));
  ASSERT_TRUE(WaitForEndpoint(master, endpoint_file).has_value()) << master.Log();
  const RunResult grow = Grow({"--db", db, "--per-run", "9000"});
  EXPECT_EQ(grow.code(), 2) << grow.Describe();
  EXPECT_NE(grow.err.find("pid " + std::to_string(master.pid())), std::string::npos) << grow.err;
  const RunResult second = RunChainlab({"run", "--db", db, "-j", "1", "-q"}, 30s);
  EXPECT_EQ(second.code(), 2) << second.Describe();
  EXPECT_NE(second.err.find("is being written by another chainlab"), std::string::npos) << second.err;
  master.Signal(SIGTERM);
  ASSERT_TRUE(master.Wait(20s).has_value());
  EXPECT_EQ(Grow({"--db", db, "--per-run", "9000"}).code(), 0) << "the lock outlived its master";
}

}  // namespace
}  // namespace chainlab::itest
