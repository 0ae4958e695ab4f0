#include "master/scheduler.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "master/zap_handler.h"
#include "proto/evaluation_wire.h"
#include "proto/handshake_monitor.h"
#include "proto/repeat_limiter.h"
#include "proto/wire.h"
#include "proto/zmq_wait.h"

namespace chainlab {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Evaluation ids are (run, the run's evaluation ordinal): the same evaluation always gets the same
// id, so a result computed for an earlier master of the same campaign is still the right answer.
std::uint64_t EvaluationId(int run_id, std::int64_t ordinal) {
  return (static_cast<std::uint64_t>(run_id) << 40) | static_cast<std::uint64_t>(ordinal);
}

std::string Hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

struct Worker {
  std::string identity;  // ZeroMQ routing id
  WorkerRecord record;
  Clock::time_point last_seen, last_sent;
  int in_flight = 0;
  std::int64_t evaluations = 0;  // results accepted, since the last commit
  int slots() const { return record.capacity; }
};

struct Lease {
  int run_id;
  PendingEvaluation pending;
  std::string worker;  // identity
  Clock::time_point deadline;
};

class Scheduler {
 public:
  Scheduler(const CampaignConfig& config, std::string_view fingerprint, Store& store, std::vector<RunState> runs,
            const MasterOptions& options)
      : config_(config),
        fingerprint_(fingerprint),
        store_(store),
        runs_(std::move(runs)),
        options_(options),
        socket_(context_, zmq::socket_type::router) {}

  Result<MasterSummary> Run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_bound) {
    socket_.set(zmq::sockopt::linger, 1000);
    socket_.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(4 * kMaxMessageBytes));
    socket_.set(zmq::sockopt::router_handover, 1);
    if (Status s = SetUpCurve(); !s.ok()) return s;
    try {
      socket_.bind(options_.bind);
    } catch (const zmq::error_t& error) {
      return Status::IoError("cannot bind " + options_.bind + ": " + error.what());
    }
    const std::string endpoint = socket_.get(zmq::sockopt::last_endpoint);
    spdlog::info("campaign '{}': {} runs, listening on {} ({})", config_.name, runs_.size(), endpoint,
                 zap_ ? "CURVE, " + std::to_string(options_.curve->allowed.size()) + " allowed worker key(s)"
                      : std::string("plaintext, no authentication"));
    if (on_bound) on_bound(endpoint);

    for (RunState& run : runs_) {
      if (run.phase == RunPhase::kDone) ++done_;
      else if (BudgetSpent(config_, run)) MarkDone(run);
      else ready_.push_back(run.run_id);
    }
    start_ = last_commit_ = last_progress_ = Clock::now();
    start_steps_ = TotalSteps();

    while (!stop.load() && !AllDone()) {
      // The ZAP handler first: a handshake waiting on it holds up a worker's hello.
      const std::vector<bool> readable =
          WaitReadable({&socket_, zap_ ? &zap_->socket() : nullptr},
                       std::chrono::milliseconds(std::max(10, options_.heartbeat_ms / 4)));
      if (readable[1]) zap_->ServeWaiting();
      if (readable[0]) ReceiveAll();
      LogHandshakeFailures();
      Dispatch();
      const Clock::time_point now = Clock::now();
      SendHeartbeats(now);
      PurgeWorkers(now);
      ExpireLeases(now);
      if (Seconds(now - last_commit_) >= options_.commit_interval_seconds) {
        if (Status s = Commit(); !s.ok()) return s;
      }
      if (options_.progress && Seconds(now - last_progress_) >= options_.progress_interval_seconds) {
        PrintProgress(now);
      }
    }
    MasterSummary summary;
    summary.complete = AllDone();
    summary.evaluations = applied_;
    summary.wall_seconds = Seconds(Clock::now() - start_);
    if (Status s = Commit(); !s.ok()) return s;
    // Tell every worker we are going away, so that it reconnects later rather than waiting.
    for (auto& [identity, worker] : workers_) {
      wire::Envelope bye;
      bye.mutable_shutdown()->set_reason(summary.complete ? "campaign complete" : "master stopping");
      SendTo(identity, bye);
    }
    if (options_.progress) PrintProgress(Clock::now());
    spdlog::info("{}: {} evaluations in {:.1f} s; database committed",
                 summary.complete ? "campaign complete" : "stopped", applied_, summary.wall_seconds);
    return summary;
  }

 private:
  // With keys: the ZAP handler bound (before the ROUTER binds: libzmq lets every CURVE client in
  // while no handler is bound), the ROUTER a CURVE server in the ZAP domain, its handshake
  // failures monitored.
  Status SetUpCurve() {
    if (!options_.curve) return Status::Ok();
    zap_ = std::make_unique<ZapHandler>(context_, options_.curve->allowed);
    if (Status s = zap_->Bind(); !s.ok()) return s;
    try {
      socket_.set(zmq::sockopt::zap_domain, kZapDomain);
      socket_.set(zmq::sockopt::curve_server, 1);
      socket_.set(zmq::sockopt::curve_secretkey, options_.curve->secret_z85);
    } catch (const zmq::error_t& error) {
      return Status::FailedPrecondition(std::string("cannot make the master a CURVE server: ") + error.what());
    }
    monitor_ = std::make_unique<HandshakeMonitor>(context_, socket_);
    if (!monitor_->ok()) spdlog::warn("cannot monitor handshakes: failed ones (plaintext clients) will not be logged");
    return Status::Ok();
  }

  // Handshakes that failed before ZAP: the ZAP handler logs its own refusals (kAuth).
  void LogHandshakeFailures() {
    if (!monitor_) return;
    for (const HandshakeFailure& failure : monitor_->Drain()) {
      if (failure.kind == HandshakeFailure::Kind::kAuth) continue;
      const std::string hint = IsMechanismMismatch(failure)    ? ": a client without CURVE keys (plaintext)?"
                               : IsCryptographicError(failure) ? ": a worker with the wrong --server-public key?"
                                                               : "";
      const std::string what = DescribeHandshakeFailure(failure);
      if (const int count = handshake_log_.Occurred(what)) {
        spdlog::warn("refused a connection on {}: {}{}{}", failure.endpoint, what, hint,
                     count > 1 ? " (" + std::to_string(count) + " since the last report)" : "");
      }
    }
  }

  bool AllDone() const { return done_ == static_cast<int>(runs_.size()); }
  std::size_t CountDone() const { return static_cast<std::size_t>(done_); }
  // A run whose budget is spent: done, recorded, counted.
  void MarkDone(RunState& run) {
    run.phase = RunPhase::kDone;
    store_.RecordRunState(run);
    ++done_;
  }
  std::int64_t TotalSteps() const {
    std::int64_t n = 0;
    for (const RunState& r : runs_) n += r.steps_spent;
    return n;
  }

  void SendTo(const std::string& identity, wire::Envelope& envelope) {
    const std::string bytes = EncodeEnvelope(envelope);
    socket_.send(zmq::buffer(identity), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
    if (auto it = workers_.find(identity); it != workers_.end()) it->second.last_sent = Clock::now();
  }

  void Reject(const std::string& identity, wire::RejectCode code, const std::string& reason, bool fatal) {
    wire::Envelope reject = MakeReject(code, reason, fatal);
    SendTo(identity, reject);
  }

  void ReceiveAll() {
    while (true) {
      zmq::message_t identity_frame, body;
      if (!socket_.recv(identity_frame, zmq::recv_flags::dontwait)) return;
      if (!identity_frame.more()) continue;  // not from a DEALER: ignore
      // The frames of one message arrive together: reading them never blocks.
      (void)socket_.recv(body, zmq::recv_flags::dontwait);
      const std::string identity = identity_frame.to_string();
      if (body.more()) {  // a chainlab message is one frame: drain the rest and refuse the message
        int frames = 1;
        for (zmq::message_t extra; body.more(); body = std::move(extra), ++frames) {
          (void)socket_.recv(extra, zmq::recv_flags::dontwait);
        }
        const std::string why = "message of " + std::to_string(frames) + " frames (a chainlab message is one frame)";
        spdlog::warn("peer {}: {}; message refused", Hex(identity), why);
        Reject(identity, wire::REJECT_MALFORMED, why, false);
        continue;
      }
      auto decoded = DecodeEnvelope(body.data(), body.size());
      if (!decoded.ok()) {
        spdlog::warn("peer {}: {}; message refused", Hex(identity), decoded.message());
        Reject(identity, decoded.reject_code(), decoded.message(), decoded.fatal());
        if (decoded.error() == DecodeError::kProtocolVersion) DropWorker(identity, "speaks another protocol version");
        continue;
      }
      Handle(identity, decoded.value());
    }
  }

  void Handle(const std::string& identity, const wire::Envelope& envelope) {
    if (envelope.body_case() == wire::Envelope::kHello) return HandleHello(identity, envelope.hello());
    auto it = workers_.find(identity);
    if (it == workers_.end()) {
      if (envelope.body_case() != wire::Envelope::kDrain) {
        Reject(identity, wire::REJECT_UNKNOWN_WORKER, "unknown worker: send hello first", false);
      }
      return;
    }
    Worker& worker = it->second;
    worker.last_seen = Clock::now();
    switch (envelope.body_case()) {
      case wire::Envelope::kResults:
        for (const wire::EvaluationResult& result : envelope.results().results()) HandleResult(worker, result);
        break;
      case wire::Envelope::kHeartbeat: break;
      case wire::Envelope::kDrain:
        spdlog::info("worker {} is leaving: {}", worker.record.worker_id, envelope.drain().reason());
        DropWorker(identity, "left");
        break;
      default:
        spdlog::warn("worker {}: unexpected {}", worker.record.worker_id, BodyName(envelope));
        Reject(identity, wire::REJECT_UNEXPECTED_MESSAGE, "unexpected " + BodyName(envelope), false);
    }
  }

  void HandleHello(const std::string& identity, const wire::Hello& hello) {
    if (hello.model_fingerprint() != fingerprint_) {
      spdlog::warn("refused worker {} ({}:{}): model fingerprint {} differs from the master's {}", hello.worker_id(),
                   hello.host(), hello.pid(), hello.model_fingerprint(), fingerprint_);
      Reject(identity, wire::REJECT_MODEL_FINGERPRINT,
             "model fingerprint " + hello.model_fingerprint() + " differs from the master's " + fingerprint_ +
                 ": this worker simulates another robot model or rules",
             true);
      return;
    }
    if (hello.null_evaluator() && !options_.allow_null_evaluators) {
      spdlog::warn("refused worker {}: a null evaluator, and this master does not allow them", hello.worker_id());
      Reject(identity, wire::REJECT_NULL_EVALUATOR, "null evaluators are not allowed by this master", true);
      return;
    }
    if (hello.capacity() < 1 || hello.capacity() > 4096 || hello.worker_id().empty()) {
      Reject(identity, wire::REJECT_BAD_HELLO,
             "hello with capacity " + std::to_string(hello.capacity()) + " or an empty worker id", true);
      return;
    }
    // A repeated hello on the same connection (the same routing id) is the same worker session: its
    // leases stay; the record is refreshed and the worker welcomed again.
    const bool known = workers_.count(identity) > 0;
    Worker& worker = workers_[identity];
    worker.identity = identity;
    worker.record = {hello.worker_id(), hello.host(), static_cast<int>(hello.pid()), static_cast<int>(hello.capacity()),
                     hello.null_evaluator()};
    worker.last_seen = Clock::now();
    store_.RecordWorker(worker.record);
    if (!known) {
      spdlog::info("worker {} joined ({} slot{}), {} connected", hello.worker_id(), hello.capacity(),
                   hello.capacity() == 1 ? "" : "s", workers_.size());
    }
    wire::Envelope welcome;
    welcome.mutable_welcome()->set_campaign(config_.name);
    welcome.mutable_welcome()->set_heartbeat_ms(static_cast<std::uint32_t>(options_.heartbeat_ms));
    SendTo(identity, welcome);
  }

  // Returns the worker's leases to the queue and forgets it.
  void DropWorker(const std::string& identity, const std::string& why) {
    auto it = workers_.find(identity);
    if (it == workers_.end()) return;
    int requeued = 0;
    for (auto lease = leases_.begin(); lease != leases_.end();) {
      if (lease->second.worker == identity) {
        ready_.push_front(lease->second.run_id);
        lease = leases_.erase(lease);
        ++requeued;
      } else {
        ++lease;
      }
    }
    if (it->second.evaluations) store_.RecordWorkerEvaluations(it->second.record.worker_id, it->second.evaluations);
    spdlog::info("worker {} {}: {} evaluation(s) back in the queue", it->second.record.worker_id, why, requeued);
    workers_.erase(it);
  }

  static std::optional<std::string> InvalidResult(const wire::EvaluationResult& r, const PendingEvaluation& p) {
    if (!std::isfinite(r.fitness()) || r.fitness() < kFitnessMin || r.fitness() > kFitnessMax) {
      return "fitness " + std::to_string(r.fitness()) + " outside [0, 2]";
    }
    if (r.steps_simulated() < 1 || static_cast<int>(r.steps_simulated()) > p.steps) {
      return "steps_simulated " + std::to_string(r.steps_simulated()) + " outside [1, " + std::to_string(p.steps) + "]";
    }
    if (!std::isfinite(r.cpu_seconds()) || r.cpu_seconds() < 0) return "cpu_seconds is not a finite number >= 0";
    if (r.success() && r.fitness() < 1) return "success with fitness below 1";
    return std::nullopt;
  }

  void HandleResult(Worker& worker, const wire::EvaluationResult& result) {
    auto it = leases_.find(result.evaluation_id());
    if (it == leases_.end()) {
      ++ignored_;
      spdlog::info("ignored a result for an unknown or finished evaluation {:#x} from {} (a late duplicate?)",
                   result.evaluation_id(), worker.record.worker_id);
      return;
    }
    Lease& lease = it->second;
    if (lease.worker != worker.identity) {
      // A result from a worker this evaluation was taken away from: still the same deterministic
      // answer, but the lease holder will answer too; keep the lease holder's.
      ++ignored_;
      return;
    }
    if (!result.error().empty()) {
      spdlog::error("worker {} refused evaluation {:#x} of run {}: {}", worker.record.worker_id, result.evaluation_id(),
                    lease.run_id, result.error());
      fatal_ = Status::Internal("worker " + worker.record.worker_id + " refused an evaluation: " + result.error());
      return;
    }
    if (auto problem = InvalidResult(result, lease.pending)) {
      spdlog::warn("worker {} sent an invalid result for evaluation {:#x}: {}; requeued", worker.record.worker_id,
                   result.evaluation_id(), *problem);
      Reject(worker.identity, wire::REJECT_INVALID_RESULT, "invalid result: " + *problem, false);
      ready_.push_front(lease.run_id);
      --worker.in_flight;
      leases_.erase(it);
      return;
    }
    const EvaluationResult r = FromWire(result);
    RunState& run = runs_[lease.run_id];
    const Transition t = Apply(config_, run, lease.pending, r);
    store_.RecordTransition(config_, run, lease.pending, r, t, worker.record.worker_id);
    ++applied_;
    ++worker.evaluations;
    --worker.in_flight;
    if (BudgetSpent(config_, run)) {
      MarkDone(run);
    } else {
      ready_.push_back(lease.run_id);
    }
    leases_.erase(it);
  }

  void Dispatch() {
    if (!fatal_.ok() || workers_.empty()) return;
    // Prefetch only while there are runs enough for every slot to hold that many: near the end of a
    // campaign, items queued at one worker would wait there while another worker idles.
    int slots = 0;
    for (const auto& [identity, worker] : workers_) slots += worker.slots();
    const int active = static_cast<int>(runs_.size() - CountDone());
    const int prefetch = std::clamp(active / std::max(1, slots) - 1, 0, options_.prefetch);
    for (auto& [identity, worker] : workers_) {
      const int room = worker.slots() * (1 + prefetch) - worker.in_flight;
      if (room <= 0 || ready_.empty()) continue;
      wire::Envelope envelope;
      wire::EvaluationRequest* request = envelope.mutable_request();
      while (request->items_size() < std::min(room, options_.max_batch) && !ready_.empty()) {
        const int run_id = ready_.front();
        ready_.pop_front();
        RunState& run = runs_[run_id];
        if (BudgetSpent(config_, run)) {  // cannot happen (checked on every result), but never dispatch past it
          MarkDone(run);
          continue;
        }
        std::optional<PendingEvaluation> pending = NextEvaluation(config_, run);
        if (!pending) continue;
        const std::uint64_t id = EvaluationId(run_id, pending->ordinal);
        ToWire(InputFor(config_, run, *pending), id, static_cast<std::uint64_t>(run_id), request->add_items());
        const auto lease_seconds = options_.lease_base_seconds + options_.lease_per_step_seconds * pending->steps;
        leases_[id] = Lease{
            run_id, std::move(*pending), identity,
            Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(lease_seconds))};
        ++worker.in_flight;
      }
      if (request->items_size() > 0) SendTo(identity, envelope);
    }
  }

  void SendHeartbeats(Clock::time_point now) {
    for (auto& [identity, worker] : workers_) {
      if (std::chrono::duration_cast<std::chrono::milliseconds>(now - worker.last_sent).count() >=
          options_.heartbeat_ms) {
        wire::Envelope heartbeat;
        heartbeat.mutable_heartbeat();
        SendTo(identity, heartbeat);
      }
    }
  }

  void PurgeWorkers(Clock::time_point now) {
    std::vector<std::string> silent;
    for (const auto& [identity, worker] : workers_) {
      if (std::chrono::duration_cast<std::chrono::milliseconds>(now - worker.last_seen).count() >=
          options_.worker_timeout_ms) {
        silent.push_back(identity);
      }
    }
    for (const std::string& identity : silent) DropWorker(identity, "went silent");
  }

  void ExpireLeases(Clock::time_point now) {
    for (auto it = leases_.begin(); it != leases_.end();) {
      if (now >= it->second.deadline) {
        spdlog::warn("lease of evaluation {:#x} (run {}) expired; requeued", it->first, it->second.run_id);
        if (auto w = workers_.find(it->second.worker); w != workers_.end()) --w->second.in_flight;
        ready_.push_front(it->second.run_id);
        it = leases_.erase(it);
      } else {
        ++it;
      }
    }
  }

  Status Commit() {
    for (auto& [identity, worker] : workers_) {
      if (worker.evaluations) store_.RecordWorkerEvaluations(worker.record.worker_id, worker.evaluations);
      worker.evaluations = 0;
    }
    last_commit_ = Clock::now();
    if (Status s = store_.Commit(); !s.ok()) {
      spdlog::error("commit failed: {}", s.message());
      return s;
    }
    return fatal_;
  }

  void PrintProgress(Clock::time_point now) {
    const double elapsed = Seconds(now - start_);
    const double rate = (elapsed > 0) ? applied_ / elapsed : 0;
    double spent = 0, budget = 0;
    int active = 0, done = 0, slots = 0;
    for (const RunState& r : runs_) {
      spent +=
          std::min(config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(r.steps_spent) : r.cpu_seconds_spent,
                   config_.budget_per_run);
      budget += config_.budget_per_run;
      (r.phase == RunPhase::kDone ? done : active)++;
    }
    for (const auto& [identity, worker] : workers_) slots += worker.slots();
    const double share = budget > 0 ? spent / budget : 1;
    const double spent_now =
        config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(TotalSteps() - start_steps_) : 0;
    std::string eta = "?";
    if (config_.budget_unit == BudgetUnit::kSteps && spent_now > 0 && elapsed > 1) {
      const double seconds = (budget - spent) / (spent_now / elapsed);
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%dm%02ds", static_cast<int>(seconds) / 60, static_cast<int>(seconds) % 60);
      eta = buffer;
    }
    std::fprintf(stderr,
                 "[master] runs: %d active, %d done | %lld evaluations (%.1f/s) | %zu workers, %d slots | budget "
                 "%.1f%% | ETA %s\n",
                 active, done, static_cast<long long>(applied_), rate, workers_.size(), slots, 100 * share,
                 eta.c_str());
    last_progress_ = now;
  }

  const CampaignConfig& config_;
  std::string fingerprint_;
  Store& store_;
  std::vector<RunState> runs_;
  MasterOptions options_;
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::unique_ptr<ZapHandler> zap_;            // with CURVE keys only; destroyed before socket_
  std::unique_ptr<HandshakeMonitor> monitor_;  // with CURVE keys only
  RepeatLimiter handshake_log_{kHandshakeReportInterval};
  std::deque<int> ready_;                            // runs waiting for a worker
  std::unordered_map<std::uint64_t, Lease> leases_;  // evaluation id -> lease
  std::map<std::string, Worker> workers_;            // routing id -> worker
  int done_ = 0;                                     // runs in phase kDone
  std::int64_t applied_ = 0, ignored_ = 0;
  std::int64_t start_steps_ = 0;
  Status fatal_;
  Clock::time_point start_, last_commit_, last_progress_;
};

}  // namespace

Result<MasterSummary> RunMaster(const CampaignConfig& config, std::string_view fingerprint, Store& store,
                                std::vector<RunState> runs, const MasterOptions& options, const std::atomic<bool>& stop,
                                const std::function<void(const std::string&)>& on_bound) {
  Scheduler scheduler(config, fingerprint, store, std::move(runs), options);
  return scheduler.Run(stop, on_bound);
}

}  // namespace chainlab
