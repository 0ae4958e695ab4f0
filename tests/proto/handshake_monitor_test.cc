// Tests of proto/handshake_monitor.h over real sockets in one process: a ROUTER that is a CURVE
// server on tcp://127.0.0.1, monitored, and plaintext DEALER clients that never reconnect, so that
// each one makes exactly one failed handshake (a mechanism mismatch) on the server.
#include "proto/handshake_monitor.h"

#include <chrono>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "proto/curve_keys.h"

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

class HandshakeMonitorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(CurveAvailable()) << "this libzmq lacks CURVE";
    auto keys = GenerateKeyPair();
    ASSERT_TRUE(keys.ok()) << keys.status().message();
    router_.set(zmq::sockopt::linger, 0);
    router_.set(zmq::sockopt::curve_server, 1);
    router_.set(zmq::sockopt::curve_secretkey, keys.value().secret_z85);
  }

  // Binds the server (after the monitor exists) and connects `count` plaintext clients.
  void ConnectPlaintextClients(int count) {
    router_.bind("tcp://127.0.0.1:*");
    const std::string endpoint = router_.get(zmq::sockopt::last_endpoint);
    for (int i = 0; i < count; ++i) {
      clients_.emplace_back(context_, zmq::socket_type::dealer);
      clients_.back().set(zmq::sockopt::linger, 0);
      clients_.back().set(zmq::sockopt::reconnect_ivl, -1);  // one attempt each: one event each
      clients_.back().connect(endpoint);
    }
  }

  zmq::context_t context_{1};
  zmq::socket_t router_{context_, zmq::socket_type::router};
  std::vector<zmq::socket_t> clients_;  // declared after router_: closed first
};

TEST_F(HandshakeMonitorTest, APlaintextClientIsAMechanismMismatch) {
  HandshakeMonitor monitor(context_, router_);
  ASSERT_TRUE(monitor.ok());
  ConnectPlaintextClients(1);
  std::vector<HandshakeFailure> failures;
  for (const Clock::time_point deadline = Clock::now() + 5s; failures.empty() && Clock::now() < deadline;) {
    failures = monitor.Drain();
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(IsMechanismMismatch(failures[0])) << DescribeHandshakeFailure(failures[0]);
  EXPECT_FALSE(IsCryptographicError(failures[0]));
}

TEST_F(HandshakeMonitorTest, OneDrainReturnsAtMostTheCapAndLaterOnesTheRest) {
  HandshakeMonitor monitor(context_, router_);
  ASSERT_TRUE(monitor.ok());
  const int extra = 16, total = static_cast<int>(kMaxHandshakeEventsPerDrain) + extra;
  ConnectPlaintextClients(total);
  // Let every handshake fail (milliseconds each on loopback) so that all events are queued at once.
  std::this_thread::sleep_for(1500ms);
  const std::vector<HandshakeFailure> first = monitor.Drain();
  EXPECT_EQ(first.size(), kMaxHandshakeEventsPerDrain);
  std::size_t seen = first.size();
  for (const Clock::time_point deadline = Clock::now() + 5s;
       seen < static_cast<std::size_t>(total) && Clock::now() < deadline;) {
    const std::vector<HandshakeFailure> more = monitor.Drain();
    EXPECT_LE(more.size(), kMaxHandshakeEventsPerDrain);
    seen += more.size();
    if (more.empty()) std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(seen, static_cast<std::size_t>(total));
  std::this_thread::sleep_for(200ms);
  EXPECT_TRUE(monitor.Drain().empty()) << "more failures than clients";
}

TEST_F(HandshakeMonitorTest, TwoSocketsInOneContextEachGetTheirOwnMonitor) {
  zmq::socket_t other(context_, zmq::socket_type::router);
  HandshakeMonitor first(context_, router_), second(context_, other);
  EXPECT_TRUE(first.ok());
  EXPECT_TRUE(second.ok());
}

}  // namespace
}  // namespace chainlab
