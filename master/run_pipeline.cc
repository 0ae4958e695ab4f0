#include "master/run_pipeline.h"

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

RunPipeline::RunPipeline(const CampaignConfig& config, RunState state) : config_(config), state_(std::move(state)) {}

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
  return head.dispatched || head.result ? nullptr : &head;
}

RunPipeline::Slot* RunPipeline::Speculate(int limit) {
  if (slots_.empty() || window() >= limit || done()) return nullptr;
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

RunPipeline::Slot* RunPipeline::Undispatched() {
  for (Slot& slot : slots_) {
    if (!slot.dispatched && !slot.result) return &slot;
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

RunPipeline::Outcome RunPipeline::Offer(std::uint64_t id, const EvaluationResult& result, const std::string& source,
                                        const OnApplied& on_applied) {
  Outcome outcome;
  Slot* slot = Find(id);
  if (slot == nullptr || slot->result) {  // voided, unknown, or a duplicate of an answered slot
    outcome.stale = true;
    return outcome;
  }
  slot->result = result;
  slot->source = source;
  slot->dispatched = false;
  // Apply the head while it is answered; stop at the first result that changes the run.
  bool voided = false;
  while (!slots_.empty() && slots_.front().result && !voided) {
    Slot head = std::move(slots_.front());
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
    if (on_applied)
      on_applied(Applied{std::move(head.pending), *head.result, t, head.speculative, head.source}, state_);
  }
  if (voided) {
    for (Slot& rest : slots_) {
      ++state_.speculation.wasted;  // every slot after the head is a predicted one
      if (rest.result) RecordWaste(*rest.result);
      outcome.discarded.push_back(std::move(rest));
    }
    slots_.clear();
  }
  return outcome;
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
