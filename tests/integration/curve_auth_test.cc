// CurveZMQ authentication end to end (docs/security.md): real `chainlab keygen`, `chainlab master
// --curve-key --allow` (and its former name --curve-secret) and `chainlab worker --curve-key --server-public` processes on
// tcp://127.0.0.1. A listed worker runs the small campaign to the lineage of a plaintext run; a
// worker with an unlisted key, one with the wrong server key and one without keys are refused,
// logged, and change nothing in the database. Also the flag rules: keys go in pairs, bad key files
// fail before any database exists, and keys make a non-loopback bind acceptable.
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

class CurveAuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
    for (const char* name : {"master", "listed", "unlisted"}) {
      RunResult keygen = RunChainlab({"keygen", "--out", dir_.File(name)}, 30s);
      ASSERT_EQ(keygen.code(), 0) << keygen.Describe();
    }
    std::filesystem::create_directory(allowed_);
    std::filesystem::copy_file(dir_.File("listed.pub"), allowed_ + "/listed.pub");
    unlisted_key_ = Trim(ReadFile(dir_.File("unlisted.pub")));
    ASSERT_EQ(unlisted_key_.size(), 40u);
  }

  void TearDown() override {
    if (HasFailure() && master_.pid() > 0) std::cerr << "--- master log:\n" << master_.Log() << "\n";
  }

  // A master with keys, listening on 127.0.0.1; its endpoint in endpoint_.
  void StartCurveMaster() {
    master_ = SpawnChainlab({"master", "--db", db_, "--create", "--config", config_, "--bind", "tcp://127.0.0.1:*",
                             "--endpoint-file", endpoint_file_, "-q", "--heartbeat-ms", "200", "--worker-timeout-ms",
                             "2000", "--curve-key", dir_.File("master.key"), "--allow", allowed_},
                            dir_.File("master.out"), dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master_, endpoint_file_);
    ASSERT_TRUE(endpoint.has_value()) << master_.Log();
    endpoint_ = *endpoint;
  }

  // `chainlab worker` against endpoint_ with the given extra flags (keys or none).
  Process StartWorker(const std::string& name, std::vector<std::string> flags, const std::string& processes = "1") {
    std::vector<std::string> args = {"worker", "--connect", endpoint_, "-j", processes, "--heartbeat-ms", "200"};
    args.insert(args.end(), flags.begin(), flags.end());
    return SpawnChainlab(args, dir_.File(name + ".out"), dir_.File(name + ".err"));
  }
  std::vector<std::string> Keys(const std::string& worker, const std::string& server = "master") {
    return {"--curve-key", dir_.File(worker + ".key"), "--server-public", dir_.File(server + ".pub")};
  }

  // Everything a worker could change in the database, as one comparable text.
  std::string Snapshot() {
    std::string text = "lineage hash " + LineageHash(db_) + "\n";
    for (const char* table : {"runs", "lineage", "scaffold_events", "successes", "workers", "evaluations"}) {
      text += std::string(table) + " " +
              std::to_string(QueryInt(db_, std::string("SELECT count(*) FROM ") + table).value_or(-1)) + "\n";
    }
    text += "evaluations in run_state " +
            std::to_string(QueryInt(db_, "SELECT total(evaluations) FROM run_state").value_or(-1)) + "\n";
    // `status`, without the lines of the master's own progress record ("waiting (the master's last
    // progress record ...)", "master: running (last progress record N s ago)"): the running master
    // writes one every few seconds whoever connects, so they change with the clock, not the campaign.
    RunResult status = RunChainlab({"status", "--db", db_}, 30s);
    std::istringstream lines(status.out);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("waiting (the master's last progress record", 0) == 0 || line.rfind("master: ", 0) == 0) continue;
      text += line + "\n";
    }
    return text;
  }

  // Runs the refused `worker` for a few seconds after the master logged `refusal`, and checks
  // that the database is as before and that no worker joined.
  void ExpectRefusedAndNothingChanged(Process& worker, const std::vector<std::string>& refusal) {
    const std::string before = Snapshot();
    ASSERT_NE(before.find("0 evaluations"), std::string::npos) << before;
    EXPECT_TRUE(WaitUntil([&] { return !LinesWith(master_.Log(), refusal).empty(); }, 15s, 50ms))
        << "the master did not log the refusal (" << refusal.front() << "):\n"
        << master_.Log();
    std::this_thread::sleep_for(3s);  // long enough for several reconnections and heartbeats
    EXPECT_EQ(Snapshot(), before);
    EXPECT_EQ(master_.Log().find("joined"), std::string::npos) << master_.Log();
    EXPECT_TRUE(master_.Running());
    worker.Signal(SIGTERM);
    EXPECT_TRUE(worker.Wait(15s).has_value()) << "the refused worker did not stop on SIGTERM";
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string db_ = dir_.File("campaign.db");
  const std::string endpoint_file_ = dir_.File("endpoint.txt");
  const std::string allowed_ = dir_.File("allowed");
  std::string unlisted_key_;
  Process master_;
  std::string endpoint_;
};

TEST_F(CurveAuthTest, AListedWorkerCompletesTheCampaignWithThePlaintextLineageWhileRefusedOnesKeepTrying) {
  const std::string reference_db = dir_.File("reference.db");
  RunResult reference = RunChainlab({"run", "--db", reference_db, "--config", config_, "-j", "2", "-q"}, 120s);
  ASSERT_EQ(reference.code(), 0) << reference.Describe();
  const std::string reference_hash = LineageHash(reference_db);
  ASSERT_FALSE(reference_hash.empty());

  StartCurveMaster();
  ASSERT_FALSE(HasFailure());
  Process plaintext = StartWorker("plaintext", {});
  Process wrong_server = StartWorker("wrong-server", Keys("listed", "unlisted"));
  Process listed = StartWorker("listed", Keys("listed"), "2");
  auto exit = master_.Wait(120s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete";
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe();
  EXPECT_EQ(LineageHash(db_), reference_hash);
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM run_state WHERE status = 'done'"), 8);

  // Every evaluation came from the listed worker's evaluators.
  std::string refused_pids;
  for (Process* worker : {&plaintext, &wrong_server}) {
    for (pid_t pid : ChildrenOf(worker->pid())) refused_pids += (refused_pids.empty() ? "" : ",") + std::to_string(pid);
  }
  ASSERT_FALSE(refused_pids.empty()) << "the refused workers' evaluators are gone";
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM workers WHERE pid IN (" + refused_pids + ")"), 0);
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM workers WHERE evaluations > 0"), 2);
  EXPECT_TRUE(plaintext.Running() && wrong_server.Running()) << "a refused worker should keep retrying";
  for (Process* worker : {&plaintext, &wrong_server, &listed}) {
    worker->Signal(SIGTERM);
    EXPECT_TRUE(worker->Wait(15s).has_value());
  }
}

TEST_F(CurveAuthTest, AnUnlistedKeyIsRefusedWithItsAddressAndKeyLoggedAndChangesNothing) {
  StartCurveMaster();
  ASSERT_FALSE(HasFailure());
  Process worker = StartWorker("unlisted", Keys("unlisted"));
  ExpectRefusedAndNothingChanged(worker, {"refused a worker from 127.0.0.1", unlisted_key_, "not on the allow-list"});
  // The worker learns it was refused for good and exits 3 (refused) rather than retrying.
  ASSERT_TRUE(worker.exit().has_value());
  EXPECT_TRUE(worker.exit()->exited && worker.exit()->code == 3) << worker.exit()->Describe() << "\n" << worker.Log();
  EXPECT_NE(worker.Log().find("refused this worker's CURVE key " + unlisted_key_), std::string::npos) << worker.Log();
}

TEST_F(CurveAuthTest, AWorkerWithTheWrongServerKeyIsRefusedAndChangesNothing) {
  StartCurveMaster();
  ASSERT_FALSE(HasFailure());
  Process worker = StartWorker("wrong-server", Keys("listed", "unlisted"));
  ExpectRefusedAndNothingChanged(worker, {"refused a connection", "cryptographic error"});
  EXPECT_NE(worker.Log().find("is --server-public the public key of this master?"), std::string::npos) << worker.Log();
}

TEST_F(CurveAuthTest, APlaintextWorkerIsRefusedAndChangesNothing) {
  StartCurveMaster();
  ASSERT_FALSE(HasFailure());
  Process worker = StartWorker("plaintext", {});
  // libzmq reports the failed handshake either as the mechanism mismatch or, when the plaintext peer
  // hangs up first, as the connection closed during it (seen under load): either is the monitor's
  // refusal line, and nothing else connects here.
  ExpectRefusedAndNothingChanged(worker, {"refused a connection"});
  EXPECT_NE(worker.Log().find("give this worker --curve-key and --server-public"), std::string::npos) << worker.Log();
}

TEST_F(CurveAuthTest, KeyFlagsGoInPairs) {
  RunResult master =
      RunChainlab({"master", "--db", db_, "--create", "--config", config_, "--curve-key", dir_.File("master.key")}, 30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("--curve-key needs --allow"), std::string::npos) << master.Describe();
  master = RunChainlab({"master", "--db", db_, "--create", "--config", config_, "--allow", allowed_}, 30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("--allow needs --curve-key"), std::string::npos) << master.Describe();
  EXPECT_FALSE(FileExists(db_)) << "a refused master left a database behind";

  RunResult worker =
      RunChainlab({"worker", "--connect", "tcp://127.0.0.1:1", "--curve-key", dir_.File("listed.key")}, 30s);
  EXPECT_EQ(worker.code(), 2) << worker.Describe();
  EXPECT_NE(worker.err.find("--curve-key needs --server-public"), std::string::npos) << worker.Describe();
  worker = RunChainlab({"worker", "--connect", "tcp://127.0.0.1:1", "--server-public", dir_.File("master.pub")}, 30s);
  EXPECT_EQ(worker.code(), 2) << worker.Describe();
  EXPECT_NE(worker.err.find("--server-public needs --curve-key"), std::string::npos) << worker.Describe();
}

TEST_F(CurveAuthTest, BadKeyFilesFailClearlyBeforeAnyDatabaseExists) {
  WriteFile(allowed_ + "/typo.pub", "# fine\nnot-a-key\n");
  RunResult master = RunChainlab(
      {"master", "--db", db_, "--create", "--config", config_, "--curve-key", dir_.File("master.key"), "--allow", allowed_},
      30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("typo.pub:2: not a public key"), std::string::npos) << master.Describe();

  const std::string empty = dir_.File("nobody.txt");
  WriteFile(empty, "# no workers yet\n");
  master = RunChainlab(
      {"master", "--db", db_, "--create", "--config", config_, "--curve-key", dir_.File("master.key"), "--allow", empty}, 30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("holds no key"), std::string::npos) << master.Describe();

  master = RunChainlab({"master", "--db", db_, "--create", "--config", config_, "--curve-key", dir_.File("master.pub"),
                        "--allow", dir_.File("listed.pub")},
                       30s);
  EXPECT_EQ(master.code(), 2) << master.Describe();
  EXPECT_NE(master.err.find("master.pub:1: a bare public key"), std::string::npos) << master.Describe();
  EXPECT_FALSE(FileExists(db_)) << "a refused master left a database behind";

  RunResult worker = RunChainlab({"worker", "--connect", "tcp://127.0.0.1:1", "--curve-key", dir_.File("listed.key"),
                                  "--server-public", dir_.File("master.key")},
                                 30s);
  EXPECT_EQ(worker.code(), 2) << worker.Describe();
  EXPECT_NE(worker.err.find("--server-public: "), std::string::npos) << worker.Describe();
  EXPECT_NE(worker.err.find("master.key:3: not a public key"), std::string::npos) << worker.Describe();
}

// With keys, any address may be bound without --insecure (without keys it is refused: see
// RunCommandTest.MasterRefusesANonLoopbackBindWithoutInsecure). The master only listens here,
// for a moment; nothing connects to it. Given by --curve-secret, the key-pair flag's former name,
// which stays an alias of --curve-key (docs/security.md).
TEST_F(CurveAuthTest, WithKeysAMasterMayBindANonLoopbackAddress) {
  master_ = SpawnChainlab({"master", "--db", db_, "--create", "--config", config_, "--bind", "tcp://0.0.0.0:*", "--endpoint-file",
                           endpoint_file_, "-q", "--curve-secret", dir_.File("master.key"), "--allow", allowed_},
                          dir_.File("master.out"), dir_.File("master.err"));
  auto endpoint = WaitForEndpoint(master_, endpoint_file_);
  ASSERT_TRUE(endpoint.has_value()) << master_.Log();
  EXPECT_EQ(endpoint->rfind("tcp://0.0.0.0:", 0), 0u) << *endpoint;
  EXPECT_NE(master_.Log().find("CURVE, 1 allowed worker key(s)"), std::string::npos) << master_.Log();
  master_.Signal(SIGTERM);
  auto exit = master_.Wait(15s);
  ASSERT_TRUE(exit.has_value()) << "the master did not stop on SIGTERM";
}

// --insecure together with keys changes nothing (the master still authenticates), and says so.
TEST_F(CurveAuthTest, InsecureWithKeysIsWarnedAboutAndIgnored) {
  master_ = SpawnChainlab(
      {"master", "--db", db_, "--create", "--config", config_, "--bind", "tcp://127.0.0.1:*", "--endpoint-file", endpoint_file_,
       "-q", "--insecure", "--curve-key", dir_.File("master.key"), "--allow", allowed_},
      dir_.File("master.out"), dir_.File("master.err"));
  auto endpoint = WaitForEndpoint(master_, endpoint_file_);
  ASSERT_TRUE(endpoint.has_value()) << master_.Log();
  EXPECT_NE(master_.Log().find("--insecure has no effect"), std::string::npos) << master_.Log();
  EXPECT_NE(master_.Log().find("CURVE, 1 allowed worker key(s)"), std::string::npos) << master_.Log();
  master_.Signal(SIGTERM);
  auto exit = master_.Wait(15s);
  ASSERT_TRUE(exit.has_value()) << "the master did not stop on SIGTERM";
}

// A listed key is banned without restarting the master: its .pub file leaves the --allow folder, the
// master notices within seconds, cuts the connected worker off (its supervisor exits 3: refused) and
// refuses the key from then on; putting an unlisted key's file in lets that worker in.
TEST_F(CurveAuthTest, AKeyRemovedFromTheAllowListIsCutOffWithoutARestart) {
  StartCurveMaster();
  ASSERT_FALSE(HasFailure());
  Process listed = StartWorker("listed", Keys("listed"), "2");
  ASSERT_TRUE(WaitUntil([&] { return CountOccurrences(master_.Log(), " joined (1 slot)") >= 2; }, 15s, 50ms))
      << master_.Log();
  std::filesystem::remove(allowed_ + "/listed.pub");
  std::filesystem::copy_file(dir_.File("unlisted.pub"), allowed_ + "/unlisted.pub");
  auto exit = listed.Wait(20s);
  ASSERT_TRUE(exit.has_value()) << "the banned worker was not cut off:\n" << master_.Log();
  EXPECT_TRUE(exit->exited && exit->code == 3) << exit->Describe() << "\n" << listed.Log();
  EXPECT_FALSE(LinesWith(master_.Log(), {"cut off worker", "removed from the allow-list"}).empty()) << master_.Log();
  EXPECT_TRUE(master_.Running());
  // The other key, added while the master runs, gets in and finishes the campaign.
  Process unlisted = StartWorker("unlisted", Keys("unlisted"), "2");
  auto done = master_.Wait(120s);
  ASSERT_TRUE(done.has_value()) << "the campaign did not complete with the newly listed key:\n" << master_.Log();
  EXPECT_TRUE(done->exited && done->code == 0) << done->Describe();
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM workers WHERE status = 'cut_off'").value_or(-1), 2)
      << "both evaluator processes of the banned worker are recorded as cut off";
  EXPECT_EQ(QueryInt(db_, "SELECT count(DISTINCT public_key) FROM workers WHERE status = 'cut_off'").value_or(-1), 1);
  unlisted.Signal(SIGTERM);
  EXPECT_TRUE(unlisted.Wait(15s).has_value());
}

}  // namespace
}  // namespace chainlab::itest
