// The same bits on every CPU kind (README, "Determinism"): real masters and workers, some started as a
// CPU without AVX2 or FMA would run them (GLIBC_TUNABLES set from outside, Debian 12's names), give
// the small campaign's lineage of a plain start, and agree when they verify each other. A machine that
// computes other bits is refused at the door with its own reject code, counted as nobody's fault. A run
// that cannot progress says so; an evaluation longer than the master's worker timeout is answered.
#include <gtest/gtest.h>

#include "chainlab.pb.h"
#include "tests/integration/process_harness.h"
#include "worker/model_description.h"

#ifndef CHAINLAB_HOSTILE_WORKER
#error "CHAINLAB_HOSTILE_WORKER must be defined (the path of the hostile_worker test program)"
#endif

namespace chainlab::itest {
namespace {

// What glibc chooses on a CPU without AVX2, FMA or AVX (the names of glibc 2.26-2.32 and 2.33+).
constexpr const char* kOlderCpu = "GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA,-AVX";

// `env ENV... chainlab ARGS...`: chainlab with its environment changed from outside.
std::vector<std::string> WithEnv(const std::vector<std::string>& env, const std::vector<std::string>& args) {
  std::vector<std::string> all = {"/usr/bin/env"};
  all.insert(all.end(), env.begin(), env.end());
  all.push_back(CHAINLAB_BINARY);
  all.insert(all.end(), args.begin(), args.end());
  return all;
}

class NumericsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  // `chainlab run --db DB --config small -j 2 -q` with `env` added, to its end; the lineage hash.
  std::string RunSmall(const std::string& db, const std::vector<std::string>& env) {
    Process run(WithEnv(env, {"run", "--db", db, "--config", config_, "-j", "2", "-q"}), dir_.File("run.out"),
                dir_.File("run.err"));
    auto exit = run.Wait(240s);
    EXPECT_TRUE(exit.has_value() && exit->exited && exit->code == 0) << run.Log();
    return LineageHash(db);
  }

  Process StartMaster(const std::string& db, const std::vector<std::string>& extra) {
    Process master = SpawnMaster(db, "tcp://127.0.0.1:*", endpoint_file_, extra, dir_.File("master.out"),
                                 dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master, endpoint_file_);
    EXPECT_TRUE(endpoint.has_value()) << master.Log();
    endpoint_ = endpoint.value_or("");
    return master;
  }

  Process StartWorker(const std::string& name, const std::vector<std::string>& env, const std::string& processes) {
    return Process(WithEnv(env, {"worker", "--connect", endpoint_, "-j", processes, "--heartbeat-ms", "200"}),
                   dir_.File(name + ".out"), dir_.File(name + ".err"));
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string endpoint_file_ = dir_.File("endpoint.txt");
  std::string endpoint_;
};

TEST_F(NumericsTest, ACampaignStartedAsAnOlderCpuWouldGivesTheLineageOfAPlainStart) {
  const std::string plain = RunSmall(dir_.File("plain.db"), {});
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(RunSmall(dir_.File("older.db"), {kOlderCpu}), plain);
  // Tunables of another kind in the environment are kept, and change nothing either.
  EXPECT_EQ(RunSmall(dir_.File("malloc.db"), {"GLIBC_TUNABLES=glibc.malloc.check=0"}), plain);
  EXPECT_EQ(QueryText(dir_.File("plain.db"), "SELECT numerics_fingerprint FROM campaign"),
            QueryText(dir_.File("older.db"), "SELECT numerics_fingerprint FROM campaign"));
}

TEST_F(NumericsTest, ACampaignKilledOnOneCpuKindAndResumedOnTheOtherContinuesIdentically) {
  const std::string plain = RunSmall(dir_.File("plain.db"), {});
  ASSERT_FALSE(plain.empty());
  // Started plainly, SIGKILLed after 3 s (the small campaign takes about 10 s), resumed as an older
  // CPU would run it: the master's own arithmetic (children, scaffold, budgets) goes on the same.
  const std::string db = dir_.File("moved.db");
  Process first(WithEnv({}, {"run", "--db", db, "--config", config_, "-j", "2", "-q"}), dir_.File("first.out"),
                dir_.File("first.err"));
  ASSERT_FALSE(first.Wait(3s).has_value()) << "the campaign completed before it could be moved";
  first.Signal(SIGKILL);
  ASSERT_TRUE(first.Wait(10s).has_value());
  EXPECT_GT(QueryInt(db, "SELECT sum(evaluations) FROM runs").value_or(0), 0) << "nothing was done before the kill";
  Process resumed(WithEnv({kOlderCpu}, {"run", "--db", db, "-j", "2", "-q"}), dir_.File("resumed.out"),
                  dir_.File("resumed.err"));
  auto exit = resumed.Wait(240s);
  ASSERT_TRUE(exit.has_value() && exit->exited && exit->code == 0) << resumed.Log();
  EXPECT_EQ(LineageHash(db), plain);
}

TEST_F(NumericsTest, WorkersOfBothKindsVerifyEachOtherAndNobodyIsCutOff) {
  const std::string plain = RunSmall(dir_.File("plain.db"), {});
  ASSERT_FALSE(plain.empty());
  const std::string db = dir_.File("mixed.db");
  // The master started as the older CPU would, its workers one of each kind: every confirmation of
  // `adopted` compares answers of the two kinds (one evaluator each, in different `chainlab worker`s).
  Process master(WithEnv({kOlderCpu}, {"master", "--db", db, "--bind", "tcp://127.0.0.1:*", "--endpoint-file",
                                       endpoint_file_, "-q", "--heartbeat-ms", "200", "--create", "--config", config_,
                                       "--verify", "adopted"}),
                 dir_.File("master.out"), dir_.File("master.err"));
  auto endpoint = WaitForEndpoint(master, endpoint_file_);
  ASSERT_TRUE(endpoint.has_value()) << master.Log();
  endpoint_ = *endpoint;
  Process older = StartWorker("older", {kOlderCpu}, "1");
  Process newer = StartWorker("newer", {}, "1");
  auto exit = master.Wait(240s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(LineageHash(db), plain);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE status = 'cut_off'").value_or(-1), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM disagreements").value_or(-1), 0);
  // Both on this machine: they confirm each other as one machine does (self-confirmed), never as two.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE results_self_confirmed > 0").value_or(0), 2)
      << "both workers confirmed answers of the other";
  EXPECT_EQ(QueryInt(db, "SELECT total(results_verified) FROM workers").value_or(-1), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(DISTINCT numerics_fingerprint) FROM workers").value_or(0), 1);
}

TEST_F(NumericsTest, AMachineThatComputesOtherBitsIsRefusedAtTheDoorAndCountsAgainstNobody) {
  const std::string plain = RunSmall(dir_.File("plain.db"), {});
  ASSERT_FALSE(plain.empty());
  const std::string db = dir_.File("door.db");
  Process master = StartMaster(db, {"--create", "--config", config_, "--verify", "adopted"});
  // A test worker that says another numerics fingerprint.
  Process other(
      {CHAINLAB_HOSTILE_WORKER, "--connect", endpoint_, "--fingerprint", ModelFingerprint(), "--numerics",
       ChainlabNumerics(), "--mode", "numerics", "--worker-id", "other-bits", "--seconds", "30"},
      dir_.File("other.out"), dir_.File("other.err"));
  auto refused = other.Wait(30s);
  ASSERT_TRUE(refused.has_value());
  EXPECT_TRUE(refused->exited && refused->code == 0) << other.Log();
  EXPECT_NE(ReadFile(dir_.File("other.out")).find("code " + std::to_string(wire::REJECT_NUMERICS_FINGERPRINT)),
            std::string::npos)
      << ReadFile(dir_.File("other.out"));
  // Its reason names both fingerprints, its CPU and what to do.
  for (const std::string& needle : {std::string("0000000000f1f1f1"), ChainlabNumerics(),
                                    std::string("Hostile CPU (fma avx2)"), std::string("chainlab worker --check")}) {
    EXPECT_NE(ReadFile(dir_.File("other.out")).find(needle), std::string::npos) << needle;
    EXPECT_NE(master.Log().find(needle), std::string::npos) << needle;
  }
  // A real chainlab that keeps glibc's own choice: on a CPU with FMA or AVX2 it computes other bits.
  Process unpinned(WithEnv({"CHAINLAB_NATIVE_LIBM=1"}, {"worker", "--check"}), dir_.File("native.out"), "");
  ASSERT_TRUE(unpinned.Wait(30s).has_value());
  const bool cpu_differs = ReadFile(dir_.File("native.out")).find(ChainlabNumerics()) == std::string::npos;
  std::optional<Process> native_worker;
  if (cpu_differs) native_worker.emplace(StartWorker("native", {"CHAINLAB_NATIVE_LIBM=1"}, "1"));
  else std::cerr << "this CPU's own libm choice is the baseline's: the unpinned worker is not tried\n";
  if (native_worker) {
    auto exit = native_worker->Wait(60s);
    ASSERT_TRUE(exit.has_value()) << "the unpinned worker was not refused:\n" << native_worker->Log();
    EXPECT_TRUE(exit->exited && exit->code == 3) << exit->Describe() << "\n" << native_worker->Log();
  }
  Process honest = StartWorker("honest", {}, "2");
  auto exit = master.Wait(240s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(LineageHash(db), plain);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE status = 'cut_off'").value_or(-1), 0);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE worker_id = 'other-bits'").value_or(-1), 0)
      << "a worker refused at the door is no worker of the campaign";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM door_refusals WHERE reason = 'numerics'").value_or(0),
            cpu_differs ? 2 : 1);
  const RunResult status = RunChainlab({"status", "--db", db}, 30s);
  EXPECT_NE(status.out.find("numerics " + ChainlabNumerics()), std::string::npos) << status.out;
  EXPECT_NE(status.out.find("refused at the door (numerics, 1 time): other-bits"), std::string::npos) << status.out;
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
}

TEST_F(NumericsTest, ARunThatCannotProgressSaysWhatItWaitsForInTheProgressLineAndStatus) {
  const std::string db = dir_.File("wait.db");
  // No -q: the progress line, every 2 s.
  Process master({CHAINLAB_BINARY, "master", "--db", db, "--bind", "tcp://127.0.0.1:*", "--endpoint-file",
                  endpoint_file_, "--heartbeat-ms", "200", "--create", "--config", config_, "--verify", "adopted"},
                 dir_.File("master.out"), dir_.File("master.err"));
  auto endpoint = WaitForEndpoint(master, endpoint_file_);
  ASSERT_TRUE(endpoint.has_value()) << master.Log();
  endpoint_ = *endpoint;
  EXPECT_TRUE(WaitForText(dir_.File("master.err"), "WAITING: no worker connected (since ", 10s)) << master.Log();
  // One honest evaluator and one that lies, both on this machine: their one-to-one split has no third
  // worker to decide it.
  Process honest = StartWorker("honest", {}, "1");
  ASSERT_TRUE(WaitForText(dir_.File("master.err"), " joined (1 slot)", 10s)) << master.Log();
  Process liar({CHAINLAB_HOSTILE_WORKER, "--connect", endpoint_, "--fingerprint", ModelFingerprint(), "--numerics",
                ChainlabNumerics(), "--mode", "lie", "--worker-id", "liar", "--seconds", "40"},
               dir_.File("liar.out"), dir_.File("liar.err"));
  EXPECT_TRUE(WaitForText(dir_.File("master.err"), "to decide between its workers' answers (run ", 30s)) << master.Log();
  for (const std::string& line : LinesWith(ReadFile(dir_.File("master.err")), {"WAITING:"})) {
    EXPECT_NE(line.find("ETA - (waiting)"), std::string::npos) << "a waiting line shows an estimate: " << line;
  }
  // The master records it (every 5 s), and status shows it.
  ASSERT_TRUE(WaitUntil(
      [&] {
        return RunChainlab({"status", "--db", db}, 30s).out.find("to decide between its workers' answers") !=
               std::string::npos;
      },
      20s, 500ms))
      << RunChainlab({"status", "--db", db}, 30s).out;
  master.Signal(SIGTERM);
  EXPECT_TRUE(master.Wait(20s).has_value());
}

TEST_F(NumericsTest, AnEvaluationLongerThanTheWorkerTimeoutIsAnsweredAndAccepted) {
  // One run whose first evaluation simulates 20,000 steps (1.4 s on this project's machine, 7.6 s on
  // the slowest measured): longer than the 1 s after which the master takes a silent worker for gone.
  // Campaign seed 31: its initial parent never stands still, so no early stop shortens it (most
  // random controllers settle within 2,000 steps; checked below).
  const std::string config = dir_.File("long.toml");
  WriteFile(config,
            "[campaign]\nname = \"long\"\nseed = 31\nregimes = [\"quadruped\"]\ninitial_distances = [0.0]\n"
            "runs_per_trial = 1\n[budget]\nunit = \"steps\"\nper_run = 40000\n[scaffold]\ninitial_steps = 20000\n"
            "[scheduler]\nverify = \"none\"\nspeculation = 1\n");
  const std::string db = dir_.File("long.db");
  Process master = StartMaster(db, {"--create", "--config", config, "--worker-timeout-ms", "1000"});
  Process worker = StartWorker("worker", {}, "1");
  auto exit = master.Wait(120s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(master.Log().find("went silent"), std::string::npos) << master.Log();
  EXPECT_EQ(master.Log().find("expired"), std::string::npos) << master.Log();
  // The initial parent's lineage entry: the CPU of the first evaluation, its 20,000 steps.
  EXPECT_GT(QueryInt(db, "SELECT CAST(1000 * cpu_seconds_spent AS INTEGER) FROM lineage WHERE ordinal = 0")
                .value_or(0),
            1000)
      << "the first evaluation was not longer than the worker timeout: the test tests nothing";
  EXPECT_EQ(QueryInt(db, "SELECT steps_spent FROM lineage WHERE ordinal = 0").value_or(0), 20000);
  EXPECT_GE(QueryInt(db, "SELECT steps_spent FROM runs").value_or(0), 40000);
  worker.Signal(SIGTERM);
  EXPECT_TRUE(worker.Wait(10s).has_value());
}

}  // namespace
}  // namespace chainlab::itest
