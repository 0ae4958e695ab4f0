#include "worker/evaluator_peer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <memory>
#include <set>
#include <thread>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/duration_text.h"
#include "common/host.h"
#include "proto/evaluation_wire.h"
#include "proto/handshake_monitor.h"
#include "proto/wire.h"
#include "proto/zmq_wait.h"
#include "worker/evaluate.h"
#include "worker/model_description.h"
#include "worker/null_evaluator.h"
#include "worker/numerics_fingerprint.h"
#include "worker/ode_runtime.h"

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;

long MillisSince(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t).count();
}

bool Send(zmq::socket_t& socket, wire::Envelope& envelope) {
  const std::string bytes = EncodeEnvelope(envelope);
  return socket.send(zmq::buffer(bytes), zmq::send_flags::dontwait).has_value();
}

// One connection's life: returns when the master is gone (reconnect), refused us, we stop, or no
// master was heard from for give_up_after_ms.
enum class SessionEnd { kMasterGone, kRefused, kStopped, kCampaignComplete, kGaveUp };

// True when options.give_up_after_ms is set and no master was heard from for that long.
bool TimeToGiveUp(const EvaluatorOptions& options, Clock::time_point last_heard) {
  return options.give_up_after_ms > 0 && MillisSince(last_heard) >= options.give_up_after_ms;
}

class Session {
 public:
  // `last_heard`: when a master last sent anything, across sessions (updated here).
  Session(zmq::context_t& context, const EvaluatorOptions& options, const std::string& numerics,
          const std::atomic<bool>& stop, Clock::time_point& last_heard)
      : options_(options),
        numerics_(numerics),
        stop_(stop),
        last_heard_(last_heard),
        socket_(context, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(4 * kMaxMessageBytes));
    if (options.curve) {
      socket_.set(zmq::sockopt::curve_serverkey, options.curve->server_public_z85);
      socket_.set(zmq::sockopt::curve_publickey, options.curve->public_z85);
      socket_.set(zmq::sockopt::curve_secretkey, options.curve->secret_z85);
    }
    monitor_ = std::make_unique<HandshakeMonitor>(context, socket_);  // before connect: no event missed
    socket_.connect(options.endpoint);
  }

  SessionEnd Run(bool* welcomed) {
    SendHello();
    last_received_ = Clock::now();
    while (true) {
      if (stop_.load()) return Leave();
      // Wait for a message while idle; only peek while there is work queued.
      if (WaitReadable(socket_, std::chrono::milliseconds(work_.empty() ? options_.heartbeat_ms / 2 : 0))) {
        if (auto end = Receive(welcomed)) return *end;
      }
      if (HandshakeRefused()) return SessionEnd::kRefused;
      if (TimeToGiveUp(options_, last_heard_)) return SessionEnd::kGaveUp;
      // Checked right after receiving: what the master sent during a long evaluation counts.
      if (MillisSince(last_received_) >= options_.master_timeout_ms) {
        spdlog::warn("master at {} silent for {} ms: reconnecting", options_.endpoint, MillisSince(last_received_));
        return SessionEnd::kMasterGone;
      }
      if (!work_.empty()) EvaluateOne();
      HeartbeatIfDue();
    }
  }

 private:
  // A heartbeat if nothing was sent for a heartbeat interval; also called after every simulated step,
  // so that an evaluation of any length keeps the worker alive in the master's eyes.
  void HeartbeatIfDue() {
    if (MillisSince(last_sent_) < options_.heartbeat_ms) return;
    wire::Envelope heartbeat;
    heartbeat.mutable_heartbeat();
    Send(socket_, heartbeat);
    last_sent_ = Clock::now();
  }

  void SendHello() {
    wire::Envelope hello;
    wire::Hello* h = hello.mutable_hello();
    h->set_worker_id(options_.worker_id);
    h->set_host(HostName());
    h->set_pid(static_cast<std::uint32_t>(getpid()));
    h->set_capacity(static_cast<std::uint32_t>(options_.capacity));
    h->set_model_fingerprint(ModelFingerprint());
    h->set_null_evaluator(options_.null_evaluator);
    h->set_group(options_.group);
    h->set_numerics_fingerprint(numerics_);
    h->set_cpu(CpuDescription());
    Send(socket_, hello);
    last_sent_ = last_hello_ = Clock::now();
  }

  // Reads the handshake failures: true if the master's ZAP handler refused our key (for good: this
  // evaluator exits; a key listed later is taken by a new worker, e.g. systemd's restart). Other
  // failures are logged, each kind once per session.
  bool HandshakeRefused() {
    for (const HandshakeFailure& failure : monitor_->Drain()) {
      if (failure.kind == HandshakeFailure::Kind::kAuth) {
        spdlog::error(
            "the master at {} refused this worker's CURVE key {}: {} (is the key on the master's --allow list?)",
            options_.endpoint, options_.curve ? options_.curve->public_z85 : "(none)",
            DescribeHandshakeFailure(failure));
        return true;
      }
      const std::string what = DescribeHandshakeFailure(failure);
      if (!handshake_warned_.insert(what).second) continue;  // each kind of failure once per session
      std::string hint;
      if (IsMechanismMismatch(failure) && options_.curve) {
        hint = "the master does not use CURVE (drop --curve-key/--server-public, or give the master keys)";
      } else if (!options_.curve) {
        hint = "does the master require CURVE? then give this worker --curve-key and --server-public";
      } else {
        hint = "is --server-public the public key of this master?";
      }
      spdlog::warn("handshake with the master at {} failed: {}; {}", options_.endpoint, what, hint);
    }
    return false;
  }

  // Handles every message waiting; returns a session end if one of them ends the session.
  std::optional<SessionEnd> Receive(bool* welcomed) {
    zmq::message_t message;
    while (socket_.recv(message, zmq::recv_flags::dontwait)) {
      last_received_ = last_heard_ = Clock::now();
      auto decoded = DecodeEnvelope(message.data(), message.size());
      if (!decoded.ok()) {
        spdlog::warn("refusing a message from the master: {}", decoded.message());
        continue;
      }
      wire::Envelope& envelope = decoded.value();
      switch (envelope.body_case()) {
        case wire::Envelope::kWelcome:
          *welcomed = true;
          spdlog::info("joined campaign '{}' at {}", envelope.welcome().campaign(), options_.endpoint);
          break;
        case wire::Envelope::kRequest:
          for (const auto& item : envelope.request().items()) work_.push_back(item);
          break;
        case wire::Envelope::kCancel: {
          const auto& ids = envelope.cancel().evaluation_ids();
          const std::set<std::uint64_t> cancelled(ids.begin(), ids.end());
          std::erase_if(work_,
                        [&](const wire::EvaluationItem& item) { return cancelled.count(item.evaluation_id()) > 0; });
          break;
        }
        case wire::Envelope::kHeartbeat: break;
        case wire::Envelope::kDrain: spdlog::info("master asks to drain: {}", envelope.drain().reason()); break;
        case wire::Envelope::kShutdown:
          work_.clear();
          if (envelope.shutdown().campaign_complete() && options_.exit_when_complete) {
            spdlog::info("master is shutting down ({}); exiting (--exit-when-complete)", envelope.shutdown().reason());
            return SessionEnd::kCampaignComplete;
          }
          spdlog::info("master is shutting down ({}); will reconnect", envelope.shutdown().reason());
          return SessionEnd::kMasterGone;
        case wire::Envelope::kReject:
          if (envelope.reject().fatal()) {
            spdlog::error("master refused this worker: {}", envelope.reject().reason());
            return SessionEnd::kRefused;
          }
          if (envelope.reject().code() == wire::REJECT_UNKNOWN_WORKER) {
            // The master does not know us (it restarted, or dropped us as silent): the items we
            // hold were leased by a master session that is gone, and are leased again by this one;
            // drop them, and say hello once, not once per reject.
            work_.clear();
            if (MillisSince(last_hello_) >= options_.heartbeat_ms) SendHello();

          } else {
            spdlog::warn("master rejected a message: {}", envelope.reject().reason());
          }
          break;
        default: spdlog::warn("unexpected {} from the master", BodyName(envelope));
      }
    }
    return std::nullopt;
  }

  // Evaluates the next queued item and sends its result; a null evaluator answers everything queued
  // in one message (it exists to measure the master, so it must not be the bottleneck).
  void EvaluateOne() {
    wire::Envelope reply;
    do {
      // The runs' own next evaluations before the ones evaluated ahead (docs/speculation.md); a null
      // evaluator answers everything at once, in order.
      auto next = work_.begin();
      if (!options_.null_evaluator) {
        next = std::find_if(work_.begin(), work_.end(), [](const wire::EvaluationItem& i) { return !i.speculative(); });
        if (next == work_.end()) next = work_.begin();
      }
      const wire::EvaluationItem item = std::move(*next);
      work_.erase(next);
      wire::EvaluationResult* out = reply.mutable_results()->add_results();
      if (options_.null_evaluator) {
        ToWire(NullEvaluation(item), item.evaluation_id(), out);
        continue;
      }
      auto input = FromWire(item);
      if (input.ok() && FingerprintOf(input.value().model) != item.model_fingerprint()) {
        input = Status::InvalidArgument("its variant is robot model " + item.model_fingerprint() +
                                        ", this worker builds model " + FingerprintOf(input.value().model) +
                                        " from its open choices (another chainlab build?)");
      }
      SimulationOptions simulation;
      simulation.after_step = [this](int) { HeartbeatIfDue(); };
      simulation.models = &models_;
      auto result = input.ok() ? Evaluate(input.value(), simulation) : Result<EvaluationResult>(input.status());
      if (result.ok()) {
        ToWire(result.value(), item.evaluation_id(), out);
      } else {
        out->set_evaluation_id(item.evaluation_id());
        out->set_error(result.status().message());
        spdlog::warn("refused evaluation {}: {}", item.evaluation_id(), result.status().message());
      }
    } while (options_.null_evaluator && !work_.empty());
    Send(socket_, reply);
    last_sent_ = Clock::now();
  }

  SessionEnd Leave() {
    wire::Envelope drain;
    drain.mutable_drain()->set_reason("worker stopping");
    socket_.set(zmq::sockopt::linger, 2000);  // let the last result and the drain reach the master
    Send(socket_, drain);
    return SessionEnd::kStopped;
  }

  // The model fingerprint of a variant's open choices, computed once per variant.
  const std::string& FingerprintOf(const ModelParameters& params) {
    for (const auto& [known, fingerprint] : fingerprints_) {
      if (known == params) return fingerprint;
    }
    fingerprints_.push_back({params, ModelFingerprint(params)});
    return fingerprints_.back().second;
  }

  const EvaluatorOptions& options_;
  RobotModels models_;  // the robots of the variants this evaluator was given
  std::vector<std::pair<ModelParameters, std::string>> fingerprints_;
  const std::string& numerics_;  // this process's numerics fingerprint ("" for a null evaluator)
  const std::atomic<bool>& stop_;
  Clock::time_point& last_heard_;
  zmq::socket_t socket_;
  std::unique_ptr<HandshakeMonitor> monitor_;  // of socket_; destroyed before it
  std::set<std::string> handshake_warned_;     // failures already logged in this session
  std::deque<wire::EvaluationItem> work_;
  Clock::time_point last_sent_ = Clock::now();
  Clock::time_point last_received_ = Clock::now();
  Clock::time_point last_hello_ = Clock::now();
};

}  // namespace

int RunEvaluator(const EvaluatorOptions& options, const std::atomic<bool>& stop) {
  std::string numerics;
  if (!options.null_evaluator) {
    if (Status ode = InitOde(); !ode.ok()) {
      spdlog::error("{}", ode.message());
      return kEvaluatorFailed;
    }
    auto fingerprint = NumericsFingerprint();
    if (!fingerprint.ok()) {
      spdlog::error("cannot compute the numerics fingerprint: {}", fingerprint.status().message());
      return kEvaluatorFailed;
    }
    numerics = fingerprint.value();
  }
  zmq::context_t context(1);
  int backoff_ms = options.backoff_initial_ms;
  Clock::time_point last_heard = Clock::now();
  while (!stop.load()) {
    bool welcomed = false;
    SessionEnd end;
    try {
      Session session(context, options, numerics, stop, last_heard);
      end = session.Run(&welcomed);
    } catch (const zmq::error_t& error) {
      if (error.num() == EINTR) continue;  // a signal during a send: the loop sees the stop flag
      spdlog::error("cannot connect to {}: {}", options.endpoint, error.what());
      return kEvaluatorFailed;
    }
    if (end == SessionEnd::kStopped) return kEvaluatorStopped;
    if (end == SessionEnd::kRefused) return kEvaluatorRefused;
    if (end == SessionEnd::kCampaignComplete) return kEvaluatorDone;
    if (end == SessionEnd::kGaveUp) break;
    if (welcomed) backoff_ms = options.backoff_initial_ms;
    // Back off before reconnecting, waking early to stop or to give up.
    for (int waited = 0; waited < backoff_ms && !stop.load() && !TimeToGiveUp(options, last_heard); waited += 50) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (TimeToGiveUp(options, last_heard)) break;
    backoff_ms = std::min(backoff_ms * 2, options.backoff_max_ms);
  }
  if (stop.load()) return kEvaluatorStopped;
  spdlog::error("no master answered at {} for {} (--give-up-after): giving up", options.endpoint,
                FormatDuration(static_cast<double>(MillisSince(last_heard)) / 1000));
  return kEvaluatorGaveUp;
}

}  // namespace chainlab
