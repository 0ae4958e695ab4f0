#include "master/scheduler.h"

#include <zmq.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <unordered_map>

#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/result_rules.h"
#include "master/progress.h"
#include "master/run_queue.h"
#include "master/worker_pool.h"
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

// A master_progress row (for `chainlab dashboard`), the workers' counts and last-seen times: this
// often. The allow-list file is looked at this often too.
constexpr double kRecordSeconds = 5.0;
constexpr double kAllowListPollSeconds = 2.0;
// How long a lost lease's former holder may still answer it without being taken for a liar.
constexpr double kFormerHolderSeconds = 600.0;

std::string Hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

// An evaluation handed to a worker: its first answer, or one more for verification (`replica`).
struct Lease {
  int run_id;
  std::string worker;  // identity
  Clock::time_point deadline;
  bool replica = false;
  bool alone = false;  // a replica asked of the worker that answered already (no other connected)
};

// A dispatched evaluation that an earlier result voided: its late result is wasted work of its run.
struct Voided {
  int run_id;
  Clock::time_point forget_at;
};

// Workers that held a lease of an evaluation before (it expired, they left): their late answer is
// not a lie.
struct Former {
  std::vector<std::string> workers;  // worker ids
  Clock::time_point forget_at;
};

class Scheduler {
 public:
  Scheduler(const CampaignConfig& config, std::string_view fingerprint, Store& store, std::vector<RunState> runs,
            const MasterOptions& options)
      : config_(config),
        fingerprint_(fingerprint),
        store_(store),
        options_(options),
        verify_(options.verify.value_or(config.scheduler.verify)),
        speculation_(options.speculation.value_or(config.scheduler.speculation)),
        queue_(config, verify_, std::move(runs)),
        socket_(context_, zmq::socket_type::router) {}

  Result<MasterSummary> Run(const std::atomic<bool>& stop, const std::function<void(const std::string&)>& on_bound) {
    socket_.set(zmq::sockopt::linger, 1000);
    socket_.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(4 * kMaxMessageBytes));
    socket_.set(zmq::sockopt::router_handover, 1);
    if (Status s = LoadCutOffWorkers(); !s.ok()) return s;
    if (Status s = SetUpCurve(); !s.ok()) return s;
    try {
      socket_.bind(options_.bind);
    } catch (const zmq::error_t& error) {
      return Status::IoError("cannot bind " + options_.bind + ": " + error.what());
    }
    const std::string endpoint = socket_.get(zmq::sockopt::last_endpoint);
    spdlog::info("campaign '{}': {} runs, listening on {} ({}), speculation {}, verify {}", config_.name, queue_.size(),
                 endpoint,
                 zap_ ? "CURVE, " + std::to_string(options_.curve->allowed.size()) + " allowed worker key(s)"
                      : std::string("plaintext, no authentication"),
                 speculation_ == kSpeculationAuto ? std::string("auto") : std::to_string(speculation_),
                 VerifyPolicyName(verify_));
    if (on_bound) on_bound(endpoint);

    for (int run_id : queue_.FinishSpentRuns()) store_.RecordRunState(queue_.run(run_id).state());
    start_ = last_commit_ = last_progress_ = last_record_ = last_allow_poll_ = Clock::now();
    start_steps_ = TotalSteps();

    while (!stop.load() && !AllDone() && fatal_.ok()) {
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
      if (Seconds(now - last_allow_poll_) >= kAllowListPollSeconds) WatchAllowList(now);
      if (Seconds(now - last_record_) >= kRecordSeconds) RecordProgress(now);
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
    if (Status s = store_.Commit(); !s.ok()) return s;
    // Tell every worker we are going away, so that it reconnects later rather than waiting.
    for (auto& [identity, worker] : pool_.connected()) {
      wire::Envelope bye;
      bye.mutable_shutdown()->set_reason(summary.complete ? "campaign complete" : "master stopping");
      SendTo(identity, bye);
    }
    if (options_.progress) PrintProgress(Clock::now());
    if (!fatal_.ok()) return fatal_;
    spdlog::info("{}: {} evaluations in {:.1f} s; database committed",
                 summary.complete ? "campaign complete" : "stopped", applied_, summary.wall_seconds);
    return summary;
  }

 private:
  // ---------------------------------------------------------------------------------------------
  // Set-up

  // Workers cut off in an earlier session stay cut off (by worker id and by CURVE key).
  Status LoadCutOffWorkers() {
    auto workers = store_.Workers();
    if (!workers.ok()) return workers.status();
    for (const CutOffWorker& w : workers.value().cut_off) pool_.MarkCutOff(w.worker_id, w.public_key);
    if (!workers.value().cut_off.empty()) {
      spdlog::info("{} worker(s) cut off in earlier sessions stay cut off", workers.value().cut_off.size());
    }
    return Status::Ok();
  }

  // With keys: the ZAP handler bound (before the ROUTER binds: libzmq lets every CURVE client in
  // while no handler is bound), the ROUTER a CURVE server in the ZAP domain, its handshake
  // failures monitored.
  Status SetUpCurve() {
    if (!options_.curve) return Status::Ok();
    zap_ = std::make_unique<ZapHandler>(context_, options_.curve->allowed);
    for (const std::string& key : pool_.cut_off_keys()) zap_->Deny(key);
    if (!options_.curve->allow_path.empty()) allow_signature_ = AllowListSignature(options_.curve->allow_path);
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

  // The allow-list, re-read when it changes on disk: added keys get in, and connected workers whose
  // key left it are cut off (a listed key banned without restarting the master).
  void WatchAllowList(Clock::time_point now) {
    last_allow_poll_ = now;
    if (!zap_ || options_.curve->allow_path.empty()) return;
    const std::string signature = AllowListSignature(options_.curve->allow_path);
    if (signature == allow_signature_) return;
    allow_signature_ = signature;
    auto allowed = ReadAllowList(options_.curve->allow_path);
    if (!allowed.ok()) {
      spdlog::error("--allow {} changed but cannot be read ({}): keeping the list as it was",
                    options_.curve->allow_path, allowed.status().message());
      return;
    }
    zap_->SetAllowed(allowed.value());
    spdlog::info("--allow {} changed: {} worker key(s) allowed now", options_.curve->allow_path,
                 allowed.value().size());
    std::vector<std::string> removed;
    for (const auto& [identity, worker] : pool_.connected()) {
      if (!worker.record.public_key.empty() && !zap_->Allowed(worker.record.public_key)) removed.push_back(identity);
    }
    for (const std::string& identity : removed) CutOff(identity, "its CURVE key was removed from the allow-list");
  }

  // ---------------------------------------------------------------------------------------------
  // Messages

  bool AllDone() const { return queue_.done() == queue_.size(); }
  std::int64_t TotalSteps() const {
    std::int64_t n = 0;
    for (const RunPipeline& r : queue_.runs()) n += r.state().steps_spent;
    return n;
  }

  void SendTo(const std::string& identity, wire::Envelope& envelope) {
    const std::string bytes = EncodeEnvelope(envelope);
    socket_.send(zmq::buffer(identity), zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    socket_.send(zmq::buffer(bytes), zmq::send_flags::dontwait);
    if (Worker* w = pool_.Find(identity)) w->last_sent = Clock::now();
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
      if (pool_.IsCutOffIdentity(identity)) {  // ignored from then on, whatever it sends
        while (body.more()) (void)socket_.recv(body, zmq::recv_flags::dontwait);
        continue;
      }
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
      // The CURVE key the ZAP handler let in (its user id), or "" in plaintext.
      const char* key = zap_ ? zmq_msg_gets(body.handle(), "User-Id") : nullptr;
      Handle(identity, decoded.value(), key != nullptr ? key : "");
    }
  }

  void Handle(const std::string& identity, const wire::Envelope& envelope, const std::string& key) {
    if (envelope.body_case() == wire::Envelope::kHello) return HandleHello(identity, envelope.hello(), key);
    Worker* worker = pool_.Find(identity);
    if (worker == nullptr) {
      if (envelope.body_case() != wire::Envelope::kDrain) {
        Reject(identity, wire::REJECT_UNKNOWN_WORKER, "unknown worker: send hello first", false);
      }
      return;
    }
    worker->last_seen = Clock::now();
    switch (envelope.body_case()) {
      case wire::Envelope::kResults:
        for (const wire::EvaluationResult& result : envelope.results().results()) {
          HandleResult(identity, result);
          if (pool_.Find(identity) == nullptr) break;  // cut off by this result
        }
        break;
      case wire::Envelope::kHeartbeat: break;
      case wire::Envelope::kDrain:
        spdlog::info("worker {} is leaving: {}", worker->record.worker_id, envelope.drain().reason());
        DropWorker(identity, "left");
        break;
      default:
        spdlog::warn("worker {}: unexpected {}", worker->record.worker_id, BodyName(envelope));
        Reject(identity, wire::REJECT_UNEXPECTED_MESSAGE, "unexpected " + BodyName(envelope), false);
    }
  }

  void HandleHello(const std::string& identity, const wire::Hello& hello, const std::string& key) {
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
    if (pool_.IsCutOffWorker(hello.worker_id()) || pool_.IsCutOffKey(key)) {
      if (const int count = cut_off_log_.Occurred(hello.worker_id())) {
        spdlog::warn("refused worker {} ({}): it was cut off{}", hello.worker_id(), hello.host(),
                     count > 1 ? " (" + std::to_string(count) + " attempts since the last report)" : "");
      }
      Reject(identity, wire::REJECT_CUT_OFF, "this worker was cut off by the master (chainlab status says why)", true);
      return;
    }
    // A repeated hello on the same connection (the same routing id) is the same worker session: its
    // leases stay; the record is refreshed and the worker welcomed again.
    WorkerRecord record{hello.worker_id(),
                        hello.host(),
                        static_cast<int>(hello.pid()),
                        static_cast<int>(hello.capacity()),
                        hello.null_evaluator(),
                        hello.group(),
                        key};
    const bool joined = pool_.Join(identity, record, Clock::now());
    store_.RecordWorker(record);
    if (joined) {
      spdlog::info("worker {} joined ({} slot{}), {} connected", hello.worker_id(), hello.capacity(),
                   hello.capacity() == 1 ? "" : "s", pool_.size());
    }
    wire::Envelope welcome;
    welcome.mutable_welcome()->set_campaign(config_.name);
    welcome.mutable_welcome()->set_heartbeat_ms(static_cast<std::uint32_t>(options_.heartbeat_ms));
    SendTo(identity, welcome);
  }

  // ---------------------------------------------------------------------------------------------
  // Leases

  using LeaseMap = std::unordered_multimap<std::uint64_t, Lease>;

  LeaseMap::iterator FindLease(std::uint64_t id, const std::string& identity) {
    auto [begin, end] = leases_.equal_range(id);
    for (auto it = begin; it != end; ++it) {
      if (it->second.worker == identity) return it;
    }
    return leases_.end();
  }

  // Ends a lease that will not be answered: the evaluation is dispatched again (its first answer
  // through the run queue, a replica through the wanted list), and the holder may still answer late.
  void Unlease(LeaseMap::iterator lease) {
    const std::uint64_t id = lease->first;
    Worker* w = pool_.Find(lease->second.worker);
    if (w != nullptr) {
      --w->in_flight;
      Former& former = former_[id];
      former.workers.push_back(w->record.worker_id);
      former.forget_at = Clock::now() + FromSeconds(kFormerHolderSeconds);
    }
    if (lease->second.replica) wanted_.push_front({lease->second.run_id, id});
    else queue_.Release(lease->second.run_id, id);
    leases_.erase(lease);
  }

  // Returns the worker's leases to the queue and forgets it.
  void DropWorker(const std::string& identity, const std::string& why) {
    Worker* worker = pool_.Find(identity);
    if (worker == nullptr) return;
    int requeued = 0;
    for (auto lease = leases_.begin(); lease != leases_.end();) {
      if (lease->second.worker == identity) {
        auto gone = lease++;
        Unlease(gone);
        ++requeued;
      } else {
        ++lease;
      }
    }
    FlushCounts(*worker);
    spdlog::info("worker {} {}: {} evaluation(s) back in the queue", worker->record.worker_id, why, requeued);
    pool_.Remove(identity);
  }

  // Stops a worker for good (docs/verification.md): told so, its leases requeued, its answers not
  // yet applied forgotten, its id and key refused from then on, the reason recorded. Logged once.
  void CutOff(const std::string& identity, const std::string& reason) {
    Worker* worker = pool_.Find(identity);
    if (worker == nullptr) return;
    const std::string worker_id = worker->record.worker_id;
    spdlog::warn("cut off worker {} (host {}{}): {}", worker_id, worker->record.host,
                 worker->record.public_key.empty() ? "" : ", CURVE key " + worker->record.public_key, reason);
    Reject(identity, wire::REJECT_CUT_OFF, "cut off: " + reason, true);
    store_.RecordCutOff(worker_id, reason);
    pool_.MarkCutOff(*worker);
    if (zap_ && !worker->record.public_key.empty()) zap_->Deny(worker->record.public_key);
    for (const auto& wanting : queue_.ForgetAnswersOf(worker_id)) wanted_.push_back(wanting);
    DropWorker(identity, "cut off");
    ++cut_off_;
  }

  // ---------------------------------------------------------------------------------------------
  // Results

  // A result that broke a rule: refused, its evaluation dispatched again, and counted against the
  // worker (perhaps cutting it off).
  void Refuse(const std::string& identity, LeaseMap::iterator lease, const ResultViolation& violation,
              std::uint64_t id) {
    Worker* worker = pool_.Find(identity);
    spdlog::debug("worker {} sent an invalid result for evaluation {:#x}: {}: {}", worker->record.worker_id, id,
                  ResultRuleName(violation.rule), violation.detail);
    if (const int count = invalid_log_.Occurred(worker->record.worker_id)) {
      spdlog::warn("worker {} sent an invalid result for evaluation {:#x}: {}{}", worker->record.worker_id, id,
                   violation.detail, count > 1 ? " (" + std::to_string(count) + " since the last report)" : "");
    }
    Reject(identity, wire::REJECT_INVALID_RESULT,
           "invalid result: " + std::string(ResultRuleName(violation.rule)) + ": " + violation.detail, false);
    if (lease != leases_.end()) Unlease(lease);
    ++worker->counts.rejected[static_cast<std::size_t>(violation.rule)];
    if (auto reason = worker->conduct.Invalid(violation, Seconds(Clock::now() - start_))) CutOff(identity, *reason);
  }

  void HandleResult(const std::string& identity, const wire::EvaluationResult& wire_result) {
    Worker* worker = pool_.Find(identity);
    const std::uint64_t id = wire_result.evaluation_id();
    auto lease = FindLease(id, identity);
    if (lease == leases_.end()) return HandleUnleased(identity, wire_result);
    const int run_id = lease->second.run_id;
    const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
    if (slot == nullptr) {  // cannot happen: a voided slot's leases end when it is voided
      spdlog::error("evaluation {:#x} of run {} is leased but not in its run's window; dropped", id, run_id);
      --worker->in_flight;
      leases_.erase(lease);
      return;
    }
    if (!wire_result.error().empty()) {
      return Refuse(identity, lease, {ResultRule::kRefused, "refused the item: " + wire_result.error()}, id);
    }
    const EvaluationResult result = FromWire(wire_result);
    if (auto violation = CheckResult(result, slot->pending.steps)) return Refuse(identity, lease, *violation, id);
    worker->conduct.Valid();
    ++worker->counts.accepted;
    --worker->in_flight;
    const bool alone = lease->second.alone;
    leases_.erase(lease);
    const RunPipeline::Outcome outcome =
        queue_.Offer(run_id, id, Answer{worker->record.worker_id, result, alone},
                     [&](const RunPipeline::Applied& a, const RunState& after) {
                       store_.RecordTransition(config_, after, a.pending, a.result, a.transition, a.worker);
                       ++applied_;
                       if (a.speculative) ++speculative_applied_;
                     });
    if (outcome.stale) return;
    for (const RunPipeline::Slot& voided : outcome.discarded) {
      ++speculative_wasted_;
      CancelAll(run_id, voided.id);
    }
    if (!outcome.discarded.empty()) store_.RecordRunState(queue_.run(run_id).state());
    for (std::uint64_t wanting : outcome.wants_answer) wanted_.push_back({run_id, wanting});
    for (const RunPipeline::Verified& v : outcome.verified) Verified(run_id, v);
    if (outcome.irreproducible) Irreproducible(run_id, *outcome.irreproducible);
    SendCancels();
  }

  // A result for an evaluation not leased to this worker: voided work (counted as waste), a late
  // answer of a former holder (ignored), or one it was never given (refused: not_leased).
  void HandleUnleased(const std::string& identity, const wire::EvaluationResult& wire_result) {
    Worker* worker = pool_.Find(identity);
    const std::uint64_t id = wire_result.evaluation_id();
    ++ignored_;
    if (auto voided = voided_.find(id); voided != voided_.end()) {
      if (wire_result.error().empty()) {
        RunPipeline& run = queue_.run(voided->second.run_id);
        run.RecordWaste(FromWire(wire_result));
        store_.RecordRunState(run.state());
      }
      return;
    }
    if (auto former = former_.find(id); former != former_.end()) {
      const auto& ids = former->second.workers;
      if (std::find(ids.begin(), ids.end(), worker->record.worker_id) != ids.end()) return;  // a late answer
    }
    char what[96];
    std::snprintf(what, sizeof what, "a result for evaluation %#llx, which it was not given",
                  static_cast<unsigned long long>(id));
    Refuse(identity, leases_.end(), {ResultRule::kNotLeased, what}, id);
  }

  // A verification decided: the agreeing workers are confirmed; each disagreeing one is recorded
  // and cut off.
  void Verified(int run_id, const RunPipeline::Verified& v) {
    std::string agreed_by;
    for (const std::string& w : v.verdict.agreeing) agreed_by += (agreed_by.empty() ? "" : ",") + w;
    for (const std::string& w : v.verdict.agreeing) CountFor(w).verified += 1;
    const EvaluationResult& agreed = v.answers[*v.verdict.agreed].result;
    for (const std::string& loser : v.verdict.disagreeing) {
      for (const Answer& a : v.answers) {
        if (a.worker != loser || SameAnswer(a.result, agreed)) continue;
        store_.RecordDisagreement({run_id, v.ordinal, loser, a.result, agreed, agreed_by});
        spdlog::warn(
            "run {}, evaluation {}: worker {} answered fitness {:.17g} (success {}, step {}, {} steps); {} "
            "agreed on {:.17g} (success {}, step {}, {} steps)",
            run_id, v.ordinal, loser, a.result.fitness, a.result.success, a.result.first_success_step,
            a.result.steps_simulated, agreed_by, agreed.fitness, agreed.success, agreed.first_success_step,
            agreed.steps_simulated);
        break;
      }
      CountFor(loser).disagreements += 1;
      ++disagreements_;
      if (const std::string identity = IdentityOf(loser); !identity.empty()) {
        CutOff(identity, "its answer to run " + std::to_string(run_id) + ", evaluation " + std::to_string(v.ordinal) +
                             " differed from the one " + agreed_by + " agreed on");
      } else {  // gone already: recorded, and refused if it comes back
        store_.RecordCutOff(loser, "disagreed with " + agreed_by + " (run " + std::to_string(run_id) + ")");
        pool_.MarkCutOff(loser, "");
      }
    }
  }

  void Irreproducible(int run_id, std::uint64_t id) {
    const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
    std::string answers;
    for (const Answer& a : slot->answers) {
      char line[160];
      std::snprintf(line, sizeof line, "%s%s: fitness %.17g, %d steps", answers.empty() ? "" : "; ", a.worker.c_str(),
                    a.result.fitness, a.result.steps_simulated);
      answers += line;
      store_.RecordDisagreement({run_id, slot->pending.ordinal, a.worker, a.result, std::nullopt, ""});
    }
    fatal_ = Status::Internal("run " + std::to_string(run_id) + ", evaluation " +
                              std::to_string(slot->pending.ordinal) + ": " + std::to_string(slot->answers.size()) +
                              " answers from different workers and no two agree (" + answers +
                              "): the evaluation does not reproduce on these machines (another ODE build or libm?)");
    spdlog::error("{}", fatal_.message());
  }

  // The counts of a worker by id: the connected one's, or a record of their own (it left).
  WorkerCounts& CountFor(const std::string& worker_id) {
    for (auto& [identity, w] : pool_.connected()) {
      if (w.record.worker_id == worker_id) return w.counts;
    }
    return departed_counts_[worker_id];
  }
  std::string IdentityOf(const std::string& worker_id) {
    for (const auto& [identity, w] : pool_.connected()) {
      if (w.record.worker_id == worker_id) return identity;
    }
    return "";
  }

  // Evaluation `id` (voided) is no longer needed: every lease of it ends now and its holders are
  // asked to drop it (SendCancels); a result that comes anyway is counted as waste.
  void CancelAll(int run_id, std::uint64_t id) {
    auto [begin, end] = leases_.equal_range(id);
    for (auto it = begin; it != end; ++it) {
      cancels_[it->second.worker].push_back(id);
      if (Worker* w = pool_.Find(it->second.worker)) --w->in_flight;
    }
    if (begin != end) voided_[id] = Voided{run_id, Clock::now() + FromSeconds(options_.lease_base_seconds)};
    leases_.erase(id);
  }

  void SendCancels() {
    for (auto& [identity, ids] : cancels_) {
      if (ids.empty() || pool_.Find(identity) == nullptr) continue;
      wire::Envelope cancel;
      for (std::uint64_t id : ids) cancel.mutable_cancel()->add_evaluation_ids(id);
      SendTo(identity, cancel);
    }
    cancels_.clear();
  }

  // ---------------------------------------------------------------------------------------------
  // Dispatch

  // How many evaluations each run may have in flight now: the setting, or with "auto" the slots
  // (with their prefetch) shared among the runs not done.
  int SpeculationLimit(int room) const {
    if (speculation_ != kSpeculationAuto) return speculation_;
    const int active = std::max(1, queue_.active());
    return std::clamp((room + active - 1) / active, 1, kMaxSpeculation);
  }

  void AddItem(wire::EvaluationRequest* request, int run_id, const RunPipeline::Slot& slot) {
    wire::EvaluationItem* item = request->add_items();
    const PendingEvaluation& p = slot.pending;
    ToWire(queue_.run(run_id).state().morphology, p.genome, p.target_distance, p.steps, p.seed, wire_rules_, slot.id,
           static_cast<std::uint64_t>(run_id), item);
    item->set_speculative(slot.speculative);
  }

  Clock::time_point LeaseDeadline(const RunPipeline::Slot& slot) const {
    return Clock::now() +
           FromSeconds(options_.lease_base_seconds + options_.lease_per_step_seconds * slot.pending.steps);
  }

  // The answers verification asks for, each from a worker other than those that answered (the most
  // different one with room); one that no connected worker can give waits for one that can.
  void DispatchReplicas(int prefetch, std::map<std::string, wire::Envelope>& requests) {
    std::deque<std::pair<int, std::uint64_t>> waiting;
    while (!wanted_.empty()) {
      const auto [run_id, id] = wanted_.front();
      wanted_.pop_front();
      const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
      if (slot == nullptr || slot->result || !slot->wants_answer) continue;  // voided or decided since
      std::vector<std::string> answered;
      for (const Answer& a : slot->answers) answered.push_back(a.worker);
      bool outstanding = false;
      auto [begin, end] = leases_.equal_range(id);
      for (auto it = begin; it != end; ++it) {
        outstanding = outstanding || it->second.replica;
        if (Worker* w = pool_.Find(it->second.worker)) answered.push_back(w->record.worker_id);
      }
      if (outstanding) continue;  // one more answer is on its way already
      bool alone = false;
      Worker* verifier = pool_.ChooseVerifier(answered, prefetch, &alone);
      if (verifier == nullptr) {
        waiting.push_back({run_id, id});
        continue;
      }
      if (alone && alone_warned_++ == 0) {
        spdlog::warn(
            "verification with one evaluator connected: results are confirmed by the same evaluator "
            "(this catches a flaky machine, not a broken build; connect more workers for more)");
      }
      wire::EvaluationRequest* request = requests[verifier->identity].mutable_request();
      AddItem(request, run_id, *slot);
      // A confirmation holds its run up: the worker evaluates it before the items it holds ahead.
      request->mutable_items(request->items_size() - 1)->set_speculative(false);
      leases_.emplace(id, Lease{run_id, verifier->identity, LeaseDeadline(*slot), /*replica=*/true, alone});
      ++verifier->in_flight;
    }
    wanted_ = std::move(waiting);
  }

  void Dispatch() {
    if (!fatal_.ok() || pool_.size() == 0) return;
    // Prefetch only while there are runs enough for every slot to hold that many: near the end of a
    // campaign, items queued at one worker would wait there while another worker idles.
    const int slots = pool_.TotalSlots();
    const int prefetch = std::clamp(queue_.active() / std::max(1, slots) - 1, 0, options_.prefetch);
    const int limit = SpeculationLimit(slots * (1 + prefetch));
    limit_ = limit;
    std::map<std::string, wire::Envelope> requests;
    if (!wanted_.empty()) DispatchReplicas(prefetch, requests);
    bool exhausted = false;
    for (auto& [identity, worker] : pool_.connected()) {
      wire::EvaluationRequest* request = requests[identity].mutable_request();
      const int room = std::min(worker.slots() * (1 + prefetch) - worker.in_flight, options_.max_batch);
      for (int added = 0; added < room && !exhausted; ++added) {
        std::optional<RunQueue::Item> item = queue_.Next(limit);
        if (!item) {
          exhausted = true;  // nothing left to dispatch for anyone
          break;
        }
        AddItem(request, item->run_id, *item->slot);
        leases_.emplace(item->slot->id, Lease{item->run_id, identity, LeaseDeadline(*item->slot)});
        ++worker.in_flight;
      }
    }
    for (auto& [identity, envelope] : requests) {
      if (envelope.request().items_size() > 0) SendTo(identity, envelope);
    }
  }

  // ---------------------------------------------------------------------------------------------
  // Time

  void SendHeartbeats(Clock::time_point now) {
    for (auto& [identity, worker] : pool_.connected()) {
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
    for (const auto& [identity, worker] : pool_.connected()) {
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
    std::erase_if(voided_, [&](const auto& entry) { return now >= entry.second.forget_at; });
    std::erase_if(former_, [&](const auto& entry) { return now >= entry.second.forget_at; });
  }

  void FlushCounts(Worker& worker) {
    store_.RecordWorkerCounts(worker.record.worker_id, worker.counts);
    worker.counts = WorkerCounts{};
  }

  // A master_progress row, and every worker's counts and last-seen time.
  void RecordProgress(Clock::time_point now) {
    ProgressRecord p;
    for (const RunPipeline& r : queue_.runs()) {
      p.evaluations += r.state().evaluations;
      p.steps_spent += r.state().steps_spent;
      p.cpu_seconds_spent += r.state().cpu_seconds_spent;
    }
    p.runs_done = queue_.done();
    p.workers = pool_.size();
    p.slots = pool_.TotalSlots();
    store_.RecordProgress(p);
    for (auto& [identity, worker] : pool_.connected()) FlushCounts(worker);
    for (auto& [worker_id, counts] : departed_counts_) store_.RecordWorkerCounts(worker_id, counts);
    departed_counts_.clear();
    last_record_ = now;
  }

  Status Commit() {
    last_commit_ = Clock::now();
    if (Status s = store_.Commit(); !s.ok()) {
      spdlog::error("commit failed: {}", s.message());
      return s;
    }
    return Status::Ok();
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
    p.workers = pool_.size();
    p.slots = pool_.TotalSlots();
    p.budget_share = budget > 0 ? spent / budget : 1;
    const double spent_now =
        config_.budget_unit == BudgetUnit::kSteps ? static_cast<double>(TotalSteps() - start_steps_) : 0;
    if (config_.budget_unit == BudgetUnit::kSteps && spent_now > 0 && p.elapsed_seconds > 1) {
      p.eta_seconds = (budget - spent) / (spent_now / p.elapsed_seconds);
    }
    p.speculation_limit = limit_;
    p.speculative_applied = speculative_applied_;
    p.speculative_wasted = speculative_wasted_;
    p.cut_off = cut_off_;
    p.disagreements = disagreements_;
    std::fprintf(stderr, "%s\n", FormatProgressLine(p).c_str());
    last_progress_ = now;
  }

  const CampaignConfig& config_;
  std::string fingerprint_;
  Store& store_;
  MasterOptions options_;
  const VerifyPolicy verify_;
  const int speculation_;  // the setting: 1, K, or kSpeculationAuto
  RunQueue queue_;
  const wire::EvaluationRules wire_rules_ = RulesToWire(config_.rules);  // every item's rules
  int limit_ = 1;                                                        // the speculation limit of the last dispatch
  zmq::context_t context_{1};
  zmq::socket_t socket_;
  std::unique_ptr<ZapHandler> zap_;            // with CURVE keys only; destroyed before socket_
  std::unique_ptr<HandshakeMonitor> monitor_;  // with CURVE keys only
  std::string allow_signature_;                // of --allow as last read
  RepeatLimiter handshake_log_{kHandshakeReportInterval};
  RepeatLimiter invalid_log_{kHandshakeReportInterval};
  RepeatLimiter cut_off_log_{kHandshakeReportInterval};
  WorkerPool pool_;
  LeaseMap leases_;                                            // evaluation id -> its leases
  std::deque<std::pair<int, std::uint64_t>> wanted_;           // (run, evaluation) wanting one more answer
  std::unordered_map<std::uint64_t, Voided> voided_;           // cancelled evaluation id -> its run
  std::unordered_map<std::uint64_t, Former> former_;           // evaluation id -> workers that held it
  std::map<std::string, std::vector<std::uint64_t>> cancels_;  // worker identity -> ids to cancel
  std::map<std::string, WorkerCounts> departed_counts_;        // worker id -> counts, for workers gone
  std::int64_t applied_ = 0, ignored_ = 0, speculative_applied_ = 0, speculative_wasted_ = 0;
  std::int64_t cut_off_ = 0, disagreements_ = 0;
  int alone_warned_ = 0;
  std::int64_t start_steps_ = 0;
  Status fatal_;
  Clock::time_point start_, last_commit_, last_progress_, last_record_, last_allow_poll_;
};

}  // namespace

Result<MasterSummary> RunMaster(const CampaignConfig& config, std::string_view fingerprint, Store& store,
                                std::vector<RunState> runs, const MasterOptions& options, const std::atomic<bool>& stop,
                                const std::function<void(const std::string&)>& on_bound) {
  Scheduler scheduler(config, fingerprint, store, std::move(runs), options);
  return scheduler.Run(stop, on_bound);
}

}  // namespace chainlab
