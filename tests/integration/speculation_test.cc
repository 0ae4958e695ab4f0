// Speculative evaluation leaves no trace in the lineage (docs/speculation.md): a steps-budget
// campaign of fewer runs than slots, run with speculation 1, 2, 4 and 8 on one and three evaluator
// processes, always gives the lineage hash of the run without speculation; so does K = 4 with the
// master SIGKILLed three times and restarted on its port, and an evaluator process killed, while a
// standalone worker keeps going.
#include <random>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

// Two runs (quadruped and hexapod, d = 0.5 m) of about 800 evaluations between them: with three
// evaluator processes every one has work only if the runs evaluate ahead (with one, the two runs
// fill its slot and prefetch: mandatory work first, no speculation).
std::string TwoRuns(int steps_per_run) {
  return R"(
[campaign]
name = "speculation"
seed = 31
regimes = ["quadruped", "hexapod"]
initial_distances = [0.5]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = )" +
         std::to_string(steps_per_run) + R"(
[scaffold]
failure_generations = 20
)";
}

class SpeculationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, TwoRuns(10000));
    WriteFile(long_config_, TwoRuns(40000));  // long enough for three kills
  }

  // Runs the campaign uninterrupted into a new database and returns its lineage hash.
  std::string HashOf(const std::string& name, const std::string& speculation, const std::string& processes,
                     const std::string& config) {
    return RunForLineageHash(dir_.File(name + ".db"),
                             {"--config", config, "-j", processes, "-q", "--speculation", speculation},
                             "2 of 2 runs done", 180s);
  }

  long long Total(const std::string& name, const std::string& column) {
    return QueryInt(dir_.File(name + ".db"), "SELECT total(" + column + ") FROM runs").value_or(-1);
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("two.toml");
  const std::string long_config_ = dir_.File("two-long.toml");
};

TEST_F(SpeculationTest, EveryWindowAndWorkerCountGivesTheLineageOfOneAtATime) {
  const std::string reference = HashOf("k1-j1", "1", "1", config_);
  ASSERT_FALSE(reference.empty());
  EXPECT_EQ(Total("k1-j1", "speculative_dispatched"), 0);
  for (const char* k : {"1", "2", "4", "8"}) {
    for (const char* j : {"1", "3"}) {
      const std::string name = std::string("k") + k + "-j" + j;
      if (name == "k1-j1") continue;
      EXPECT_EQ(HashOf(name, k, j, config_), reference) << "speculation " << k << ", " << j << " evaluator processes";
      if (std::string(k) != "1" && std::string(j) == "3") {
        EXPECT_GT(Total(name, "speculative_applied"), 0) << name << ": nothing was evaluated ahead";
        EXPECT_EQ(Total(name, "speculative_dispatched"),
                  Total(name, "speculative_applied") + Total(name, "speculative_wasted"))
            << name << ": every speculative evaluation is applied or wasted at the end";
      }
    }
  }
  // The same number of applied evaluations whatever the window: waste is counted apart.
  EXPECT_EQ(Total("k8-j3", "evaluations"), Total("k1-j1", "evaluations"));
  EXPECT_EQ(Total("k8-j3", "steps_spent"), Total("k1-j1", "steps_spent"));
  RunResult status = RunChainlab({"status", "--db", dir_.File("k4-j3.db")}, 30s);
  EXPECT_NE(status.out.find("speculation: "), std::string::npos) << status.out;
}

TEST_F(SpeculationTest, KilledMastersAndAKilledEvaluatorChangeNothing) {
  const std::string reference = HashOf("reference", "1", "2", long_config_);
  ASSERT_FALSE(reference.empty());

  const std::string db = dir_.File("killed.db");
  const std::string endpoint_file = dir_.File("endpoint.txt");
  auto start_master = [&](int index, const std::string& bind, bool create) {
    std::vector<std::string> extra = {"--speculation", "4"};
    if (create) extra.insert(extra.end(), {"--create", "--config", long_config_});
    return SpawnMaster(db, bind, endpoint_file, extra, dir_.File("master" + std::to_string(index) + ".out"),
                       dir_.File("master" + std::to_string(index) + ".err"));
  };
  Process master = start_master(0, "tcp://127.0.0.1:*", true);
  const std::optional<std::string> endpoint = WaitForEndpoint(master, endpoint_file);
  ASSERT_TRUE(endpoint.has_value()) << master.Log();
  const std::string port = PortOf(*endpoint);
  Process worker = SpawnChainlab(
      {"worker", "--connect", *endpoint, "-j", "3", "--heartbeat-ms", "200", "--master-timeout-ms", "2000"},
      dir_.File("worker.out"), dir_.File("worker.err"));

  std::mt19937 rng(44);
  std::uniform_int_distribution<int> moment_ms(700, 1500);
  int kills = 0;
  bool complete = false;
  for (int restart = 1; restart <= 3; ++restart) {
    if (auto exit = master.Wait(milliseconds(moment_ms(rng)))) {
      ASSERT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
      complete = true;
      break;
    }
    master.Signal(SIGKILL);
    ASSERT_TRUE(master.Wait(10s).has_value()) << "a SIGKILLed master did not end";
    ++kills;
    if (restart == 2) {  // and one evaluator process dies too: the supervisor restarts it
      const std::vector<pid_t> evaluators = ChildrenOf(worker.pid());
      ASSERT_FALSE(evaluators.empty());
      kill(evaluators.front(), SIGKILL);
    }
    master = start_master(restart, "tcp://127.0.0.1:" + port, false);
    ASSERT_TRUE(WaitForEndpoint(master, endpoint_file).has_value()) << master.Log();
  }
  EXPECT_EQ(kills, 3) << "the campaign completed before the master could be killed three times";
  if (!complete) {
    auto exit = master.Wait(180s);
    ASSERT_TRUE(exit.has_value()) << "the restarted master did not complete the campaign:\n" << master.Log();
    ASSERT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  }
  EXPECT_NE(worker.Log().find("restarting"), std::string::npos) << "the killed evaluator was not restarted:\n"
                                                                << worker.Log();
  worker.Signal(SIGTERM);
  EXPECT_TRUE(worker.Wait(10s).has_value());
  EXPECT_EQ(LineageHash(db), reference) << "after " << kills << " master kills and a killed evaluator";
  EXPECT_GT(QueryInt(db, "SELECT total(speculative_applied) FROM runs").value_or(0), 0);
  EXPECT_EQ(QueryText(db, "PRAGMA integrity_check"), "ok");
}

}  // namespace
}  // namespace chainlab::itest
