// The lives of worker and master processes during a campaign: a worker supervisor stopped with
// SIGTERM leaves cleanly (also while idle, facing a fake master), a killed evaluator process is
// restarted by its supervisor, and a master stopped with SIGTERM leaves a database that resumes to
// the same lineage as an uninterrupted run.
#include <algorithm>

#include <zmq.hpp>

#include <gtest/gtest.h>

#include "proto/wire.h"
#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

class WorkerLifecycleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
  }

  void TearDown() override {
    if (HasFailure() && master_.pid() > 0) std::cerr << "--- master log:\n" << master_.Log() << "\n";
  }

  // A standalone master on the small campaign, quick to notice a silent worker.
  void StartMaster() {
    master_ =
        SpawnChainlab({"master", "--db", db_, "--create", "--config", config_, "--bind", "tcp://127.0.0.1:*", "--endpoint-file",
                       dir_.File("endpoint.txt"), "-q", "--heartbeat-ms", "200", "--worker-timeout-ms", "2000"},
                      dir_.File("master.out"), dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master_, dir_.File("endpoint.txt"));
    ASSERT_TRUE(endpoint.has_value()) << master_.Log();
    endpoint_ = *endpoint;
  }

  Process StartWorker(const std::string& name, int processes) {
    return SpawnChainlab({"worker", "--connect", endpoint_, "-j", std::to_string(processes), "--heartbeat-ms", "200",
                          "--master-timeout-ms", "2000"},
                         dir_.File(name + ".out"), dir_.File(name + ".err"));
  }

  // Waits until `count` evaluator processes of `supervisor` have joined the master and results
  // are flowing (the database holds evaluations).
  void WaitUntilEvaluating(pid_t supervisor, std::size_t count) {
    ASSERT_TRUE(WaitUntil([&] { return ChildrenOf(supervisor).size() == count; }, 10s))
        << "supervisor " << supervisor << " does not have " << count << " evaluators";
    for (pid_t child : ChildrenOf(supervisor)) {
      ASSERT_TRUE(WaitForText(master_.err_path(), PidInWorkerId(child), 10s))
          << "evaluator " << child << " did not join:\n"
          << master_.Log();
    }
    ASSERT_TRUE(WaitUntil([&] { return QueryInt(db_, "SELECT total(evaluations) FROM run_state").value_or(0) > 0; },
                          15s, 100ms))
        << "no evaluation committed";
  }

  void ExpectCampaignCompletes() {
    auto exit = master_.Wait(120s);
    ASSERT_TRUE(exit.has_value()) << "the campaign did not complete";
    EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe();
    RunResult status = RunChainlab({"status", "--db", db_}, 30s);
    EXPECT_EQ(status.code(), 0) << status.Describe();
    EXPECT_NE(status.out.find("8 of 8 runs done"), std::string::npos) << status.out;
  }

  static void StopWorker(Process& worker) {
    const pid_t supervisor = worker.pid();
    worker.Signal(SIGTERM);
    auto exit = worker.Wait(10s);
    ASSERT_TRUE(exit.has_value()) << "worker did not stop on SIGTERM";
    EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << worker.Log();
    EXPECT_TRUE(WaitNoChildren(supervisor, 5s));
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string db_ = dir_.File("campaign.db");
  Process master_;
  std::string endpoint_;
};

TEST_F(WorkerLifecycleTest, SigtermStopsASupervisorCleanlyAndAnotherWorkerFinishes) {
  StartMaster();
  Process first = StartWorker("first", 2);
  WaitUntilEvaluating(first.pid(), 2);
  ASSERT_FALSE(HasFailure());
  const std::vector<pid_t> evaluators = ChildrenOf(first.pid());

  const Clock::time_point stop = Clock::now();
  first.Signal(SIGTERM);
  auto exit = first.Wait(5s);
  ASSERT_TRUE(exit.has_value()) << "the supervisor did not stop within 5 s of SIGTERM:\n" << first.Log();
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe() << "\n" << first.Log();
  EXPECT_LT(SecondsSince(stop), 5.0);
  for (pid_t evaluator : evaluators) EXPECT_FALSE(IsAlive(evaluator)) << "evaluator " << evaluator << " outlived it";
  EXPECT_TRUE(ChildrenOf(first.pid(), true).empty());

  // Each evaluator told the master it was leaving (its queued evaluations went back at once).
  for (pid_t evaluator : evaluators) {
    const std::vector<std::string> needles = {PidInWorkerId(evaluator), "is leaving"};
    EXPECT_TRUE(WaitUntil([&] { return !LinesWith(master_.Log(), needles).empty(); }, 5s, 50ms))
        << "the master did not log evaluator " << evaluator << " leaving:\n"
        << master_.Log();
  }
  ASSERT_TRUE(master_.Running());

  Process second = StartWorker("second", 2);
  ExpectCampaignCompletes();
  StopWorker(second);
}

TEST_F(WorkerLifecycleTest, ASupervisorRestartsAKilledEvaluator) {
  StartMaster();
  Process worker = StartWorker("worker", 2);
  WaitUntilEvaluating(worker.pid(), 2);
  ASSERT_FALSE(HasFailure());
  const std::vector<pid_t> before = ChildrenOf(worker.pid());
  const pid_t victim = before.front();

  ASSERT_EQ(kill(victim, SIGKILL), 0);
  std::vector<pid_t> after;
  const bool restarted = WaitUntil(
      [&] {
        after = ChildrenOf(worker.pid());
        return after.size() == 2 && std::find(after.begin(), after.end(), victim) == after.end();
      },
      5s, 50ms);
  ASSERT_TRUE(restarted) << "no replacement for evaluator " << victim << " within 5 s:\n" << worker.Log();
  const pid_t survivor = before.back();
  EXPECT_NE(std::find(after.begin(), after.end(), survivor), after.end()) << "the other evaluator was restarted too";
  EXPECT_TRUE(WaitForText(worker.err_path(), "(pid " + std::to_string(victim) + ") died (signal 9)", 5s))
      << worker.Log();

  // The master notices the dead evaluator (its leases go back), the replacement joins.
  const pid_t replacement = after.front() == survivor ? after.back() : after.front();
  const std::vector<std::string> silent = {PidInWorkerId(victim), "went silent"};
  EXPECT_TRUE(WaitUntil([&] { return !LinesWith(master_.Log(), silent).empty(); }, 10s, 50ms)) << master_.Log();
  EXPECT_TRUE(WaitForText(master_.err_path(), PidInWorkerId(replacement), 10s)) << master_.Log();

  ExpectCampaignCompletes();
  ASSERT_TRUE(worker.Running()) << "the supervisor ended";
  StopWorker(worker);
}

TEST_F(WorkerLifecycleTest, SigtermedMasterCommitsAndResumesToTheSameLineage) {
  // An uninterrupted run, for the reference lineage.
  const std::string reference_db = dir_.File("reference.db");
  RunResult reference = RunChainlab({"run", "--db", reference_db, "--config", config_, "-j", "2", "-q"}, 120s);
  ASSERT_EQ(reference.code(), 0) << reference.Describe();
  const std::string reference_hash = LineageHash(reference_db);
  ASSERT_FALSE(reference_hash.empty());

  master_ = SpawnChainlab({"run", "--db", db_, "--config", config_, "-j", "2", "-q"}, dir_.File("run.out"),
                          dir_.File("run.err"));
  ASSERT_TRUE(
      WaitUntil([&] { return QueryInt(db_, "SELECT total(evaluations) FROM run_state").value_or(0) > 0; }, 20s, 100ms))
      << "no evaluation committed:\n"
      << master_.Log();
  std::this_thread::sleep_for(1s);
  ASSERT_TRUE(master_.Running()) << "the campaign ended before the SIGTERM";

  const Clock::time_point stop = Clock::now();
  master_.Signal(SIGTERM);
  auto exit = master_.Wait(10s);
  ASSERT_TRUE(exit.has_value()) << "the master did not stop within 10 s of SIGTERM";
  const double stop_seconds = SecondsSince(stop);
  EXPECT_LT(stop_seconds, 8.0);
  // Stopped before completion: exit 130, after a last commit (not an abort: issue fixed in 026b3ab,
  // "EINTR from zmq_poll").
  EXPECT_TRUE(exit->exited && exit->code == 130) << exit->Describe() << "\n" << master_.Log();
  EXPECT_NE(master_.Log().find("database committed"), std::string::npos) << master_.Log();
  // The local worker processes end with it.
  EXPECT_TRUE(ProcessGuard::ReapOrphans({}, 10s)) << "local worker processes outlived the master";

  // What was committed is readable...
  RunResult status = RunChainlab({"status", "--db", db_}, 30s);
  ASSERT_EQ(status.code(), 0) << status.Describe();
  EXPECT_EQ(status.out.find("8 of 8 runs done"), std::string::npos) << "complete already?\n" << status.out;
  EXPECT_EQ(QueryText(db_, "PRAGMA integrity_check"), "ok");
  EXPECT_GT(QueryInt(db_, "SELECT total(evaluations) FROM run_state").value_or(0), 0);

  // ... and resumes to the same campaign.
  RunResult resume = RunChainlab({"run", "--db", db_, "-j", "2", "-q"}, 120s);
  ASSERT_EQ(resume.code(), 0) << resume.Describe();
  EXPECT_NE(resume.err.find("resuming campaign 'small'"), std::string::npos) << resume.err;  // logs: stderr
  EXPECT_NE(resume.out.find("8 of 8 runs done"), std::string::npos) << resume.out;
  EXPECT_EQ(LineageHash(db_), reference_hash);
}

// A ROUTER in the test plays the master: it welcomes the evaluator and gives it no work. On
// SIGTERM the idle evaluator must still tell its master it is leaving (evaluator_peer.h: "On stop:
// ... tells the master it is leaving (Drain), and returns").
TEST_F(WorkerLifecycleTest, AnIdleEvaluatorTellsItsMasterItIsLeavingOnSigterm) {
  zmq::context_t context(1);
  zmq::socket_t router(context, zmq::socket_type::router);
  router.set(zmq::sockopt::linger, 0);
  router.bind("tcp://127.0.0.1:*");
  endpoint_ = router.get(zmq::sockopt::last_endpoint);

  // The next message from a peer: (identity, envelope), or nullopt after `timeout`.
  auto receive = [&](milliseconds timeout) -> std::optional<std::pair<std::string, wire::Envelope>> {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      zmq::pollitem_t item{router.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::duration_cast<milliseconds>(deadline - Clock::now()) + 1ms);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      zmq::message_t identity, body;
      if (!router.recv(identity, zmq::recv_flags::dontwait) || !identity.more()) continue;
      if (!router.recv(body, zmq::recv_flags::none)) continue;
      auto decoded = DecodeEnvelope(body.data(), body.size());
      if (decoded.ok()) return std::make_pair(identity.to_string(), decoded.value());
      ADD_FAILURE() << "the worker sent an undecodable message: " << decoded.message();
    }
    return std::nullopt;
  };

  Process worker = StartWorker("idle", 1);
  auto hello = receive(15s);
  ASSERT_TRUE(hello.has_value()) << "no hello from the worker:\n" << worker.Log();
  ASSERT_EQ(hello->second.body_case(), wire::Envelope::kHello) << BodyName(hello->second);
  const std::string identity = hello->first;
  wire::Envelope welcome;
  welcome.mutable_welcome()->set_campaign("fake");
  welcome.mutable_welcome()->set_heartbeat_ms(200);
  const std::string bytes = EncodeEnvelope(welcome);
  router.send(zmq::buffer(identity), zmq::send_flags::sndmore);
  router.send(zmq::buffer(bytes), zmq::send_flags::none);
  ASSERT_TRUE(WaitForText(worker.err_path(), "joined campaign 'fake'", 5s)) << worker.Log();
  std::this_thread::sleep_for(500ms);  // idle: waiting in its poll for work

  worker.Signal(SIGTERM);
  bool drained = false;
  const Clock::time_point deadline = Clock::now() + 5s;
  while (!drained && Clock::now() < deadline) {
    auto message = receive(std::chrono::duration_cast<milliseconds>(deadline - Clock::now()));
    if (!message) break;
    drained = message->first == identity && message->second.body_case() == wire::Envelope::kDrain;
  }
  auto exit = worker.Wait(10s);
  ASSERT_TRUE(exit.has_value()) << "worker did not stop on SIGTERM";
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe();
  EXPECT_TRUE(drained) << "the idle evaluator left without a drain; its log:\n" << worker.Log();
  EXPECT_TRUE(LinesWith(worker.Log(), {"[error]"}).empty()) << worker.Log();
}

}  // namespace
}  // namespace chainlab::itest
