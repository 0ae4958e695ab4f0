// The scheduler (scheduler_impl.h): results (the rules, verification, the run pipelines) and the leases they end
// (master/lease_book.h), cutting workers off, cancelling voided work.
#include "master/scheduler_impl.h"

#include "common/net_address.h"
#include "master/worker_counts.h"

namespace chainlab::scheduling {

void Scheduler::GiveBack(const std::vector<LeaseBook::Lease>& ended) {
  for (const LeaseBook::Lease& lease : ended) {
    if (lease.kind == LeaseBook::Kind::kFirst) queue_.Release(lease.run_id, lease.id);
  }
}

void Scheduler::DropWorker(const RoutingId& routing_id, const std::string& why) {
  Worker* worker = pool_.Find(routing_id);
  if (worker == nullptr) return;
  const std::vector<LeaseBook::Lease> ended = book_.WorkerGone(routing_id, Clock::now());
  GiveBack(ended);
  FlushCounts(*worker);
  spdlog::info("worker {} {}: {} evaluation(s) back in the queue", worker->record.worker_id, why, ended.size());
  pool_.Remove(routing_id);
}

void Scheduler::CutOff(const RoutingId& routing_id, const std::string& reason) {
  if (Worker* worker = pool_.Find(routing_id)) CutOff(SourceOf(*worker), reason);
}

void Scheduler::CutOff(const Answer& culprit, const std::string& reason) {
  // With a key, every connection of that key from that machine goes with it.
  if (zap_ && !culprit.key.empty()) zap_->Deny(culprit.key, culprit.machine);
  bool connected = false;
  for (const RoutingId& each : pool_.SameCulprit(culprit)) {
    Worker* w = pool_.Find(each);
    if (w == nullptr) continue;
    const WorkerId worker_id = w->id();
    connected = connected || worker_id == culprit.worker;
    const std::string why = worker_id == culprit.worker ? reason
                                                        : "the same CURVE key from the same machine as " +
                                                              culprit.worker.str() + ", which was cut off: " + reason;
    spdlog::warn("cut off worker {} (machine {}{}): {}", worker_id.str(), w->machine.str(),
                 w->record.public_key.empty() ? "" : ", CURVE key " + w->record.public_key, why);
    Reject(each, wire::REJECT_CUT_OFF, "cut off: " + why, true);
    store_.RecordCutOff(worker_id.str(), why);
    pool_.MarkCutOff(*w);
    for (const auto& [run_id, id] : queue_.ForgetAnswersOf(worker_id)) book_.WantConfirmation(run_id, id);
    DropWorker(each, "cut off");
    ++cut_off_;
  }
  if (!connected) {  // gone already: recorded, refused if it comes back, and its answers forgotten
    store_.RecordCutOff(culprit.worker.str(), reason);
    pool_.MarkCutOff(culprit.worker, culprit.key, culprit.machine);
    for (const auto& [run_id, id] : queue_.ForgetAnswersOf(culprit.worker)) book_.WantConfirmation(run_id, id);
  }
}

void Scheduler::Refuse(const RoutingId& routing_id, bool held, const ResultViolation& violation, std::uint64_t id) {
  Worker* worker = pool_.Find(routing_id);
  spdlog::debug("worker {} sent an invalid result for evaluation {:#x}: {}: {}", worker->record.worker_id, id,
                ResultRuleName(violation.rule), violation.detail);
  if (const int count = invalid_log_.Occurred(worker->record.worker_id)) {
    spdlog::warn("worker {} sent an invalid result for evaluation {:#x}: {}{}", worker->record.worker_id, id,
                 violation.detail, count > 1 ? " (" + std::to_string(count) + " since the last report)" : "");
  }
  Reject(routing_id, wire::REJECT_INVALID_RESULT,
         "invalid result: " + std::string(ResultRuleName(violation.rule)) + ": " + violation.detail, false);
  if (held) GiveBack({book_.Release(id, routing_id, Clock::now())});
  ++worker->counts.rejected[static_cast<std::size_t>(violation.rule)];
  if (auto reason = worker->conduct.Invalid(violation, Seconds(Clock::now() - start_))) CutOff(routing_id, *reason);
}

void Scheduler::HandleResult(const RoutingId& routing_id, const wire::EvaluationResult& wire_result) {
  Worker* worker = pool_.Find(routing_id);
  const std::uint64_t id = wire_result.evaluation_id();
  const LeaseBook::Standing standing = book_.StandingOf(id, routing_id, worker->id());
  if (standing != LeaseBook::Standing::kHeld) return HandleUnleased(routing_id, wire_result, standing);
  const LeaseBook::Lease lease = *book_.Held(id, routing_id);
  const int run_id = lease.run_id;
  const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
  if (slot == nullptr) {  // cannot happen: a voided slot's leases end when it is voided
    spdlog::error("evaluation {:#x} of run {} is leased but not in its run's window; dropped", id, run_id);
    book_.AnswerReceived(id, routing_id);
    return;
  }
  if (!wire_result.error().empty()) {
    return Refuse(routing_id, true, {ResultRule::kRefused, "refused the item: " + wire_result.error()}, id);
  }
  const EvaluationResult result = FromWire(wire_result);
  const CampaignConfig& variant = queue_.variant_config(queue_.run(run_id).state().variant);
  if (auto violation = CheckResult(result, slot->pending.steps, variant.model)) {
    return Refuse(routing_id, true, *violation, id);
  }
  worker->conduct.Valid();
  ++worker->counts.accepted;
  book_.AnswerReceived(id, routing_id);
  const Answer answer = AnswerOf(*worker, result, lease.lone);
  const RunPipeline::Outcome outcome = queue_.Offer(
      run_id, id, answer,
      [&](const RunPipeline::Applied& a, const RunState& after) {
        store_.RecordTransition(config_, after, a.pending, a.result, a.transition, a.worker.str());
        ++applied_;
        if (a.speculative) ++speculative_applied_;
        switch (a.confirmation) {
          case Confirmation::kUnconfirmed:  // (mostly the answering worker's own: no search for it)
            AddUnconfirmed(a.worker == worker->id() ? worker->counts : CountFor(a.worker), run_id, a.pending.ordinal);
            break;
          case Confirmation::kConfirmed: ++confirmed_; break;
          case Confirmation::kSelfConfirmed: ++self_confirmed_; break;
        }
      },
      confirm_rules_);
  if (outcome.stale) return;
  for (const RunPipeline::Slot& voided : outcome.discarded) {
    ++speculative_wasted_;
    book_.Void(run_id, voided.id, Clock::now());
  }
  if (!outcome.discarded.empty()) store_.RecordRunState(queue_.run(run_id).state());
  for (std::uint64_t wanting : outcome.wants_answer) book_.WantConfirmation(run_id, wanting);
  for (const RunPipeline::Verified& v : outcome.verified) Verified(run_id, v);
  if (outcome.set_aside) SetAside(run_id, *outcome.set_aside);
  SendCancels();
}

Answer Scheduler::AnswerOf(const Worker& worker, const EvaluationResult& result, bool lone) const {
  Answer answer = SourceOf(worker);
  answer.result = result;
  answer.result.cpu_seconds = cpu_bound_.Clamp(result.cpu_seconds, result.steps_simulated);
  answer.lone = lone;
  return answer;
}

void Scheduler::HandleUnleased(const RoutingId& routing_id, const wire::EvaluationResult& wire_result,
                               LeaseBook::Standing standing) {
  const std::uint64_t id = wire_result.evaluation_id();
  switch (standing) {
    case LeaseBook::Standing::kHeld: return;  // (HandleResult's)
    case LeaseBook::Standing::kVoided:
      if (wire_result.error().empty()) {
        RunPipeline& run = queue_.run(book_.VoidedRun(id));
        EvaluationResult wasted = FromWire(wire_result);
        wasted.cpu_seconds = cpu_bound_.Clamp(wasted.cpu_seconds, wasted.steps_simulated);
        run.RecordWaste(wasted);
        store_.RecordRunState(run.state());
      }
      return;
    case LeaseBook::Standing::kFormerlyHeld: return;  // a late answer
    case LeaseBook::Standing::kNeverGiven: break;
  }
  char what[96];
  std::snprintf(what, sizeof what, "a result for evaluation %#llx, which it was not given",
                static_cast<unsigned long long>(id));
  Refuse(routing_id, false, {ResultRule::kNotLeased, what}, id);
}

void Scheduler::Verified(int run_id, const RunPipeline::Verified& v) {
  const Verdict& verdict = v.verdict;
  std::string agreed_by;
  for (const WorkerId& w : verdict.agreeing) agreed_by += (agreed_by.empty() ? "" : ",") + w.str();
  for (const WorkerId& w : verdict.agreeing) {
    if (verdict.kind == Verdict::Kind::kSelfConfirmed) CountFor(w).self_confirmed += 1;
    else CountFor(w).verified += 1;
  }
  std::optional<EvaluationResult> agreed;
  if (verdict.decided()) {  // (a lone machine's own word teaches the bound too: it decides everything there anyway)
    agreed = AgreedResult(v.answers, verdict);
    cpu_bound_.Learn(agreed->cpu_seconds, agreed->steps_simulated);
  }
  if (verdict.kind == Verdict::Kind::kSelfConfirmed && lone_warned_++ == 0) {
    spdlog::warn(
        "results confirmed by one machine only (self-confirmed): no other machine is connected; this catches a "
        "flaky process, not a lie or a broken build (docs/verification.md)");
  }
  for (const WorkerId& loser : verdict.disagreeing) {
    std::string answered;
    for (const Answer& a : v.answers) {
      if (a.worker != loser || (agreed && SameAnswer(a.result, *agreed))) continue;
      DisagreementRecord record{run_id, v.ordinal, loser.str(), a.result, agreed, agreed_by, ""};
      if (!agreed) record.outcome = "contradicted itself";
      store_.RecordDisagreement(record);
      char line[160];
      std::snprintf(line, sizeof line, "%sfitness %.17g (success %d, step %d, %d steps)", answered.empty() ? "" : "; ",
                    a.result.fitness, a.result.success ? 1 : 0, a.result.first_success_step, a.result.steps_simulated);
      answered += line;
    }
    spdlog::warn("run {}, evaluation {}: worker {} answered {}; {}", run_id, v.ordinal, loser.str(), answered,
                 agreed ? fmt::format("{} agreed on fitness {:.17g} (success {}, step {}, {} steps)", agreed_by,
                                      agreed->fitness, agreed->success, agreed->first_success_step,
                                      agreed->steps_simulated)
                        : std::string("its own answers differ"));
    CountFor(loser).disagreements += 1;
    ++disagreements_;
    const std::string why = agreed ? "its answer to run " + std::to_string(run_id) + ", evaluation " +
                                         std::to_string(v.ordinal) + " differed from the one " + agreed_by +
                                         " agreed on"
                                   : "its answers to run " + std::to_string(run_id) + ", evaluation " +
                                         std::to_string(v.ordinal) + " differ from each other";
    // The culprit as it answered (its key and machine then), connected or gone.
    Answer culprit;
    for (const Answer& a : v.answers) {
      if (a.worker == loser) culprit = a;
    }
    if (culprit.worker.empty()) culprit.worker = loser;
    CutOff(culprit, why);
  }
}

void Scheduler::SetAside(int run_id, std::uint64_t id) {
  const RunPipeline::Slot* slot = queue_.run(run_id).Find(id);
  std::string answers;
  for (const Answer& a : slot->answers) {
    char line[200];
    std::snprintf(line, sizeof line, "%s%s (machine %s): fitness %.17g, %d steps", answers.empty() ? "" : "; ",
                  a.worker.str().c_str(), a.machine.str().c_str(), a.result.fitness, a.result.steps_simulated);
    answers += line;
    store_.RecordDisagreement({run_id, slot->pending.ordinal, a.worker.str(), a.result, std::nullopt, "", ""});
  }
  const std::string what = "nothing: evaluation " + std::to_string(slot->pending.ordinal) + " was set aside, " +
                           std::to_string(slot->answers.size()) + " answers and no decision (" + answers +
                           "); check those machines (chainlab worker --check), then restart the master";
  waits_[id] = Wait{run_id, UnixSeconds(), what};
  spdlog::error("run {} waits for {}", run_id, what);
}

Worker* Scheduler::ConnectedById(const WorkerId& worker_id) {
  for (auto& [routing_id, w] : pool_.connected()) {
    if (w.id() == worker_id) return &w;
  }
  return nullptr;
}

WorkerCounts& Scheduler::CountFor(const WorkerId& worker_id) {
  Worker* w = ConnectedById(worker_id);
  return w ? w->counts : departed_counts_[worker_id];
}

void Scheduler::SendCancels() {
  for (const auto& [routing_id, ids] : book_.TakeCancels()) {
    wire::Envelope cancel;
    for (std::uint64_t id : ids) cancel.mutable_cancel()->add_evaluation_ids(id);
    SendTo(routing_id, cancel);
  }
}

}  // namespace chainlab::scheduling
