#include "master/scheduler.h"

#include "master/scheduler_impl.h"

namespace chainlab {
namespace scheduling {

Result<MasterSummary> Scheduler::Run(const std::atomic<bool>& stop,
                                     const std::function<void(const std::string&)>& on_bound) {
  socket_.set(zmq::sockopt::linger, 1000);
  socket_.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(4 * kMaxMessageBytes));
  socket_.set(zmq::sockopt::router_handover, 1);
  if (Status s = SetUpMachines(); !s.ok()) return s;
  if (Status s = LoadCutOffWorkers(); !s.ok()) return s;
  if (Status s = LoadCutOffLifts(); !s.ok()) return s;
  if (Status s = SetUpCurve(); !s.ok()) return s;
  try {
    socket_.bind(options_.bind);
  } catch (const zmq::error_t& error) {
    return Status::IoError("cannot bind " + options_.bind + ": " + error.what());
  }
  const std::string endpoint = socket_.get(zmq::sockopt::last_endpoint);
  spdlog::info(
      "campaign '{}': {} runs, listening on {} ({}), speculation {}, verify {}{}", config_.name, queue_.size(), endpoint,
      zap_ ? "CURVE, " + std::to_string(options_.curve->allowed.size()) + " allowed worker key(s)"
           : std::string("plaintext, no authentication"),
      speculation_ == kSpeculationAuto ? std::string("auto") : std::to_string(speculation_), VerifyPolicyName(verify_),
      verify_ == VerifyPolicy::kNone ? std::string()
                                     : ", confirmed by " + std::string(confirm_rules_.lone_machine_confirms ? "1" : "2") +
                                           " machine(s)" +
                                           (confirm_machines_ == kConfirmMachinesAuto ? " (confirm_machines auto)" : ""));
  if (on_bound) on_bound(endpoint);

  for (int run_id : queue_.FinishSpentRuns()) store_.RecordRunState(queue_.run(run_id).state());
  start_ = last_commit_ = last_progress_ = last_record_ = last_allow_poll_ = Clock::now();
  no_workers_since_ = UnixSeconds();
  start_steps_ = TotalSteps();

  while (!stop.load() && !AllDone()) {
    // The ZAP handler first: a handshake waiting on it holds up a worker's hello.
    const std::vector<bool> readable = WaitReadable({&socket_, zap_ ? &zap_->socket() : nullptr},
                                                    std::chrono::milliseconds(std::max(10, options_.heartbeat_ms / 4)));
    if (readable[1]) zap_->ServeWaiting();
    if (readable[0]) ReceiveAll();
    LogHandshakeFailures();
    Dispatch();
    const Clock::time_point now = Clock::now();
    SendHeartbeats(now);
    PurgeWorkers(now);
    if (pool_.size() > 0) no_workers_since_ = 0;
    else if (no_workers_since_ == 0) no_workers_since_ = UnixSeconds();
    ExpireLeases(now);
    if (Seconds(now - last_allow_poll_) >= kAllowListPollSeconds) {
      WatchAllowList(now);
      WatchCutOffLifts();
    }
    if (Seconds(now - last_record_) >= kRecordSeconds) RecordProgress(now);
    if (Seconds(now - last_commit_) >= options_.commit_interval_seconds) {
      if (Status s = Commit(); !s.ok()) return s;
    }
    if (options_.progress && Seconds(now - last_progress_) >= options_.progress_interval_seconds) {
      PrintProgress(now);
    }
    if (options_.metrics && Seconds(now - last_metrics_) >= options_.metrics_interval_seconds) PublishMetrics(now);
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
  for (auto& [routing_id, worker] : pool_.connected()) {
    wire::Envelope bye;
    bye.mutable_shutdown()->set_reason(summary.complete ? "campaign complete" : "master stopping");
    bye.mutable_shutdown()->set_campaign_complete(summary.complete);
    SendTo(routing_id, bye);
  }
  if (options_.progress) PrintProgress(Clock::now());
  spdlog::info("{}: {} evaluations in {:.1f} s; database committed", summary.complete ? "campaign complete" : "stopped",
               applied_, summary.wall_seconds);
  return summary;
}

void Scheduler::SendHeartbeats(Clock::time_point now) {
  for (auto& [routing_id, worker] : pool_.connected()) {
    if (std::chrono::duration_cast<std::chrono::milliseconds>(now - worker.last_sent).count() >=
        options_.heartbeat_ms) {
      wire::Envelope heartbeat;
      heartbeat.mutable_heartbeat();
      SendTo(routing_id, heartbeat);
    }
  }
}

void Scheduler::PurgeWorkers(Clock::time_point now) {
  std::vector<RoutingId> silent;
  for (const auto& [routing_id, worker] : pool_.connected()) {
    if (std::chrono::duration_cast<std::chrono::milliseconds>(now - worker.last_seen).count() >=
        options_.worker_timeout_ms) {
      silent.push_back(routing_id);
    }
  }
  for (const RoutingId& routing_id : silent) DropWorker(routing_id, "went silent");
}

void Scheduler::ExpireLeases(Clock::time_point now) {
  const std::vector<LeaseBook::Lease> expired = book_.Expire(now);
  for (const LeaseBook::Lease& lease : expired) {
    spdlog::warn("lease of evaluation {:#x} (run {}) expired; requeued", lease.id, lease.run_id);
  }
  GiveBack(expired);
  book_.ForgetOld(now);
}

void Scheduler::FlushCounts(Worker& worker) {
  store_.RecordWorkerCounts(worker.record.worker_id, worker.counts);
  worker.counts = WorkerCounts{};
}

void Scheduler::RecordProgress(Clock::time_point now) {
  ProgressRecord p;
  for (const RunPipeline& r : queue_.runs()) {
    p.evaluations += r.state().evaluations;
    p.steps_spent += r.state().steps_spent;
    p.cpu_seconds_spent += r.state().cpu_seconds_spent;
  }
  p.runs_done = queue_.done();
  p.workers = pool_.size();
  p.slots = pool_.TotalCapacity();
  p.waiting = Waiting();
  store_.RecordProgress(p);
  for (auto& [routing_id, worker] : pool_.connected()) FlushCounts(worker);
  for (auto& [worker_id, counts] : departed_counts_) store_.RecordWorkerCounts(worker_id.str(), counts);
  departed_counts_.clear();
  last_record_ = now;
}

Status Scheduler::Commit() {
  last_commit_ = Clock::now();
  if (Status s = store_.Commit(); !s.ok()) {
    spdlog::error("commit failed: {}", s.message());
    return s;
  }
  return Status::Ok();
}

void Scheduler::PrintProgress(Clock::time_point now) {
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
  p.slots = pool_.TotalCapacity();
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
  p.confirmed = confirmed_;
  p.self_confirmed = self_confirmed_;
  p.waiting = Waiting();
  LogProgress(p);
  last_progress_ = now;
}

}  // namespace scheduling

Result<MasterSummary> RunMaster(const CampaignConfig& config, const CampaignFingerprints& fingerprints, Store& store,
                                std::vector<RunState> runs, const MasterOptions& options, const std::atomic<bool>& stop,
                                const std::function<void(const std::string&)>& on_bound) {
  scheduling::Scheduler scheduler(config, fingerprints, store, std::move(runs), options);
  return scheduler.Run(stop, on_bound);
}

}  // namespace chainlab
