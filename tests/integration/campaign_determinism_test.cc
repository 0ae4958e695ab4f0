// A campaign's decisions do not depend on how it was run: the same small campaign gives the same
// lineage hash (`chainlab status --lineage-hash`) with one or three evaluator processes, when its
// master is SIGKILLed at random moments and resumed from the database, and when a standalone
// master is SIGKILLed and restarted on the same port while its worker keeps running.
#include <random>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

class CampaignDeterminismTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  // Runs the small campaign uninterrupted into `db` and returns its lineage hash.
  std::string ReferenceHash(const std::string& db, const std::string& processes) {
    return RunForLineageHash(db, {"--config", config_, "-j", processes, "-q"}, "8 of 8 runs done", 120s);
  }

  void ExpectComplete(const std::string& db) {
    RunResult status = RunChainlab({"status", "--db", db}, 30s);
    EXPECT_EQ(status.code(), 0) << status.Describe();
    EXPECT_NE(status.out.find("8 of 8 runs done"), std::string::npos) << status.out;
    EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM run_state WHERE status = 'done'"), 8);
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
};

TEST_F(CampaignDeterminismTest, OneAndThreeEvaluatorProcessesGiveTheSameLineage) {
  const std::string one = ReferenceHash(dir_.File("one.db"), "1");
  const std::string three = ReferenceHash(dir_.File("three.db"), "3");
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, three);
  ExpectComplete(dir_.File("one.db"));
  ExpectComplete(dir_.File("three.db"));
}

TEST_F(CampaignDeterminismTest, MasterKilledAtRandomMomentsResumesToTheSameLineage) {
  const std::string reference = ReferenceHash(dir_.File("reference.db"), "2");
  ASSERT_FALSE(reference.empty());

  // Kill moments from a fixed seed: 1.5 to 3 s after each (re)start. With one evaluator process
  // the campaign needs ~10 s, so the kills land before it completes.
  std::mt19937 rng(20080101);
  std::uniform_int_distribution<int> moment_ms(1500, 3000);
  const std::string db = dir_.File("killed.db");
  int kills = 0;
  bool complete = false;
  for (int attempt = 0; attempt < 3 && !complete; ++attempt) {
    const int delay = moment_ms(rng);
    std::vector<std::string> args = {"run", "--db", db, "-j", "1", "-q"};
    if (attempt == 0) args = {"run", "--db", db, "--config", config_, "-j", "1", "-q"};
    const std::string err = dir_.File("run" + std::to_string(attempt) + ".err");
    Process run = SpawnChainlab(args, dir_.File("run" + std::to_string(attempt) + ".out"), err);
    if (auto exit = run.Wait(milliseconds(delay))) {
      ASSERT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << run.Log();
      complete = true;
      break;
    }
    run.Signal(SIGKILL);
    auto exit = run.Wait(10s);
    ASSERT_TRUE(exit.has_value()) << "a SIGKILLed master did not end";
    EXPECT_EQ(exit->signal, SIGKILL) << exit->Describe();
    ++kills;
    std::cerr << "master SIGKILLed " << delay << " ms after start " << attempt << "\n";
    // The database stays readable between the kills.
    RunResult status = RunChainlab({"status", "--db", db}, 30s);
    EXPECT_EQ(status.code(), 0) << "after kill " << kills << " at " << delay << " ms: " << status.Describe();
  }
  EXPECT_GE(kills, 2) << "the campaign completed before the master could be killed twice";

  if (!complete) {
    RunResult resume = RunChainlab({"run", "--db", db, "-j", "1", "-q"}, 120s);
    ASSERT_EQ(resume.code(), 0) << resume.Describe();
    EXPECT_NE(resume.out.find("8 of 8 runs done"), std::string::npos) << resume.out;
  }
  EXPECT_EQ(LineageHash(db), reference) << "after " << kills << " kills";
  ExpectComplete(db);
  EXPECT_EQ(QueryText(db, "PRAGMA integrity_check"), "ok");
}

TEST_F(CampaignDeterminismTest, MasterRestartedOnTheSamePortWhileTheWorkerKeepsRunning) {
  const std::string reference = ReferenceHash(dir_.File("reference.db"), "2");
  ASSERT_FALSE(reference.empty());

  const std::string db = dir_.File("restarted.db");
  const std::string endpoint_file = dir_.File("endpoint.txt");
  auto start_master = [&](int index, const std::string& bind, bool create) {
    std::vector<std::string> extra;
    if (create) extra = {"--create", "--config", config_};
    return SpawnMaster(db, bind, endpoint_file, extra, dir_.File("master" + std::to_string(index) + ".out"),
                       dir_.File("master" + std::to_string(index) + ".err"));
  };

  Process master = start_master(0, "tcp://127.0.0.1:*", true);
  const std::optional<std::string> endpoint = WaitForEndpoint(master, endpoint_file);
  ASSERT_TRUE(endpoint.has_value()) << master.Log();
  const std::string port = PortOf(*endpoint);
  ASSERT_FALSE(port.empty()) << *endpoint;

  Process worker = SpawnChainlab(
      {"worker", "--connect", *endpoint, "-j", "2", "--heartbeat-ms", "200", "--master-timeout-ms", "2000"},
      dir_.File("worker.out"), dir_.File("worker.err"));

  std::mt19937 rng(19);
  std::uniform_int_distribution<int> moment_ms(1500, 3000);
  int kills = 0;
  bool complete = false;
  for (int restart = 1; restart <= 2; ++restart) {
    const int delay = moment_ms(rng);
    if (auto exit = master.Wait(milliseconds(delay))) {
      ASSERT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
      complete = true;
      break;
    }
    master.Signal(SIGKILL);
    ASSERT_TRUE(master.Wait(10s).has_value()) << "a SIGKILLed master did not end";
    ++kills;
    std::cerr << "master SIGKILLed " << delay << " ms after start " << restart - 1 << "\n";
    ASSERT_TRUE(worker.Running()) << "the worker ended with its master: " << worker.exit()->Describe() << "\n"
                                  << worker.Log();
    // The same port again: the worker's endpoint must stay valid.
    master = start_master(restart, "tcp://127.0.0.1:" + port, false);
    const std::optional<std::string> again = WaitForEndpoint(master, endpoint_file);
    ASSERT_TRUE(again.has_value()) << "restarted master did not bind port " << port << ": " << master.Log();
    EXPECT_EQ(*again, *endpoint);
  }
  ASSERT_GE(kills, 1) << "the campaign completed before the master could be killed";

  if (!complete) {
    auto exit = master.Wait(120s);
    ASSERT_TRUE(exit.has_value()) << "the restarted master did not complete the campaign:\n" << master.Log();
    ASSERT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  }
  // The worker rejoined the restarted master by itself.
  EXPECT_NE(master.Log().find("joined (1 slot)"), std::string::npos) << master.Log();
  EXPECT_NE(master.Log().find("campaign complete"), std::string::npos) << master.Log();
  ASSERT_TRUE(worker.Running()) << worker.exit()->Describe() << "\n" << worker.Log();

  // The worker outlives its master (it waits for another one) and stops on SIGTERM.
  const pid_t supervisor = worker.pid();
  worker.Signal(SIGTERM);
  auto worker_exit = worker.Wait(10s);
  ASSERT_TRUE(worker_exit.has_value()) << "worker did not stop on SIGTERM";
  EXPECT_TRUE(worker_exit->exited && worker_exit->code == 0) << worker_exit->Describe();
  EXPECT_TRUE(WaitNoChildren(supervisor, 5s));

  EXPECT_EQ(LineageHash(db), reference) << "after " << kills << " master restarts";
  ExpectComplete(db);
}

}  // namespace
}  // namespace chainlab::itest
