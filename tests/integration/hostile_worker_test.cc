// No single worker can corrupt a lineage (docs/verification.md): a real master and an honest
// `chainlab worker` run the small campaign while hostile workers (tests/integration/hostile_worker.cc,
// which shares no code with the worker) send impossible results, results for items leased to
// another, refusals and plausible lies. The campaign ends with the lineage hash of an undisturbed
// run, every hostile worker is cut off, and the database says why.
#include <gtest/gtest.h>

#include "chainlab.pb.h"
#include "master/cpu_bound.h"
#include "common/version.h"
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

  // A master on an ephemeral port, with --verify `verify` and `extra` flags.
  Process StartMaster(const std::string& db, const std::string& verify, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"--create", "--config", config_, "--verify", verify};
    args.insert(args.end(), extra.begin(), extra.end());
    Process master = SpawnMaster(db, "tcp://127.0.0.1:*", endpoint_file_, args, dir_.File("master.out"),
                                 dir_.File("master.err"));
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
  EXPECT_GE(QueryInt(db, "SELECT total(results_self_confirmed) FROM workers WHERE worker_id <> 'hostile-lie'")
                .value_or(0),
            1)
      << "on one machine the honest evaluators' answers are self-confirmed";
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
}

// A worker alone at the start that answers every item differently each time (a flaky node, or a
// liar): asked again while alone, it contradicts itself and is cut off; the master keeps running,
// waits for a worker, and an honest one that joins later finishes with the undisturbed lineage.
TEST_F(HostileWorkerTest, AContradictingWorkerAloneAtTheStartIsCutOffAndTheMasterKeepsRunning) {
  const std::string reference = Reference("adopted");
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("contradict.db");
  Process master = StartMaster(db, "adopted");
  Process contradicting = StartHostile("contradict");
  ExpectCutOff(contradicting, "contradict");
  std::this_thread::sleep_for(1s);
  EXPECT_FALSE(master.Wait(0s).has_value()) << "the master stopped because of one worker:\n" << master.Log();
  Process honest = StartHonest();
  auto exit = master.Wait(180s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  EXPECT_EQ(LineageHash(db), reference) << "a contradicting worker's answer reached the lineage";
  EXPECT_EQ(QueryText(db, "SELECT status FROM workers WHERE worker_id = 'hostile-contradict'"), "cut_off");
  EXPECT_EQ(QueryText(db, "SELECT outcome FROM disagreements WHERE worker_id = 'hostile-contradict' LIMIT 1"),
            "contradicted itself");
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE status = 'cut_off'").value_or(-1), 1)
      << "only the contradicting worker is cut off";
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
}

// A liar about rejected children (it claims each stood still after 52 steps): its results that no
// confirmation checks are applied on its word until a confirmation (a re-evaluation, an adoption, or
// a spot check) catches it; then `chainlab status` and the workers table name the runs they touched.
TEST_F(HostileWorkerTest, TheRunsALiarsUnconfirmedResultsTouchedAreNamed) {
  const std::string db = dir_.File("steps.db");
  WriteFile(config_, SmallConfig() + "[scheduler]\nverify_sample = 0.2\n");
  Process master = StartMaster(db, "adopted");
  Process honest = StartHonest();
  ASSERT_TRUE(WaitUntil([&] { return CountOccurrences(master.Log(), " joined (1 slot)") >= 2; }, 10s, 50ms))
      << master.Log();
  Process liar = StartHostile("early-stop-lie");
  ExpectCutOff(liar, "early-stop-lie");
  auto exit = master.Wait(180s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  const auto touched = QueryInt(db, "SELECT count(*) FROM unconfirmed_results WHERE worker_id = 'hostile-early-stop-lie'");
  ASSERT_GE(touched.value_or(0), 1) << "the liar got no result in unconfirmed: nothing was tested";
  const std::string runs =
      QueryText(db, "SELECT unconfirmed_runs FROM workers WHERE worker_id = 'hostile-early-stop-lie'").value_or("");
  EXPECT_FALSE(runs.empty());
  const std::string status = RunChainlab({"status", "--db", db}, 30s).out;
  EXPECT_NE(status.find("its unconfirmed results touched runs " + runs), std::string::npos) << status;
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
}

// A worker claiming 1e9 CPU seconds for each result cannot end a CPU-budget run: what a result counts
// is bounded by its steps (master/cpu_bound.h).
TEST_F(HostileWorkerTest, AbsurdCpuSecondsCannotEndACpuBudgetRun) {
  const std::string db = dir_.File("cpu.db");
  std::string config = SmallConfig();
  const std::string steps_budget = "unit = \"steps\"\nper_run = 8000\n";
  ASSERT_NE(config.find(steps_budget), std::string::npos);
  // 6 CPU s per run: long enough that the liar, started after the honest worker, joins before the end
  // even on a loaded machine (at 1.5 s, and twice at 3 s, it got no result in before the end). The
  // honest worker must come first: alone, the liar's bounded claims end every run at its first result
  // and, one machine confirming itself, none of its results stays unconfirmed: nothing to test.
  config.replace(config.find(steps_budget), steps_budget.size(), "unit = \"cpu_seconds\"\nper_run = 6.0\n");
  WriteFile(config_, config);
  Process master = StartMaster(db, "adopted");
  Process honest = StartHonest();
  ASSERT_TRUE(WaitUntil([&] { return CountOccurrences(master.Log(), " joined (1 slot)") >= 2; }, 10s, 50ms))
      << master.Log();
  Process liar = StartHostile("cpu-absurd", "", "120");
  auto exit = master.Wait(240s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  ASSERT_GE(QueryInt(db, "SELECT coalesce(sum(results), 0) FROM unconfirmed_results WHERE worker_id = "
                         "'hostile-cpu-absurd'")
                .value_or(0),
            1)
      << "no result of the liar was applied: nothing was tested";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE cpu_seconds_spent > 12").value_or(-1), 0)
      << "a claim of 1e9 CPU seconds counted";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE cpu_seconds_spent > steps_spent * " +
                             std::to_string(kMaxCpuPerStep) + " + 1e-9")
                .value_or(-1),
            0)
      << "a run counts more CPU than its steps allow (kMaxCpuPerStep)";
  // Unbounded, one claim would end a run after its first result (100 steps); bounded, a run needs
  // at least budget / kMaxCpuPerStep steps.
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM runs WHERE steps_spent < " + std::to_string(3.0 / kMaxCpuPerStep))
                .value_or(-1),
            0)
      << "a run ended with fewer steps than its CPU budget allows at the bound";
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
  liar.Signal(SIGTERM);
  liar.Wait(10s);
}

// A worker that stays connected (it heartbeats) but never answers loses each lease at its deadline
// (--lease-seconds plus 0.01 s per step), while it is still connected: the expiries come before it
// leaves (after 20 s, so that the test stays short: it is leased again and again while connected),
// and the campaign ends with the lineage of an undisturbed run.
TEST_F(HostileWorkerTest, AConnectedWorkerThatNeverAnswersLosesItsLeasesAtTheirDeadline) {
  const std::string reference = Reference("none");
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("expiry.db");
  Process master = StartMaster(db, "none", {"--lease-seconds", "1"});
  const std::string share = dir_.File("hoarded.txt");
  Process hoarder = StartHostile("hoard", share, "20");
  ASSERT_TRUE(WaitUntil([&] { return FileExists(share); }, 20s, 50ms)) << "the hoarder was given nothing\n"
                                                                        << master.Log();
  Process honest = StartHonest();
  auto exit = master.Wait(240s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << master.Log();
  const std::string log = master.Log();
  const std::size_t expired = log.find("expired; requeued"), left = log.find("worker hostile-hoard is leaving");
  ASSERT_NE(expired, std::string::npos) << "no lease expired\n" << log;
  EXPECT_TRUE(left == std::string::npos || expired < left) << "the first expiry came after the hoarder left\n" << log;
  EXPECT_EQ(QueryInt(db, "SELECT coalesce(sum(evaluations), 0) FROM workers WHERE worker_id = 'hostile-hoard'")
                .value_or(-1),
            0)
      << "the hoarder is credited with evaluations it never answered";
  EXPECT_EQ(LineageHash(db), reference) << "an expired lease changed the lineage";
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(10s).has_value());
  EXPECT_TRUE(hoarder.Wait(60s).has_value());
}

TEST_F(HostileWorkerTest, WithHonestWorkersEveryVerifyPolicyGivesTheSameLineage) {
  const std::string none = Reference("none");
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(Reference("adopted"), none);
  EXPECT_EQ(Reference("all"), none);
  EXPECT_GT(QueryInt(dir_.File("reference-all.db"),
                     "SELECT total(results_verified) + total(results_self_confirmed) FROM workers")
                .value_or(0),
            0);
  EXPECT_EQ(QueryInt(dir_.File("reference-all.db"), "SELECT total(results_verified) FROM workers").value_or(-1), 0)
      << "two processes of this machine confirmed each other as if they were two machines";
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

TEST_F(HostileWorkerTest, AnOlderWorkerIsRefusedAtTheDoorInAVersionItReads) {
  const std::string db = dir_.File("older.db");
  Process master = StartMaster(db, "adopted");
  Process older = StartHostile("older");
  auto exit = older.Wait(20s);
  ASSERT_TRUE(exit.has_value());
  EXPECT_TRUE(exit->exited && exit->code == 0) << older.Log();
  const std::string out = ReadFile(dir_.File("hostile-older.out"));
  EXPECT_NE(out.find("code 2 (protocol version " + std::to_string(kProtocolVersion - 1) + ")"), std::string::npos)
      << "an older worker must be able to read why it is refused: " << out;
  EXPECT_NE(out.find("every machine needs the same chainlab build"), std::string::npos) << out;
  master.Signal(SIGTERM);
  EXPECT_TRUE(master.Wait(10s).has_value());
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM door_refusals WHERE reason = 'protocol'").value_or(0), 1)
      << "the refusal is recorded at the door";
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers").value_or(-1), 0) << "an older worker is never a worker";
}

}  // namespace
}  // namespace chainlab::itest
