// Lifting a cut-off (`chainlab forgive`, docs/verification.md "Lifting a cut-off") as an operator
// does it: a CURVE key cut off from this machine (a hostile worker with that key sends impossible
// results) keeps an honest worker with the same key out, until `chainlab forgive --key --machine`
// records the lift: the running master reads it as it re-reads the allow-list, lets the key in
// again, and the honest worker's results are counted, to the lineage of an undisturbed run. And a
// lift recorded while no master runs holds when one starts (by worker id, plaintext), while the
// worker cut off again after its lift stays cut off.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "chainlab.pb.h"
#include "tests/integration/process_harness.h"
#include "worker/model_description.h"

#ifndef CHAINLAB_HOSTILE_WORKER
#error "CHAINLAB_HOSTILE_WORKER must be defined (the path of the hostile_worker test program)"
#endif

namespace chainlab::itest {
namespace {

class CutOffLiftTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
    for (const char* name : {"master", "node"}) {
      RunResult keygen = RunChainlab({"keygen", "--out", dir_.File(name)}, 30s);
      ASSERT_EQ(keygen.code(), 0) << keygen.Describe();
    }
    std::filesystem::create_directory(allowed_);
    std::filesystem::copy_file(dir_.File("node.pub"), allowed_ + "/node.pub");
    node_key_ = Trim(ReadFile(dir_.File("node.pub")));
  }
  void TearDown() override {
    if (HasFailure() && master_.pid() > 0) std::cerr << "--- master log:\n" << master_.Log() << "\n";
  }

  // A master of the small campaign on 127.0.0.1 (with CURVE keys if `curve`), --verify none.
  void StartMaster(const std::string& db, bool curve, const std::string& log) {
    std::vector<std::string> extra = {"--create", "--config", config_, "--verify", "none", "--worker-timeout-ms", "2000"};
    if (curve) extra.insert(extra.end(), {"--curve-secret", dir_.File("master.key"), "--allow", allowed_});
    master_ = SpawnMaster(db, "tcp://127.0.0.1:*", endpoint_file_, extra, dir_.File(log + ".out"),
                          dir_.File(log + ".err"));
    auto endpoint = WaitForEndpoint(master_, endpoint_file_);
    ASSERT_TRUE(endpoint.has_value()) << master_.Log();
    endpoint_ = *endpoint;
  }
  std::vector<std::string> NodeKeys() {
    return {"--curve-key", dir_.File("node.key"), "--server-public", dir_.File("master.pub")};
  }
  // The hostile worker of hostile_worker_test sending impossible fitnesses (2.5) as `id`.
  Process StartFlaky(const std::string& id, bool curve, const std::string& log) {
    std::vector<std::string> args = {CHAINLAB_HOSTILE_WORKER, "--connect", endpoint_,   "--fingerprint",
                                     ModelFingerprint(),      "--numerics", ChainlabNumerics(), "--mode",
                                     "fitness-range",         "--worker-id", id,        "--seconds", "60"};
    if (curve) {
      const auto keys = NodeKeys();
      args.insert(args.end(), keys.begin(), keys.end());
    }
    return Process(args, dir_.File(log + ".out"), dir_.File(log + ".err"));
  }
  // Waits for the hostile worker's end: refused for good with REJECT_CUT_OFF; its line.
  std::string ExpectCutOff(Process& flaky, const std::string& log) {
    auto exit = flaky.Wait(60s);
    EXPECT_TRUE(exit.has_value()) << log << " never ended";
    const std::string out = ReadFile(dir_.File(log + ".out"));
    EXPECT_NE(out.find("code " + std::to_string(wire::REJECT_CUT_OFF)), std::string::npos) << out;
    return out;
  }
  Process StartHonest(const std::string& log) {
    std::vector<std::string> args = {"worker", "--connect", endpoint_, "-j", "2", "--heartbeat-ms", "200"};
    const auto keys = NodeKeys();
    args.insert(args.end(), keys.begin(), keys.end());
    return SpawnChainlab(args, dir_.File(log + ".out"), dir_.File(log + ".err"));
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string allowed_ = dir_.File("allowed");
  const std::string endpoint_file_ = dir_.File("endpoint.txt");
  std::string endpoint_, node_key_;
  Process master_;
};

TEST_F(CutOffLiftTest, AKeyCutOffFromThisMachineIsLetInAgainByARunningMasterAndItsResultsCount) {
  const std::string reference = RunForLineageHash(
      dir_.File("reference.db"), {"--config", config_, "-j", "2", "-q", "--verify", "none"}, "8 of 8 runs done", 240s);
  ASSERT_FALSE(reference.empty());
  const std::string db = dir_.File("lift.db");
  ASSERT_NO_FATAL_FAILURE(StartMaster(db, true, "master"));
  Process flaky = StartFlaky("node-flaky", true, "flaky");
  ExpectCutOff(flaky, "flaky");
  ASSERT_TRUE(WaitUntil([&] { return QueryText(db, "SELECT status FROM workers WHERE worker_id = 'node-flaky'") ==
                                     std::optional<std::string>("cut_off"); },
                        20s, 100ms))
      << "the cut-off was not committed";

  // An honest worker with the same key, from the same machine: refused at the handshake.
  Process refused = StartHonest("refused");
  ASSERT_TRUE(refused.Wait(30s).has_value()) << "a worker whose key is cut off was not refused";
  EXPECT_NE(ReadFile(dir_.File("refused.err")).find("refused this worker's CURVE key"), std::string::npos)
      << ReadFile(dir_.File("refused.err"));
  EXPECT_NE(master_.Log().find("key cut off by the master from this address"), std::string::npos) << master_.Log();
  EXPECT_EQ(QueryInt(db, "SELECT count(*) FROM workers WHERE worker_id <> 'node-flaky'").value_or(-1), 0);

  // The operator lifts it, naming the key by its .pub file, while the master runs.
  RunResult unknown = RunChainlab({"forgive", "--db", db, "--worker", "nobody"}, 30s);
  EXPECT_EQ(unknown.code(), 2) << unknown.Describe();
  EXPECT_NE(unknown.err.find("node-flaky (machine local, key " + node_key_ + ")"), std::string::npos)
      << "the refusal lists what is cut off: " << unknown.err;
  RunResult forgive = RunChainlab({"forgive", "--db", db, "--key", dir_.File("node.pub"), "--machine", "127.0.0.1",
                                   "--note", "its memory was replaced"},
                                  30s);
  ASSERT_EQ(forgive.code(), 0) << forgive.Describe();
  EXPECT_NE(forgive.out.find("lifted the cut-off of worker node-flaky (machine local, key " + node_key_ + ")"),
            std::string::npos)
      << forgive.out;
  EXPECT_EQ(QueryText(db, "SELECT status FROM workers WHERE worker_id = 'node-flaky'"), "lifted");
  EXPECT_EQ(QueryText(db, "SELECT note FROM cut_off_lifts WHERE worker_id = 'node-flaky'"), "its memory was replaced");
  ASSERT_TRUE(WaitUntil([&] { return master_.Log().find("lifted by the operator") != std::string::npos; }, 15s, 100ms))
      << "the running master did not read the lift";

  // The same key from the same machine is let in: its results finish the campaign.
  Process honest = StartHonest("honest");
  auto exit = master_.Wait(240s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete:\n" << master_.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe();
  EXPECT_GT(QueryInt(db, "SELECT total(evaluations) FROM workers WHERE worker_id <> 'node-flaky' AND public_key = '" +
                             node_key_ + "'")
                .value_or(0),
            0)
      << "the lifted key's results were not counted";
  EXPECT_EQ(LineageHash(db), reference) << "a result of the flaky worker reached the lineage";
  RunResult status = RunChainlab({"status", "--db", db}, 60s);
  EXPECT_NE(status.out.find("cut-off lifted "), std::string::npos) << status.out;
  EXPECT_NE(status.out.find(": node-flaky (machine local, key " + node_key_ + "): its memory was replaced"),
            std::string::npos)
      << status.out;
  EXPECT_NE(status.out.find(", 0 cut off"), std::string::npos) << status.out;
  RunResult json = RunChainlab({"status", "--db", db, "--json"}, 60s);
  const nlohmann::json j = nlohmann::json::parse(json.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << json.Describe();
  ASSERT_EQ(j["cut_off_lifts"].size(), 1u) << json.out;
  EXPECT_EQ(j["cut_off_lifts"][0]["worker_id"], "node-flaky");
  EXPECT_EQ(j["cut_off_lifts"][0]["machine"], "local");
  EXPECT_EQ(j["verification"]["cut_off"], 0);
  honest.Signal(SIGTERM);
  EXPECT_TRUE(honest.Wait(15s).has_value());
}

TEST_F(CutOffLiftTest, ALiftRecordedWhileNoMasterRunsHoldsAtItsStartAndANewCutOffStands) {
  const std::string db = dir_.File("start.db");
  ASSERT_NO_FATAL_FAILURE(StartMaster(db, false, "master1"));
  Process flaky = StartFlaky("flaky", false, "flaky1");
  const std::string first = ExpectCutOff(flaky, "flaky1");
  master_.Signal(SIGTERM);
  ASSERT_TRUE(master_.Wait(30s).has_value());
  ASSERT_EQ(QueryText(db, "SELECT status FROM workers WHERE worker_id = 'flaky'"), "cut_off");
  const long long rejected = QueryInt(db, "SELECT results_rejected FROM workers WHERE worker_id = 'flaky'").value_or(0);
  ASSERT_GE(rejected, 1);

  RunResult forgive = RunChainlab({"forgive", "--db", db, "--worker", "flaky"}, 30s);
  ASSERT_EQ(forgive.code(), 0) << forgive.Describe();
  EXPECT_NE(forgive.out.find("lifted the cut-off of worker flaky (machine local)"), std::string::npos) << forgive.out;
  RunResult again = RunChainlab({"forgive", "--db", db, "--worker", "flaky"}, 30s);
  EXPECT_EQ(again.code(), 2) << "a lifted worker is not cut off any more: " << again.Describe();

  // The next master does not load it as cut off: the worker is welcomed, its results are judged
  // again (impossible ones again: cut off again, for good).
  ASSERT_NO_FATAL_FAILURE(StartMaster(db, false, "master2"));
  EXPECT_EQ(master_.Log().find("stay cut off"), std::string::npos) << master_.Log();
  Process back = StartFlaky("flaky", false, "flaky2");
  const std::string second = ExpectCutOff(back, "flaky2");
  EXPECT_EQ(second.find("this worker was cut off by the master"), std::string::npos)
      << "refused at the door as still cut off: " << second;
  ASSERT_TRUE(WaitUntil([&] { return QueryText(db, "SELECT status FROM workers WHERE worker_id = 'flaky'") ==
                                     std::optional<std::string>("cut_off"); },
                        20s, 100ms));
  EXPECT_GT(QueryInt(db, "SELECT results_rejected FROM workers WHERE worker_id = 'flaky'").value_or(0), rejected)
      << "the worker let in again had no result judged";
  master_.Signal(SIGTERM);
  ASSERT_TRUE(master_.Wait(30s).has_value());

  // A master started after the new cut-off keeps it, the old lift notwithstanding.
  ASSERT_NO_FATAL_FAILURE(StartMaster(db, false, "master3"));
  ASSERT_TRUE(WaitUntil([&] { return master_.Log().find("stay cut off") != std::string::npos; }, 10s, 50ms))
      << master_.Log();
  Process third = StartFlaky("flaky", false, "flaky3");
  EXPECT_NE(ExpectCutOff(third, "flaky3").find("this worker was cut off by the master"), std::string::npos);
  master_.Signal(SIGTERM);
  EXPECT_TRUE(master_.Wait(30s).has_value());
}

}  // namespace
}  // namespace chainlab::itest
