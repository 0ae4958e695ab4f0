// No single worker can corrupt a lineage (docs/verification.md): a real master and an honest
// `chainlab worker` run the small campaign while hostile workers (tests/integration/hostile_worker.cc,
// which shares no code with the worker) send impossible results, results for items leased to
// another, refusals and plausible lies. The campaign ends with the lineage hash of an undisturbed
// run, every hostile worker is cut off, and the database says why.
#include <gtest/gtest.h>

#include "chainlab.pb.h"
#include "tests/integration/process_harness.h"
#include "worker/model_description.h"

#ifndef CHAINLAB_HOSTILE_WORKER
#error "CHAINLAB_HOSTILE_WORKER must be defined (the path of the hostile_worker test program)"
#endif

namespace chainlab::itest {
namespace {

class HostileWorkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  // The small campaign run undisturbed (no speculation needed to compare: the lineage is the same).
  std::string Reference(const std::string& verify) {
    return RunForLineageHash(dir_.File("reference-" + verify + ".db"),
                             {"--config", config_, "-j", "2", "-q", "--verify", verify}, "", 180s);
  }

  // A master on an ephemeral port, with --verify `verify`.
  Process StartMaster(const std::string& db, const std::string& verify) {
    Process master = SpawnMaster(db, "tcp://127.0.0.1:*", endpoint_file_, {"--config", config_, "--verify", verify},
                                 dir_.File("master.out"), dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master, endpoint_file_);
    EXPECT_TRUE(endpoint.has_value()) << master.Log();
    endpoint_ = endpoint.value_or("");
    return master;
  }

  Process StartHostile(const std::string& mode, const std::string& share = "", const std::string& seconds = "60") {
    std::vector<std::string> args = {CHAINLAB_HOSTILE_WORKER, "--connect", endpoint_, "--fingerprint",
                                     ModelFingerprint(),      "--numerics", ChainlabNumerics(), "--mode",
                                     mode,                    "--worker-id", "hostile-" + mode, "--seconds",
                                     seconds};
    if (!share.empty()) args.insert(args.end(), {"--share", share});
    return Process(args, dir_.File("hostile-" + mode + ".out"), dir_.File("hostile-" + mode + ".err"));
  }

  Process StartHonest() {
    return SpawnChainlab({"worker", "--connect", endpoint_, "-j", "2", "--heartbeat-ms", "200"},
                         dir_.File("worker.out"), dir_.File("worker.err"));
  }

  // The hostile worker was refused for good with REJECT_CUT_OFF.
  void ExpectCutOff(Process& hostile, const std::string& mode) {
    auto exit = hostile.Wait(60s);
    ASSERT_TRUE(exit.has_value()) << mode << " never ended";
    EXPECT_TRUE(exit->exited && exit->code == 0) << mode << ": " << exit->Describe() << "\n" << hostile.Log();
    EXPECT_NE(ReadFile(dir_.File("hostile-" + mode + ".out")).find("code " + std::to_string(wire::REJECT_CUT_OFF)),
              std::string::npos)
        << mode << ": " << ReadFile(dir_.File("hostile-" + mode + ".out"));
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string endpoint_file_ = dir_.File("endpoint.txt");
  std::string endpoint_;
};

TEST_F(HostileWorkerTest, ImpossibleResultsAreRefusedAndTheirWorkersCutOffEvenWithoutVerification) {
  const std::string reference = Reference("none");
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("hostile.db");
  Process master = StartMaster(db, "none");
  // Each impossible result, a refusal, and results for items leased to someone else (the hoarder's).
  const std::vector<std::pair<std::string, std::string>> modes = {{"fitness-range", "fitness_range"},
                                                                  {"fitness-nan", "fitness_range"},
                                                                  {"success-below", "success_threshold"},
                                                                  {"above-without-success", "success_threshold"},
                                                                  {"success-after-last", "first_success_step"},
                                                                  {"steps-over", "steps_simulated"},
                                                                  {"early-stop-success", "early_stop"},
                                                                  {"refuse", "refused"},
                                                                  {"not-leased", "not_leased"}};
  // The hoarder holds a few items (and leaves after 15 s), so that `not-leased` has ids leased to
  // someone else; the others come one at a time, so that each is given items.
  const std::string share = dir_.File("hoarded.txt");
  Process hoarder = StartHostile("hoard", share, "15");
  ASSERT_TRUE(WaitUntil([&] { return FileExists(share); }, 20s, 50ms)) << "the hoarder was given nothing";
  for (const auto& [mode, rule] : modes) {
    Process hostile = StartHostile(mode, share);
    ExpectCutOff(hostile, mode);
  }
  Process honest = StartHonest();
  auto exit = master.Wait(180s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(LineageHash(db), reference) << "an impossible result reached the lineage";
  for (const auto& [mode, rule] : modes) {
    const std::string id = "hostile-" + mode;
    EXPECT_EQ(QueryText(db, "SELECT status FROM workers WHERE worker_id = '" + id + "'"), "cut_off") << id;
    EXPECT_GE(
        QueryInt(db, "SELECT count FROM worker_rejections WHERE worker_id = '" + id + "' AND rule = '" + rule + "'")
            .value_or(0),
        1)
        << id << " has no rejection by " << rule;
    const std::string reason =
        QueryText(db, "SELECT cut_off_reason FROM workers WHERE worker_id = '" + id + "'").value_or("");
    EXPECT_NE(reason.find(rule), std::string::npos) << id << ": " << reason;
  }
  // Each was cut off after a handful of results, not thousands; and logged once, not per result.
  EXPECT_LE(QueryInt(db, "SELECT max(results_rejected) FROM workers WHERE worker_id LIKE 'hostile-%'").value_or(99),
            10);
  EXPECT_EQ(CountOccurrences(master.Log(), "cut off worker hostile-fitness-range"), 1) << master.Log();
  RunResult status = RunChainlab({"status", "--db", db}, 30s);
  EXPECT_NE(status.out.find("cut off: hostile-success-after-last"), std::string::npos) << status.out;
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
  EXPECT_TRUE(hoarder.Wait(60s).has_value());
}

TEST_F(HostileWorkerTest, APlausibleLiarIsOutvotedAndCutOffWithVerification) {
  const std::string reference = Reference("adopted");
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("lie.db");
  Process master = StartMaster(db, "adopted");
  // Honest workers first: with a single worker connected its own second answer would confirm it.
  Process honest = StartHonest();
  ASSERT_TRUE(WaitUntil([&] { return CountOccurrences(master.Log(), " joined (1 slot)") >= 2; }, 10s, 50ms))
      << master.Log();
  Process liar = StartHostile("lie");
  ExpectCutOff(liar, "lie");
  auto exit = master.Wait(180s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(LineageHash(db), reference) << "a lie reached the lineage";
  EXPECT_EQ(QueryText(db, "SELECT status FROM workers WHERE worker_id = 'hostile-lie'"), "cut_off");
  EXPECT_GE(QueryInt(db, "SELECT count(*) FROM disagreements WHERE worker_id = 'hostile-lie'").value_or(0), 1);
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM disagreements WHERE worker_id <> 'hostile-lie'").value_or(-1), 0);
  EXPECT_GE(QueryInt(db, "SELECT total(results_verified) FROM workers WHERE worker_id <> 'hostile-lie'").value_or(0),
            1);
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
}

TEST_F(HostileWorkerTest, WithHonestWorkersEveryVerifyPolicyGivesTheSameLineage) {
  const std::string none = Reference("none");
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(Reference("adopted"), none);
  EXPECT_EQ(Reference("all"), none);
  EXPECT_GT(QueryInt(dir_.File("reference-all.db"), "SELECT total(results_verified) FROM workers").value_or(0), 0);
  EXPECT_EQ(QueryInt(dir_.File("reference-none.db"), "SELECT total(results_verified) FROM workers").value_or(-1), 0);
}

TEST_F(HostileWorkerTest, AWrongVersionAndAWrongFingerprintAreRefused) {
  Process master = StartMaster(dir_.File("refuse.db"), "adopted");
  Process version = StartHostile("version");
  Process fingerprint = StartHostile("fingerprint");
  for (auto* p : {&version, &fingerprint}) {
    auto exit = p->Wait(20s);
    ASSERT_TRUE(exit.has_value());
    EXPECT_TRUE(exit->exited && exit->code == 0) << p->Log();
  }
  EXPECT_NE(ReadFile(dir_.File("hostile-version.out")).find("code 2"), std::string::npos);  // REJECT_PROTOCOL_VERSION
  EXPECT_NE(ReadFile(dir_.File("hostile-fingerprint.out")).find("code 3"),
            std::string::npos);  // REJECT_MODEL_FINGERPRINT
  master.Signal(SIGTERM);
  EXPECT_TRUE(master.Wait(10s).has_value());
}

}  // namespace
}  // namespace chainlab::itest
