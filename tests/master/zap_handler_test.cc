// Tests of master/zap_handler.h over real sockets in one process: a ROUTER that is a CURVE server
// in the chainlab ZAP domain on tcp://127.0.0.1, the handler served from a poll loop as the
// scheduler serves it, and DEALER clients with listed, unlisted, wrong-server and no keys. The
// pinned behaviour is what reaches the ROUTER: only the listed client's messages.
#include "master/zap_handler.h"

#include <chrono>
#include <optional>

#include <gtest/gtest.h>

#include "proto/curve_keys.h"
#include "proto/zmq_wait.h"

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

CurveKeyPair NewPair() {
  auto keys = GenerateKeyPair();
  EXPECT_TRUE(keys.ok()) << keys.status().message();
  return keys.ok() ? keys.value() : CurveKeyPair{};
}

class ZapHandlerTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(CurveAvailable()) << "this libzmq lacks CURVE"; }

  // Binds the CURVE server (after the handler, if `with_handler`).
  void StartServer(bool with_handler) {
    if (with_handler) {
      handler_.emplace(context_, std::vector<std::string>{listed_.public_z85});
      ASSERT_TRUE(handler_->Bind().ok());
    }
    router_.set(zmq::sockopt::linger, 0);
    router_.set(zmq::sockopt::zap_domain, kZapDomain);
    router_.set(zmq::sockopt::curve_server, 1);
    router_.set(zmq::sockopt::curve_secretkey, server_.secret_z85);
    router_.bind("tcp://127.0.0.1:*");
    endpoint_ = router_.get(zmq::sockopt::last_endpoint);
  }

  // A DEALER with `keys` (none: plaintext) that trusts `server_public`, sending `text` at once
  // (queued until its handshake completes, if ever).
  zmq::socket_t Client(const std::optional<CurveKeyPair>& keys, const std::string& server_public,
                       const std::string& text) {
    zmq::socket_t dealer(context_, zmq::socket_type::dealer);
    dealer.set(zmq::sockopt::linger, 0);
    if (keys) {
      dealer.set(zmq::sockopt::curve_serverkey, server_public);
      dealer.set(zmq::sockopt::curve_publickey, keys->public_z85);
      dealer.set(zmq::sockopt::curve_secretkey, keys->secret_z85);
    }
    dealer.connect(endpoint_);
    dealer.send(zmq::buffer(text), zmq::send_flags::dontwait);
    return dealer;
  }

  // Serves the handler and collects what reaches the ROUTER for `duration` (or until a message
  // arrives, with `until_message`).
  std::vector<std::string> Serve(std::chrono::milliseconds duration, bool until_message = false) {
    std::vector<std::string> received;
    const Clock::time_point deadline = Clock::now() + duration;
    while (Clock::now() < deadline && !(until_message && !received.empty())) {
      const std::vector<bool> readable = WaitReadable({&router_, handler_ ? &handler_->socket() : nullptr}, 20ms);
      if (readable[1]) handler_->ServeWaiting();
      if (!readable[0]) continue;
      zmq::message_t identity, body;
      while (router_.recv(identity, zmq::recv_flags::dontwait)) {
        if (identity.more() && router_.recv(body, zmq::recv_flags::dontwait)) received.push_back(body.to_string());
      }
    }
    return received;
  }

  zmq::context_t context_{1};
  std::optional<ZapHandler> handler_;  // destroyed before context_
  zmq::socket_t router_{context_, zmq::socket_type::router};
  std::string endpoint_;
  const CurveKeyPair server_ = NewPair(), listed_ = NewPair(), unlisted_ = NewPair();
};

TEST_F(ZapHandlerTest, AListedKeyGetsItsMessagesThrough) {
  StartServer(true);
  zmq::socket_t client = Client(listed_, server_.public_z85, "hello from a listed key");
  EXPECT_EQ(Serve(5s, true), std::vector<std::string>{"hello from a listed key"});
  EXPECT_EQ(handler_->accepted(), 1);
  EXPECT_EQ(handler_->refused(), 0);
}

TEST_F(ZapHandlerTest, AnUnlistedKeyIsRefusedAndNoMessageOfItArrives) {
  StartServer(true);
  zmq::socket_t client = Client(unlisted_, server_.public_z85, "hello from an unlisted key");
  EXPECT_TRUE(Serve(1500ms).empty());
  EXPECT_GE(handler_->refused(), 1) << "the handler was never asked";
  EXPECT_EQ(handler_->accepted(), 0);
}

TEST_F(ZapHandlerTest, AClientWithTheWrongServerKeyGetsNoMessageThrough) {
  StartServer(true);
  zmq::socket_t client = Client(listed_, unlisted_.public_z85, "hello to the wrong server key");
  EXPECT_TRUE(Serve(1500ms).empty());
  EXPECT_EQ(handler_->accepted(), 0) << "a client that cannot prove the server's key reached ZAP";
}

TEST_F(ZapHandlerTest, APlaintextClientGetsNoMessageThrough) {
  StartServer(true);
  zmq::socket_t client = Client(std::nullopt, "", "hello in plaintext");
  EXPECT_TRUE(Serve(1500ms).empty());
  EXPECT_EQ(handler_->accepted(), 0);
}

TEST_F(ZapHandlerTest, AfterRefusalsTheListedKeyStillGetsThrough) {
  StartServer(true);
  zmq::socket_t unlisted = Client(unlisted_, server_.public_z85, "unlisted");
  zmq::socket_t plaintext = Client(std::nullopt, "", "plaintext");
  EXPECT_TRUE(Serve(500ms).empty());
  zmq::socket_t listed = Client(listed_, server_.public_z85, "listed");
  EXPECT_EQ(Serve(5s, true), std::vector<std::string>{"listed"});
}

// Why the scheduler binds the handler before the ROUTER: libzmq 4.3 lets every CURVE client in
// while no ZAP handler is bound. If this ever fails, libzmq enforces ZAP by itself.
TEST_F(ZapHandlerTest, WithoutABoundHandlerLibzmqLetsAnyCurveKeyIn) {
  StartServer(false);
  zmq::socket_t client = Client(unlisted_, server_.public_z85, "unlisted, no handler");
  EXPECT_EQ(Serve(5s, true), std::vector<std::string>{"unlisted, no handler"});
}

TEST_F(ZapHandlerTest, ASecondHandlerInTheSameContextCannotBind) {
  StartServer(true);
  ZapHandler second(context_, {listed_.public_z85});
  EXPECT_FALSE(second.Bind().ok());
}

}  // namespace
}  // namespace chainlab
