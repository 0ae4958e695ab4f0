#include "master/run_pipeline.h"

#include <algorithm>

#include "common/rng.h"

namespace chainlab {
namespace {

// Adoptions, successes and easings so far: it grows with every result that changes the run.
std::int64_t Decisions(const RunState& s) { return s.lineage_length + s.successes + s.easings; }

}  // namespace

std::uint64_t EvaluationId(int run_id, std::int64_t ordinal, const RunState& state_at_prediction) {
  std::uint64_t h = SplitMix64(static_cast<std::uint64_t>(run_id));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(ordinal));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(Decisions(state_at_prediction)));
  return h == 0 ? 1 : h;
}

RunPipeline::RunPipeline(const CampaignConfig& config, VerifyPolicy policy, RunState state)
    : config_(config), policy_(policy), state_(std::move(state)) {}

RunPipeline::Slot* RunPipeline::Mandatory() {
  if (slots_.empty()) {
    std::optional<PendingEvaluation> next = NextEvaluation(config_, state_);
    if (!next) return nullptr;
    Slot slot;
    slot.id = EvaluationId(state_.run_id, next->ordinal, state_);
    slot.pending = std::move(*next);
    slots_.push_back(std::move(slot));
  }
  Slot& head = slots_.front();
  return head.NeedsWorker() ? &head : nullptr;
}

RunPipeline::Slot* RunPipeline::Speculate(int limit) {
  if (slots_.empty() || Computing() >= limit || window() >= kMaxSpeculation || done()) return nullptr;
  // A slot whose answer (waiting for an earlier one, or for its confirmation) will change the run
  // voids whatever would be predicted after it: predict nothing more until it is applied.
  for (const Slot& slot : slots_) {
    if (!slot.answers.empty() && LooksLikeAChange(slot.answers.front().result)) return nullptr;
  }
  std::optional<PendingEvaluation> predicted = PredictedEvaluation(config_, state_, window());
  if (!predicted) return nullptr;
  Slot slot;
  slot.id = EvaluationId(state_.run_id, predicted->ordinal, state_);
  slot.pending = std::move(*predicted);
  slot.speculative = true;
  slots_.push_back(std::move(slot));
  ++state_.speculation.dispatched;
  return &slots_.back();
}

bool RunPipeline::LooksLikeAChange(const EvaluationResult& answer) const {
  switch (state_.phase) {
    case RunPhase::kChild: return answer.success || answer.fitness >= state_.parent_fitness;
    case RunPhase::kReevaluate: return answer.success;
    case RunPhase::kInitial: return true;
    case RunPhase::kDone: return false;
  }
  return true;
}

int RunPipeline::Computing() const {
  int n = 0;
  for (const Slot& slot : slots_) n += slot.answers.empty() && !slot.result;
  return n;
}

RunPipeline::Slot* RunPipeline::Undispatched() {
  for (Slot& slot : slots_) {
    if (slot.NeedsWorker()) return &slot;
  }
  return nullptr;
}

RunPipeline::Slot* RunPipeline::Find(std::uint64_t id) {
  for (Slot& slot : slots_) {
    if (slot.id == id) return &slot;
  }
  return nullptr;
}

void RunPipeline::Release(std::uint64_t id) {
  if (Slot* slot = Find(id)) slot->dispatched = false;
}

void RunPipeline::DecideSlot(Slot& slot, Outcome& outcome) {
  if (slot.result || slot.answers.empty()) return;
  if (slot.answers.size() == 1) {
    if (NeedsVerification(policy_, state_, slot.answers.front().result)) {
      if (!slot.wants_answer) outcome.wants_answer.push_back(slot.id);
      slot.wants_answer = true;
    } else {
      slot.result = slot.answers.front().result;
    }
    return;
  }
  const Verdict verdict = Decide(slot.answers);
  if (verdict.agreed) {
    slot.result = slot.answers[*verdict.agreed].result;
    slot.verified = true;
    slot.wants_answer = false;
    outcome.verified.push_back({slot.id, slot.pending.ordinal, slot.answers, verdict});
  } else if (slot.answers.size() >= kMaxAnswers) {
    outcome.irreproducible = slot.id;
  } else {
    if (!slot.wants_answer) outcome.wants_answer.push_back(slot.id);
    slot.wants_answer = true;
  }
}

RunPipeline::Outcome RunPipeline::Offer(std::uint64_t id, const Answer& answer, const OnApplied& on_applied) {
  Outcome outcome;
  Slot* slot = Find(id);
  if (slot == nullptr || slot->result) {  // voided, unknown, or already decided
    outcome.stale = true;
    return outcome;
  }
  if (slot->answers.empty()) slot->dispatched = false;
  slot->answers.push_back(answer);
  slot->wants_answer = false;
  DecideSlot(*slot, outcome);  // ahead of time if it is not the head: decided again there
  // Apply the head while it is decided; stop at the first result that changes the run.
  bool voided = false;
  while (!slots_.empty() && slots_.front().result && !voided) {
    Slot& front = slots_.front();
    if (!front.verified && NeedsVerification(policy_, state_, *front.result)) {
      // Decided ahead of time against another state: this one asks for a confirmation.
      front.result.reset();
      if (!front.wants_answer) outcome.wants_answer.push_back(front.id);
      front.wants_answer = true;
      break;
    }
    Slot head = std::move(front);
    slots_.pop_front();
    const Transition t = Apply(config_, state_, head.pending, *head.result);
    if (head.speculative) ++state_.speculation.applied;
    ++outcome.applied;
    if (BudgetSpent(config_, state_)) {
      state_.phase = RunPhase::kDone;
      outcome.finished = true;
      voided = true;
    } else {
      voided = ChangesTheRun(t);
    }
    std::string worker = head.answers.empty() ? std::string() : head.answers.front().worker;
    for (const Answer& a : head.answers) {
      if (SameAnswer(a.result, *head.result)) {
        worker = a.worker;
        break;
      }
    }
    if (on_applied) on_applied(Applied{std::move(head.pending), *head.result, t, head.speculative, worker}, state_);
  }
  if (voided) {
    for (Slot& rest : slots_) {
      ++state_.speculation.wasted;  // every slot after the head is a predicted one
      for (const Answer& a : rest.answers) RecordWaste(a.result);
      outcome.discarded.push_back(std::move(rest));
    }
    slots_.clear();
  }
  return outcome;
}

std::vector<std::uint64_t> RunPipeline::ForgetAnswersOf(const std::string& worker) {
  std::vector<std::uint64_t> wanting;
  for (Slot& slot : slots_) {
    if (slot.verified) continue;
    const std::size_t before = slot.answers.size();
    std::erase_if(slot.answers, [&](const Answer& a) { return a.worker == worker; });
    if (slot.answers.size() == before) continue;
    slot.result.reset();
    slot.wants_answer = false;
    if (!slot.answers.empty()) {
      slot.wants_answer = true;
      wanting.push_back(slot.id);
    }
  }
  return wanting;
}

void RunPipeline::RecordWaste(const EvaluationResult& result) {
  state_.speculation.wasted_steps += result.steps_simulated;
  state_.speculation.wasted_cpu_seconds += result.cpu_seconds;
}

bool RunPipeline::FinishIfSpent() {
  if (done() || !BudgetSpent(config_, state_)) return false;
  state_.phase = RunPhase::kDone;
  slots_.clear();
  return true;
}

}  // namespace chainlab
