#include "master/scheduler.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "master/progress.h"
#include "master/run_queue.h"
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
Clock::duration FromSeconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// A master_progress row (for `chainlab dashboard`) and the workers' last-seen times: this often.
constexpr double kProgressRecordSeconds = 5.0;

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
  std::string worker;  // identity
  Clock::time_point deadline;
};

// A dispatched evaluation that an earlier result voided: its late result is wasted work of its run.
struct Voided {
  int run_id;
  Clock::time_point forget_at;
};

class Scheduler {
 public:
  Scheduler(const CampaignConfig& config, std::string_view fingerprint, Store& store, std::vector<RunState> runs,
            const MasterOptions& options)
      : config_(config),
        fingerprint_(fingerprint),
        store_(store),
        queue_(config, std::move(runs)),
        options_(options),
        speculation_(options.speculation.value_or(config.scheduler.speculation)),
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
    spdlog::info("campaign '{}': {} runs, listening on {} ({}), speculation {}", config_.name, queue_.size(), endpoint,
                 zap_ ? "CURVE, " + std::to_string(options_.curve->allowed.size()) + " allowed worker key(s)"
                      : std::string("plaintext, no authentication"),
                 speculation_ == kSpeculationAuto ? std::string("auto") : std::to_string(speculation_));
    if (on_bound) on_bound(endpoint);

    for (int run_id : queue_.FinishSpentRuns()) store_.RecordRunState(queue_.run(run_id).state());
    start_ = last_commit_ = last_progress_ = last_record_ = Clock::now();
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
      if (Seconds(now - last_record_) >= kProgressRecordSeconds) RecordProgress(now);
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
    summary.speculative_applied = speculative_applied_;
    summary.speculative_wasted = speculative_wasted_;
    summary.wall_seconds = Seconds(Clock::now() - start_);
    RecordProgress(Clock::now());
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

  bool AllDone() const { return queue_.done() == queue_.size(); }
  std::int64_t TotalSteps() const {
    std::int64_t n = 0;
    for (const RunPipeline& r : queue_.runs()) n += r.state().steps_spent;
    return n;
  }
  int TotalSlots() const {
    int slots = 0;
    for (const auto& [identity, worker] : workers_) slots += worker.slots();
    return slots;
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

  // Takes the lease of evaluation `id` away: its slot goes back to the run's queue.
  void Unlease(std::unordered_map<std::uint64_t, Lease>::iterator lease) {
    if (auto w = workers_.find(lease->second.worker); w != workers_.end()) --w->second.in_flight;
    queue_.Release(lease->second.run_id, lease->first);
    leases_.erase(lease);
  }

  // Returns the worker's leases to the queue and forgets it.
  void DropWorker(const std::string& identity, const std::string& why) {
    auto it = workers_.find(identity);
    if (it == workers_.end()) return;
    int requeued = 0;
    for (auto lease = leases_.begin(); lease != leases_.end();) {
      if (lease->second.worker == identity) {
        queue_.Release(lease->second.run_id, lease->first);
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

  static std::optional<std::string> InvalidResult(const wire::EvaluationResult& r, int steps) {
    if (!std::isfinite(r.fitness()) || r.fitness() < kFitnessMin || r.fitness() > kFitnessMax) {
      return "fitness " + std::to_string(r.fitness()) + " outside [0, 2]";
    }
    if (r.steps_simulated() < 1 || static_cast<int>(r.steps_simulated()) > steps) {
      return "steps_simulated " + std::to_string(r.steps_simulated()) + " outside [1, " + std::to_string(steps) + "]";
    }
    if (!std::isfinite(r.cpu_seconds()) || r.cpu_seconds() < 0) return "cpu_seconds is not a finite number >= 0";
    if (r.success() && r.fitness() < 1) return "success with fitness below 1";
    return std::nullopt;
  }

  void HandleResult(Worker& worker, const wire::EvaluationResult& result) {
    auto it = leases_.find(result.evaluation_id());
    if (it == leases_.end()) {
      ++ignored_;
      if (auto voided = voided_.find(result.evaluation_id()); voided != voided_.end()) {
        // Work an earlier result voided after it was dispatched: counted, never applied.
        if (result.error().empty()) {
          RunPipeline& run = queue_.run(voided->second.run_id);
          run.RecordWaste(FromWire(result));
          store_.RecordRunState(run.state());
        }
        voided_.erase(voided);
        return;
      }
      spdlog::info("ignored a result for an unknown or finished evaluation {:#x} from {} (a late duplicate?)",
                   result.evaluation_id(), worker.record.worker_id);
      return;
    }
    if (it->second.worker != worker.identity) {
      // A result from a worker this evaluation was taken away from: still the same deterministic
      // answer, but the lease holder will answer too; keep the lease holder's.
      ++ignored_;
      return;
    }
    const int run_id = it->second.run_id;
    const RunPipeline::Slot* slot = queue_.run(run_id).Find(result.evaluation_id());
    if (slot == nullptr) {  // cannot happen: a voided slot's lease ends when it is voided
      spdlog::error("evaluation {:#x} of run {} is leased but not in its run's window; dropped", result.evaluation_id(),
                    run_id);
      --worker.in_flight;
      leases_.erase(it);
      return;
    }
    if (!result.error().empty()) {
      spdlog::error("worker {} refused evaluation {:#x} of run {}: {}", worker.record.worker_id, result.evaluation_id(),
                    run_id, result.error());
      fatal_ = Status::Internal("worker " + worker.record.worker_id + " refused an evaluation: " + result.error());
      return;
    }
    if (auto problem = InvalidResult(result, slot->pending.steps)) {
      spdlog::warn("worker {} sent an invalid result for evaluation {:#x}: {}; requeued", worker.record.worker_id,
                   result.evaluation_id(), *problem);
      Reject(worker.identity, wire::REJECT_INVALID_RESULT, "invalid result: " + *problem, false);
      Unlease(it);
      return;
    }
    --worker.in_flight;
    leases_.erase(it);
    ++worker.evaluations;
    const RunPipeline::Outcome outcome =
        queue_.Offer(run_id, result.evaluation_id(), FromWire(result), worker.record.worker_id,
                     [&](const RunPipeline::Applied& a, const RunState& after) {
                       store_.RecordTransition(config_, after, a.pending, a.result, a.transition, a.source);
                       ++applied_;
                       if (a.speculative) ++speculative_applied_;
                     });
    if (outcome.stale) return;
    for (const RunPipeline::Slot& voided : outcome.discarded) {
      ++speculative_wasted_;
      if (voided.dispatched) Cancel(run_id, voided.id);
    }
    if (!outcome.discarded.empty()) store_.RecordRunState(queue_.run(run_id).state());
    SendCancels();
  }

  // Evaluation `id` (dispatched, voided) is no longer needed: its lease ends now and its worker is
  // asked to drop it (sent by SendCancels); a result that comes anyway is counted as waste.
  void Cancel(int run_id, std::uint64_t id) {
    auto lease = leases_.find(id);
    if (lease == leases_.end()) return;
    cancels_[lease->second.worker].push_back(id);
    voided_[id] = Voided{run_id, lease->second.deadline};
    if (auto w = workers_.find(lease->second.worker); w != workers_.end()) --w->second.in_flight;
    leases_.erase(lease);
  }

  void SendCancels() {
    for (auto& [identity, ids] : cancels_) {
      if (ids.empty() || !workers_.count(identity)) continue;
      wire::Envelope cancel;
      for (std::uint64_t id : ids) cancel.mutable_cancel()->add_evaluation_ids(id);
      SendTo(identity, cancel);
    }
    cancels_.clear();
  }

  // How many evaluations each run may have in flight now: the setting, or with "auto" the slots
  // (with their prefetch) shared among the runs not done.
  int SpeculationLimit(int room) const {
    if (speculation_ != kSpeculationAuto) return speculation_;
    const int active = std::max(1, queue_.active());
    return std::clamp((room + active - 1) / active, 1, kMaxSpeculation);
  }

  void Dispatch() {
    if (!fatal_.ok() || workers_.empty()) return;
    // Prefetch only while there are runs enough for every slot to hold that many: near the end of a
    // campaign, items queued at one worker would wait there while another worker idles.
    const int slots = TotalSlots();
    const int prefetch = std::clamp(queue_.active() / std::max(1, slots) - 1, 0, options_.prefetch);
    const int limit = SpeculationLimit(slots * (1 + prefetch));
    limit_ = limit;
    for (auto& [identity, worker] : workers_) {
      const int room = worker.slots() * (1 + prefetch) - worker.in_flight;
      if (room <= 0) continue;
      wire::Envelope envelope;
      wire::EvaluationRequest* request = envelope.mutable_request();
      while (request->items_size() < std::min(room, options_.max_batch)) {
        std::optional<RunQueue::Item> item = queue_.Next(limit);
        if (!item) break;
        const RunPipeline& run = queue_.run(item->run_id);
        wire::EvaluationItem* wire_item = request->add_items();
        const PendingEvaluation& p = item->slot->pending;
        ToWire(run.state().morphology, p.genome, p.target_distance, p.steps, p.seed, wire_rules_, item->slot->id,
               static_cast<std::uint64_t>(item->run_id), wire_item);
        wire_item->set_speculative(item->slot->speculative);
        const double lease_seconds =
            options_.lease_base_seconds + options_.lease_per_step_seconds * item->slot->pending.steps;
        leases_[item->slot->id] = Lease{item->run_id, identity, Clock::now() + FromSeconds(lease_seconds)};
        ++worker.in_flight;
      }
      if (request->items_size() > 0) SendTo(identity, envelope);
      if (request->items_size() < std::min(room, options_.max_batch)) break;  // nothing left to dispatch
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
        auto expired = it++;
        Unlease(expired);
      } else {
        ++it;
      }
    }
    for (auto it = voided_.begin(); it != voided_.end();) {
      if (now >= it->second.forget_at) it = voided_.erase(it);
      else ++it;
    }
  }

  // A master_progress row, and every connected worker's last-seen time.
  void RecordProgress(Clock::time_point now) {
    ProgressRecord p;
    for (const RunPipeline& r : queue_.runs()) {
      p.evaluations += r.state().evaluations;
      p.steps_spent += r.state().steps_spent;
      p.cpu_seconds_spent += r.state().cpu_seconds_spent;
    }
    p.runs_done = queue_.done();
    p.workers = static_cast<int>(workers_.size());
    p.slots = TotalSlots();
    store_.RecordProgress(p);
    for (auto& [identity, worker] : workers_) {
      store_.RecordWorkerEvaluations(worker.record.worker_id, worker.evaluations);
      worker.evaluations = 0;
    }
    last_record_ = now;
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
    ProgressSnapshot p;
    double spent = 0, budget = 0;
    for (const RunPipeline& r : queue_.runs()) {
      const RunState& s = r.state();
      spent +=
          std::min(config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(s.steps_spent) : s.cpu_seconds_spent,
                   config_.budget_per_run);
      budget += config_.budget_per_run;
    }
    p.active_runs = queue_.active();
    p.done_runs = queue_.done();
    p.applied = applied_;
    p.elapsed_seconds = Seconds(now - start_);
    p.workers = static_cast<int>(workers_.size());
    p.slots = TotalSlots();
    p.budget_share = budget > 0 ? spent / budget : 1;
    const double spent_now =
        config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(TotalSteps() - start_steps_) : 0;
    if (config_.budget_unit == BudgetUnit::kSteps && spent_now > 0 && p.elapsed_seconds > 1) {
      p.eta_seconds = (budget - spent) / (spent_now / p.elapsed_seconds);
    }
    p.speculation_limit = limit_;
    p.speculative_applied = speculative_applied_;
    p.speculative_wasted = speculative_wasted_;
    std::fprintf(stderr, "%s\n", FormatProgressLine(p).c_str());
    last_progress_ = now;
  }

  const CampaignConfig& config_;
  std::string fingerprint_;
  Store& store_;
  RunQueue queue_;
  MasterOptions options_;
  const wire::EvaluationRules wire_rules_ = RulesToWire(config_.rules);  // every item's rules
  int speculation_;                                                      // the setting: 1, K, or kSpeculationAuto

  int limit_ = 1;  // the limit of the last dispatch
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::unique_ptr<ZapHandler> zap_;            // with CURVE keys only; destroyed before socket_
  std::unique_ptr<HandshakeMonitor> monitor_;  // with CURVE keys only
  RepeatLimiter handshake_log_{kHandshakeReportInterval};
  std::unordered_map<std::uint64_t, Lease> leases_;            // evaluation id -> lease
  std::unordered_map<std::uint64_t, Voided> voided_;           // cancelled evaluation id -> its run
  std::map<std::string, std::vector<std::uint64_t>> cancels_;  // worker identity -> ids to cancel
  std::map<std::string, Worker> workers_;                      // routing id -> worker
  std::int64_t applied_ = 0, ignored_ = 0, speculative_applied_ = 0, speculative_wasted_ = 0;
  std::int64_t start_steps_ = 0;
  Status fatal_;
  Clock::time_point start_, last_commit_, last_progress_, last_record_;
};

}  // namespace

Result<MasterSummary> RunMaster(const CampaignConfig& config, std::string_view fingerprint, Store& store,
                                std::vector<RunState> runs, const MasterOptions& options, const std::atomic<bool>& stop,
                                const std::function<void(const std::string&)>& on_bound) {
  Scheduler scheduler(config, fingerprint, store, std::move(runs), options);
  return scheduler.Run(stop, on_bound);
}

}  // namespace chainlab
