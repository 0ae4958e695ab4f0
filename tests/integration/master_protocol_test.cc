// Bad input at the master's wire: a real `chainlab master` on the small campaign, and a raw ZeroMQ
// DEALER from the test that sends what no chainlab worker would (garbage, another protocol
// version, another model fingerprint, results nobody asked for, an oversized message, a null
// evaluator). The master must answer with the right Reject, log it, keep its database clean and
// keep serving: a real `chainlab worker` completes the campaign afterwards.
#include <unistd.h>

#include <zmq.hpp>

#include <gtest/gtest.h>

#include "proto/wire.h"
#include "tests/integration/process_harness.h"
#include "worker/model_description.h"

namespace chainlab::itest {
namespace {

// A DEALER peer driven by the test, speaking (or not) the wire protocol.
class RawPeer {
 public:
  RawPeer(zmq::context_t& context, const std::string& endpoint) : socket_(context, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.connect(endpoint);
  }

  void SendBytes(const std::string& bytes) { socket_.send(zmq::buffer(bytes), zmq::send_flags::none); }
  void SendFrames(const std::vector<std::string>& frames) {
    for (std::size_t i = 0; i < frames.size(); ++i) {
      socket_.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
  }
  void Send(wire::Envelope envelope) { SendBytes(EncodeEnvelope(envelope)); }

  // The next message whose body is `body` (others, e.g. heartbeats and requests, are collected
  // in received()), or nullopt after `timeout`.
  std::optional<wire::Envelope> Next(wire::Envelope::BodyCase body, milliseconds timeout = 5s) {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, std::chrono::duration_cast<milliseconds>(deadline - Clock::now()) + 1ms);
      if (!(item.revents & ZMQ_POLLIN)) continue;
      zmq::message_t message;
      if (!socket_.recv(message, zmq::recv_flags::dontwait)) continue;
      auto decoded = DecodeEnvelope(message.data(), message.size());
      if (!decoded.ok()) {
        ADD_FAILURE() << "the master sent an undecodable message: " << decoded.message();
        continue;
      }
      if (decoded.value().body_case() == body) return decoded.value();
      received_.push_back(decoded.value());
    }
    return std::nullopt;
  }

  const std::vector<wire::Envelope>& received() const { return received_; }

 private:
  zmq::socket_t socket_;
  std::vector<wire::Envelope> received_;
};

wire::Envelope Hello(const std::string& worker_id, const std::string& fingerprint, bool null_evaluator = false) {
  wire::Envelope envelope;
  wire::Hello* hello = envelope.mutable_hello();
  hello->set_worker_id(worker_id);
  hello->set_host("localhost");
  hello->set_pid(static_cast<std::uint32_t>(getpid()));
  hello->set_capacity(1);
  hello->set_model_fingerprint(fingerprint);
  hello->set_numerics_fingerprint(ChainlabNumerics());
  hello->set_null_evaluator(null_evaluator);
  return envelope;
}

wire::Envelope Drain() {
  wire::Envelope envelope;
  envelope.mutable_drain()->set_reason("test peer leaving");
  return envelope;
}

// The master runs without verification (--verify none): the raw peer's answers are applied as they
// come, which is what the protocol tests read (tests/integration/hostile_worker_test.cc tests
// verification).
class MasterProtocolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(guard_.subreaper()) << "cannot become a child subreaper";
    WriteFile(config_, SmallConfig());
    master_ = SpawnMaster(db_, "tcp://127.0.0.1:*", endpoint_file_,
                          {"--create", "--config", config_, "--worker-timeout-ms", "2000", "--verify", "none"},
                          dir_.File("master.out"), dir_.File("master.err"));
    auto endpoint = WaitForEndpoint(master_, endpoint_file_);
    ASSERT_TRUE(endpoint.has_value()) << master_.Log();
    endpoint_ = *endpoint;
  }

  void TearDown() override {
    if (HasFailure()) std::cerr << "--- master log:\n" << master_.Log() << "\n";
  }

  // The master still serves: a well-behaved peer is welcomed (and then leaves, returning the
  // evaluations it was sent).
  void ExpectServing(const std::string& after) {
    ASSERT_TRUE(master_.Running()) << "master ended after " << after << ": " << master_.exit()->Describe();
    RawPeer peer(context_, endpoint_);
    peer.Send(Hello("itest-probe-" + std::to_string(++probes_), ModelFingerprint()));
    EXPECT_TRUE(peer.Next(wire::Envelope::kWelcome).has_value()) << "no welcome after " << after;
    peer.Send(Drain());
    EXPECT_TRUE(WaitForText(master_.err_path(), "itest-probe-" + std::to_string(probes_) + " is leaving", 5s));
    EXPECT_TRUE(master_.Running()) << "after " << after;
  }

  // (a) Bytes that are not an Envelope: a non-fatal Reject saying "malformed".
  void SendGarbage() {
    const std::string garbage = "\x0a\xff\xff\xff\xff\x0f garbage, not protobuf";
    ASSERT_FALSE(DecodeEnvelope(garbage.data(), garbage.size()).ok()) << "the test's garbage parses";
    RawPeer peer(context_, endpoint_);
    peer.SendBytes(garbage);
    auto reject = peer.Next(wire::Envelope::kReject);
    ASSERT_TRUE(reject.has_value()) << "no reject for garbage";
    EXPECT_NE(reject->reject().reason().find("malformed"), std::string::npos) << reject->reject().reason();
    EXPECT_EQ(reject->reject().code(), wire::REJECT_MALFORMED);
    EXPECT_FALSE(reject->reject().fatal());
  }

  // (a') A well-formed Envelope in a message of three frames: refused as malformed (a chainlab
  // message is one frame), not decoded from its last frame.
  void SendThreeFrames() {
    wire::Envelope hello = Hello("itest-frames", ModelFingerprint());
    const std::string bytes = EncodeEnvelope(hello);
    RawPeer peer(context_, endpoint_);
    peer.SendFrames({bytes, bytes, bytes});
    auto reject = peer.Next(wire::Envelope::kReject);
    ASSERT_TRUE(reject.has_value()) << "no reject for a three-frame message";
    EXPECT_EQ(reject->reject().code(), wire::REJECT_MALFORMED);
    EXPECT_NE(reject->reject().reason().find("3 frames"), std::string::npos) << reject->reject().reason();
    EXPECT_FALSE(reject->reject().fatal());
    EXPECT_FALSE(peer.Next(wire::Envelope::kWelcome, 300ms).has_value()) << "a hello in extra frames was welcomed";
  }

  // (b) protocol_version 99: a fatal Reject naming the version.
  void SendOtherProtocolVersion() {
    wire::Envelope envelope = Hello("itest-v99", ModelFingerprint());
    envelope.set_protocol_version(99);
    RawPeer peer(context_, endpoint_);
    peer.SendBytes(envelope.SerializeAsString());
    auto reject = peer.Next(wire::Envelope::kReject);
    ASSERT_TRUE(reject.has_value()) << "no reject for protocol version 99";
    EXPECT_TRUE(reject->reject().fatal()) << reject->reject().reason();
    EXPECT_NE(reject->reject().reason().find("99"), std::string::npos) << reject->reject().reason();
    EXPECT_NE(reject->reject().reason().find("protocol version"), std::string::npos) << reject->reject().reason();
    EXPECT_EQ(reject->reject().code(), wire::REJECT_PROTOCOL_VERSION);
    EXPECT_FALSE(peer.Next(wire::Envelope::kWelcome, 300ms).has_value()) << "a version-99 hello was welcomed";
  }

  // (c) Another model fingerprint: a fatal Reject, and a log line naming the worker and both
  // fingerprints.
  void SendWrongFingerprint() {
    const std::string wrong = "00000000deadbeef";
    ASSERT_NE(wrong, ModelFingerprint());
    RawPeer peer(context_, endpoint_);
    peer.Send(Hello("itest-wrong-model", wrong));
    auto reject = peer.Next(wire::Envelope::kReject);
    ASSERT_TRUE(reject.has_value()) << "no reject for a wrong fingerprint";
    EXPECT_TRUE(reject->reject().fatal());
    EXPECT_NE(reject->reject().reason().find("fingerprint"), std::string::npos) << reject->reject().reason();
    EXPECT_EQ(reject->reject().code(), wire::REJECT_MODEL_FINGERPRINT);
    EXPECT_FALSE(peer.Next(wire::Envelope::kWelcome, 300ms).has_value()) << "a wrong model was welcomed";
    const std::vector<std::string> needles = {"itest-wrong-model", wrong, ModelFingerprint()};
    EXPECT_TRUE(WaitUntil([&] { return !LinesWith(master_.Log(), needles).empty(); }, 5s, 50ms))
        << "no log line naming the worker and both fingerprints:\n"
        << master_.Log();
  }

  // (d) Results for evaluations the master never handed out, from a welcomed peer: refused.
  void SendUnknownResults() {
    RawPeer peer(context_, endpoint_);
    peer.Send(Hello("itest-liar", ModelFingerprint()));
    ASSERT_TRUE(peer.Next(wire::Envelope::kWelcome).has_value());
    auto request = peer.Next(wire::Envelope::kRequest);  // the master hands the new worker work
    ASSERT_TRUE(request.has_value()) << "no request for a welcomed worker";
    std::set<std::uint64_t> leased;
    for (const auto& item : request->request().items()) leased.insert(item.evaluation_id());
    wire::Envelope results;
    // A run that does not exist, and an ordinal far ahead of run 0.
    for (const std::uint64_t id : {(std::uint64_t{1000} << 40) | 777, std::uint64_t{999999}}) {
      ASSERT_FALSE(leased.count(id));
      wire::EvaluationResult* r = results.mutable_results()->add_results();
      r->set_evaluation_id(id);
      r->set_fitness(1.5);
      r->set_success(true);
      r->set_first_success_step(10);
      r->set_steps_simulated(50);
      r->set_displacement(1.0);
      r->set_cpu_seconds(0.01);
    }
    peer.Send(results);
    // Each is refused as a result for an item it was not given (rule not_leased), not applied; two
    // are not enough to cut the peer off: the master keeps talking to it (heartbeats).
    for (int i = 0; i < 2; ++i) {
      auto reject = peer.Next(wire::Envelope::kReject, 5s);
      ASSERT_TRUE(reject.has_value()) << "an unknown result was not refused";
      EXPECT_EQ(reject->reject().code(), wire::REJECT_INVALID_RESULT);
      EXPECT_NE(reject->reject().reason().find("not_leased"), std::string::npos) << reject->reject().reason();
      EXPECT_FALSE(reject->reject().fatal());
    }
    EXPECT_TRUE(peer.Next(wire::Envelope::kHeartbeat, 2s).has_value());
    peer.Send(Drain());
    EXPECT_TRUE(WaitForText(master_.err_path(), "itest-liar is leaving", 5s)) << master_.Log();
  }

  // (e) A message over the 16 MiB limit: refused and logged.
  void SendOversized() {
    const std::size_t size = 17u << 20;
    ASSERT_GT(size, kMaxMessageBytes);
    wire::Envelope envelope = Hello("itest-oversized", ModelFingerprint());
    envelope.mutable_hello()->set_host(std::string(size, 'x'));
    RawPeer peer(context_, endpoint_);
    peer.Send(envelope);
    auto reject = peer.Next(wire::Envelope::kReject, 10s);
    ASSERT_TRUE(reject.has_value()) << "no reject for a 17 MiB message";
    EXPECT_NE(reject->reject().reason().find("exceeds the limit"), std::string::npos) << reject->reject().reason();
    EXPECT_FALSE(peer.Next(wire::Envelope::kWelcome, 300ms).has_value()) << "an oversized hello was welcomed";
    EXPECT_TRUE(WaitForText(master_.err_path(), "exceeds the limit of " + std::to_string(kMaxMessageBytes), 5s))
        << master_.Log();
  }

  // (f) A null evaluator, to a master without --allow-null: a fatal Reject.
  void SendNullEvaluatorHello() {
    RawPeer peer(context_, endpoint_);
    peer.Send(Hello("itest-null", ModelFingerprint(), /*null_evaluator=*/true));
    auto reject = peer.Next(wire::Envelope::kReject);
    ASSERT_TRUE(reject.has_value()) << "no reject for a null evaluator";
    EXPECT_TRUE(reject->reject().fatal());
    EXPECT_NE(reject->reject().reason().find("null evaluator"), std::string::npos) << reject->reject().reason();
    EXPECT_EQ(reject->reject().code(), wire::REJECT_NULL_EVALUATOR);
    EXPECT_FALSE(peer.Next(wire::Envelope::kWelcome, 300ms).has_value()) << "a null evaluator was welcomed";
  }

  long long EvaluationsSum() {
    std::string error;
    auto sum = QueryInt(db_, "SELECT total(evaluations) FROM run_state", &error);
    EXPECT_TRUE(sum.has_value()) << error;
    return sum.value_or(-1);
  }

  ProcessGuard guard_;  // first: destroyed last
  TempDir dir_;
  const std::string config_ = dir_.File("small.toml");
  const std::string db_ = dir_.File("campaign.db");
  const std::string endpoint_file_ = dir_.File("endpoint.txt");
  Process master_;
  std::string endpoint_;
  zmq::context_t context_{1};
  int probes_ = 0;
};

TEST_F(MasterProtocolTest, GarbageGetsAMalformedReject) {
  SendGarbage();
  ExpectServing("garbage");
}

TEST_F(MasterProtocolTest, AnotherProtocolVersionGetsAFatalReject) {
  SendOtherProtocolVersion();
  ExpectServing("protocol version 99");
}

TEST_F(MasterProtocolTest, AnotherModelFingerprintGetsAFatalRejectAndALogLine) {
  SendWrongFingerprint();
  ExpectServing("a wrong fingerprint");
}

TEST_F(MasterProtocolTest, AMessageOfSeveralFramesIsRefusedAsMalformed) {
  SendThreeFrames();
  ExpectServing("a three-frame message");
}

// A message before any Hello gets the typed "say hello" reject the evaluator acts on.
TEST_F(MasterProtocolTest, AMessageBeforeHelloAsksForHello) {
  RawPeer peer(context_, endpoint_);
  wire::Envelope heartbeat;
  heartbeat.mutable_heartbeat();
  peer.Send(heartbeat);
  auto reject = peer.Next(wire::Envelope::kReject);
  ASSERT_TRUE(reject.has_value()) << "no reject for a heartbeat before hello";
  EXPECT_EQ(reject->reject().code(), wire::REJECT_UNKNOWN_WORKER);
  EXPECT_FALSE(reject->reject().fatal());
  ExpectServing("a heartbeat before hello");
}

// A repeated Hello on the same connection is the same worker session: it is welcomed again and
// keeps its leases (nothing requeued, nothing sent twice), and its answers to them are applied.
TEST_F(MasterProtocolTest, ARepeatedHelloKeepsTheWorkersLeases) {
  RawPeer peer(context_, endpoint_);
  peer.Send(Hello("itest-twice", ModelFingerprint()));
  ASSERT_TRUE(peer.Next(wire::Envelope::kWelcome).has_value());
  auto request = peer.Next(wire::Envelope::kRequest);
  ASSERT_TRUE(request.has_value()) << "no request for a welcomed worker";
  const int leased = request->request().items_size();
  ASSERT_GT(leased, 0);

  peer.Send(Hello("itest-twice", ModelFingerprint()));
  ASSERT_TRUE(peer.Next(wire::Envelope::kWelcome).has_value()) << "a repeated hello was not welcomed";
  EXPECT_FALSE(peer.Next(wire::Envelope::kRequest, 1500ms).has_value())
      << "the master sent more work after a repeated hello: it requeued the leases or forgot the worker's load";

  wire::Envelope results;  // plausible answers to every leased item
  for (const wire::EvaluationItem& item : request->request().items()) {
    wire::EvaluationResult* r = results.mutable_results()->add_results();
    r->set_evaluation_id(item.evaluation_id());
    r->set_fitness(0.25);
    r->set_first_success_step(-1);
    r->set_steps_simulated(item.steps());
    r->set_cpu_seconds(0.01);
  }
  peer.Send(results);
  EXPECT_TRUE(peer.Next(wire::Envelope::kRequest, 5s).has_value()) << "no new work after the answers";
  EXPECT_TRUE(WaitUntil([&] { return EvaluationsSum() == leased; }, 5s, 100ms))
      << "the answers to the leases kept across the repeated hello were not applied: " << EvaluationsSum() << " of "
      << leased;
  peer.Send(Drain());
}

TEST_F(MasterProtocolTest, OversizedMessageIsRefused) {
  SendOversized();
  ExpectServing("a 17 MiB message");
}

TEST_F(MasterProtocolTest, NullEvaluatorIsRefusedWithoutAllowNull) {
  SendNullEvaluatorHello();
  ExpectServing("a null evaluator");
}

TEST_F(MasterProtocolTest, ResultsForUnknownEvaluationsAreRefusedAndChangeNothing) {
  std::string error;
  const std::string hash_before = LineageHash(db_, &error);
  ASSERT_FALSE(hash_before.empty()) << error;
  const long long evaluations_before = EvaluationsSum();
  const auto lineage_before = QueryInt(db_, "SELECT count(*) FROM lineage");

  SendUnknownResults();
  ExpectServing("unknown results");
  std::this_thread::sleep_for(1200ms);  // past a commit interval (0.5 s)

  // A clean stop: SIGTERM -> everything committed, exit 130 (stopped before completion).
  master_.Signal(SIGTERM);
  auto exit = master_.Wait(10s);
  ASSERT_TRUE(exit.has_value()) << "master did not stop on SIGTERM";
  const std::string log = master_.Log();
  EXPECT_TRUE(exit->exited && exit->code == 130 && log.find("stopped: 0 evaluations") != std::string::npos &&
              log.find("database committed") != std::string::npos)
      << "SIGTERM must stop the master cleanly (commit, log 'stopped: 0 evaluations ... database committed', "
         "exit 130); got "
      << exit->Describe() << ", log:\n"
      << log;
  EXPECT_TRUE(LinesWith(log, {"[error]"}).empty()) << log;
  EXPECT_EQ(QueryText(db_, "PRAGMA integrity_check"), "ok");

  EXPECT_EQ(LineageHash(db_), hash_before);
  EXPECT_EQ(EvaluationsSum(), evaluations_before);
  EXPECT_EQ(evaluations_before, 0);
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM lineage"), lineage_before);
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM successes"), 0);
}

TEST_F(MasterProtocolTest, AfterAllBadInputARealWorkerCompletesTheCampaign) {
  SendGarbage();
  SendThreeFrames();
  SendOtherProtocolVersion();
  SendWrongFingerprint();
  SendOversized();
  SendNullEvaluatorHello();
  SendUnknownResults();
  ExpectServing("all the bad input");
  ASSERT_FALSE(HasFailure());

  Process worker = SpawnChainlab({"worker", "--connect", endpoint_, "-j", "2", "--heartbeat-ms", "200"},
                                 dir_.File("worker.out"), dir_.File("worker.err"));
  auto exit = master_.Wait(120s);
  ASSERT_TRUE(exit.has_value()) << "the campaign did not complete";
  EXPECT_TRUE(exit->exited && exit->code == 0) << exit->Describe();
  EXPECT_NE(master_.Log().find("campaign complete"), std::string::npos);

  RunResult status = RunChainlab({"status", "--db", db_}, 30s);
  EXPECT_EQ(status.code(), 0) << status.Describe();
  EXPECT_NE(status.out.find("8 of 8 runs done"), std::string::npos) << status.out;
  // None of the test's peers evaluated anything: every evaluation came from the real worker.
  EXPECT_EQ(QueryInt(db_, "SELECT count(*) FROM workers WHERE worker_id LIKE 'itest-%' AND evaluations > 0"), 0);

  worker.Signal(SIGTERM);
  auto worker_exit = worker.Wait(10s);
  ASSERT_TRUE(worker_exit.has_value()) << "worker did not stop on SIGTERM";
  EXPECT_TRUE(worker_exit->exited && worker_exit->code == 0) << worker_exit->Describe();
}

}  // namespace
}  // namespace chainlab::itest
