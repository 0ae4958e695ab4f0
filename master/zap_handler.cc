#include "master/zap_handler.h"

#include <spdlog/spdlog.h>

#include "common/net_address.h"
#include "proto/curve_keys.h"

namespace chainlab {
namespace {

// Request frames (RFC 27): version, request id, domain, address, identity, mechanism, credentials...
constexpr std::size_t kVersion = 0, kRequestId = 1, kDomain = 2, kAddress = 3, kMechanism = 5, kCredentials = 6;

std::vector<std::string> Reply(const std::string& request_id, const std::string& code, const std::string& text,
                               const std::string& user_id) {
  return {"1.0", request_id, code, text, user_id, ""};  // the last frame: no metadata
}

}  // namespace

ZapHandler::ZapHandler(zmq::context_t& context, const std::vector<std::string>& allowed,
                       std::set<std::string> own_addresses)
    : socket_(context, zmq::socket_type::rep),
      own_addresses_(std::move(own_addresses)),
      refusal_log_(kHandshakeReportInterval) {
  socket_.set(zmq::sockopt::linger, 0);
  SetAllowed(allowed);
}

void ZapHandler::SetAllowed(const std::vector<std::string>& allowed) {
  allowed_.clear();
  for (const std::string& key : allowed) allowed_.insert(PublicKey(key));
}

Status ZapHandler::Bind() {
  try {
    socket_.bind(kZapEndpoint);
  } catch (const zmq::error_t& error) {
    return Status::Internal(std::string("cannot bind the ZAP handler at ") + kZapEndpoint + ": " + error.what());
  }
  return Status::Ok();
}

int ZapHandler::ServeWaiting() {
  int answered = 0;
  for (; answered < kMaxZapRequestsPerTurn; ++answered) {
    std::vector<std::string> request;
    try {
      zmq::message_t frame;
      if (!socket_.recv(frame, zmq::recv_flags::dontwait)) return answered;
      request.push_back(frame.to_string());
      while (frame.more()) {  // the frames of one request arrive together
        if (!socket_.recv(frame, zmq::recv_flags::dontwait)) break;
        request.push_back(frame.to_string());
      }
      const std::vector<std::string> reply = Decide(request);
      for (std::size_t i = 0; i < reply.size(); ++i) {
        socket_.send(zmq::buffer(reply[i]), i + 1 < reply.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
      }
    } catch (const zmq::error_t& error) {
      if (error.num() != EINTR) spdlog::error("ZAP handler: {}", error.what());  // EINTR: the loop comes back
      return answered;
    }
  }
  return answered;
}

std::vector<std::string> ZapHandler::Decide(const std::vector<std::string>& request) {
  const std::string request_id = request.size() > kRequestId ? request[kRequestId] : "";
  if (request.size() <= kMechanism || request[kVersion] != "1.0") {
    ++refused_;
    spdlog::error("ZAP handler: a malformed request ({} frames); refused", request.size());
    return Reply(request_id, "500", "malformed ZAP request", "");
  }
  const std::string& address = request[kAddress];
  const std::string& mechanism = request[kMechanism];
  std::string key;
  if (mechanism == "CURVE" && request.size() > kCredentials && request[kCredentials].size() == kCurveKeyBytes) {
    key = Z85EncodeKey(request[kCredentials]);
  }
  const PublicKey public_key(key);
  const Machine machine(MachineOfAddress(address, own_addresses_));
  if (request[kDomain] == kZapDomain && !key.empty() && Allowed(public_key, machine)) {
    ++accepted_;
    if (announced_.insert(public_key).second) spdlog::info("accepted CURVE key {} (first seen from {})", key, address);
    else spdlog::debug("accepted CURVE key {} from {}", key, address);
    return Reply(request_id, "200", "OK", key);
  }
  ++refused_;
  const std::string why = mechanism != "CURVE"             ? "mechanism " + mechanism + ", not CURVE"
                          : key.empty()                    ? "no CURVE key"
                          : request[kDomain] != kZapDomain ? "ZAP domain '" + request[kDomain] + "'"
                          : Denied(public_key, machine)    ? "key cut off by the master from this address"
                                                           : "key not on the allow-list";
  if (const int count = refusal_log_.Occurred(address + " " + key + " " + why)) {
    spdlog::warn("refused a worker from {} with CURVE key {}: {}{}", address, key.empty() ? "(none)" : key, why,
                 count > 1 ? " (" + std::to_string(count) + " attempts since the last report)" : "");
  }
  return Reply(request_id, "400", why, "");
}

}  // namespace chainlab
