// Tests of master/zap_handler.h over real sockets in one process: a ROUTER that is a CURVE server
// in the chainlab ZAP domain on tcp://127.0.0.1, the handler served from a poll loop as the
// scheduler serves it, and DEALER clients with listed, unlisted, wrong-server and no keys. The
// pinned behaviour is what reaches the ROUTER: only the listed client's messages. Then crafted ZAP
// requests over inproc for what no real client reaches: other mechanisms, other domains, the cap.
#include "master/zap_handler.h"

#include <chrono>
#include <optional>
#include <utility>
#include <vector>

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
      handler_.emplace(context_, std::vector<std::string>{listed_.public_z85}, std::set<std::string>{});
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
  ZapHandler second(context_, {listed_.public_z85}, {});
  EXPECT_FALSE(second.Bind().ok());
}

// Crafted ZAP requests (RFC 27) sent to the handler over inproc, as libzmq sends them, by a DEALER
// (which, unlike a REQ, may queue many requests): the branches no real CURVE client reaches.
class ZapRequestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(CurveAvailable()) << "this libzmq lacks CURVE";
    ASSERT_TRUE(handler_.Bind().ok());
    dealer_.set(zmq::sockopt::linger, 0);
    dealer_.connect(kZapEndpoint);
  }

  // The 32-byte key of a Z85 one.
  static std::string Binary(const std::string& z85) {
    std::string binary(kCurveKeyBytes, '\0');
    EXPECT_NE(zmq_z85_decode(reinterpret_cast<uint8_t*>(binary.data()), z85.c_str()), nullptr);
    return binary;
  }

  // Queues one request: version 1.0, `id`, `domain`, address 127.0.0.1, no identity, `mechanism`,
  // then `credentials` (one frame each).
  void Send(const std::string& id, const std::string& domain, const std::string& mechanism,
            const std::vector<std::string>& credentials) {
    std::vector<std::string> frames = {"", "1.0", id, domain, "127.0.0.1", "", mechanism};
    frames.insert(frames.end(), credentials.begin(), credentials.end());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      dealer_.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
    }
  }

  // Waits (up to 2 s) until the handler has a request to read.
  void AwaitRequest() { ASSERT_TRUE(WaitReadable(handler_.socket(), 2000ms)) << "no request reached the handler"; }

  // The replies that have arrived, as {request id, status code}, within `wait` of the first.
  std::vector<std::pair<std::string, std::string>> Replies(std::chrono::milliseconds wait = 200ms) {
    std::vector<std::pair<std::string, std::string>> replies;
    while (WaitReadable(dealer_, wait)) {
      std::vector<std::string> frames;
      zmq::message_t frame;
      do {
        if (!dealer_.recv(frame, zmq::recv_flags::dontwait)) break;
        frames.push_back(frame.to_string());
      } while (frame.more());
      // empty delimiter, "1.0", request id, status code, status text, user id, metadata
      EXPECT_EQ(frames.size(), 7u);
      if (frames.size() >= 4) replies.emplace_back(frames[2], frames[3]);
    }
    return replies;
  }

  // Sends one request, serves it, and returns its status code ("" if no reply).
  std::string StatusOf(const std::string& domain, const std::string& mechanism,
                       const std::vector<std::string>& credentials) {
    Send("r", domain, mechanism, credentials);
    AwaitRequest();
    EXPECT_EQ(handler_.ServeWaiting(), 1);
    const auto replies = Replies();
    return replies.size() == 1 ? replies[0].second : "";
  }

  zmq::context_t context_{1};
  const CurveKeyPair listed_ = NewPair(), unlisted_ = NewPair();
  ZapHandler handler_{context_, {listed_.public_z85}, {}};
  zmq::socket_t dealer_{context_, zmq::socket_type::dealer};
};

TEST_F(ZapRequestTest, AListedCurveKeyInTheChainlabDomainGets200) {
  EXPECT_EQ(StatusOf(kZapDomain, "CURVE", {Binary(listed_.public_z85)}), "200");
  EXPECT_EQ(handler_.accepted(), 1);
}

TEST_F(ZapRequestTest, AnUnlistedCurveKeyGets400) {
  EXPECT_EQ(StatusOf(kZapDomain, "CURVE", {Binary(unlisted_.public_z85)}), "400");
}

TEST_F(ZapRequestTest, PlainAndNullMechanismsGet400) {
  EXPECT_EQ(StatusOf(kZapDomain, "PLAIN", {"user", "password"}), "400");
  EXPECT_EQ(StatusOf(kZapDomain, "NULL", {}), "400");
  // A PLAIN username that happens to be a listed key's bytes is still not a CURVE key.
  EXPECT_EQ(StatusOf(kZapDomain, "PLAIN", {Binary(listed_.public_z85)}), "400");
  EXPECT_EQ(handler_.accepted(), 0);
  EXPECT_EQ(handler_.refused(), 3);
}

TEST_F(ZapRequestTest, AListedKeyInAnotherDomainGets400) {
  EXPECT_EQ(StatusOf("other", "CURVE", {Binary(listed_.public_z85)}), "400");
  EXPECT_EQ(StatusOf("", "CURVE", {Binary(listed_.public_z85)}), "400");
  EXPECT_EQ(handler_.accepted(), 0);
}

TEST_F(ZapRequestTest, OneServeAnswersAtMostTheCapAndLaterOnesTheRest) {
  constexpr int kExtra = 10;
  for (int i = 0; i < kMaxZapRequestsPerTurn + kExtra; ++i) {
    Send(std::to_string(i), kZapDomain, "CURVE", {Binary(listed_.public_z85)});
  }
  AwaitRequest();
  EXPECT_EQ(handler_.ServeWaiting(), kMaxZapRequestsPerTurn);
  const auto first = Replies();
  ASSERT_EQ(first.size(), static_cast<std::size_t>(kMaxZapRequestsPerTurn));
  for (int i = 0; i < kMaxZapRequestsPerTurn; ++i) EXPECT_EQ(first[i].first, std::to_string(i)) << "out of order";
  // The rest are still waiting, and the socket says so: the poll loop comes back for them.
  ASSERT_TRUE(WaitReadable(handler_.socket(), 0ms));
  EXPECT_EQ(handler_.ServeWaiting(), kExtra);
  EXPECT_EQ(Replies().size(), static_cast<std::size_t>(kExtra));
  EXPECT_EQ(handler_.ServeWaiting(), 0);
  EXPECT_EQ(handler_.accepted(), kMaxZapRequestsPerTurn + kExtra);
}

}  // namespace
}  // namespace chainlab
