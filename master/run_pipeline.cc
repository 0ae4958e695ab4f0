#include "master/run_pipeline.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "common/rng.h"

namespace chainlab {
namespace {

// Adoptions, successes and easings so far: it grows with every result that changes the run.
std::int64_t Decisions(const RunState& s) { return s.lineage_length + s.successes + s.easings; }

std::uint64_t Bits(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

// The answer a prediction assumes of an answered slot: the decided one, else the first.
const EvaluationResult& Assumed(const RunPipeline::Slot& slot) {
  return slot.result ? *slot.result : slot.answers.front().result;
}

// The same input for the evaluation function (and the same replacements, recorded in the lineage).
bool SameInput(const PendingEvaluation& a, const PendingEvaluation& b) {
  return a.ordinal == b.ordinal && a.seed == b.seed && a.steps == b.steps &&
         Bits(a.target_distance) == Bits(b.target_distance) && a.replacements == b.replacements &&
         a.genome.size() == b.genome.size() &&
         std::memcmp(a.genome.genes().data(), b.genome.genes().data(), a.genome.size() * sizeof(double)) == 0;
}

}  // namespace

std::string_view SlotStageName(SlotStage stage) {
  switch (stage) {
    case SlotStage::kWaiting: return "waiting";
    case SlotStage::kComputing: return "computing";
    case SlotStage::kAnswered: return "answered";
    case SlotStage::kWantsAnswer: return "wants an answer";
    case SlotStage::kSetAside: return "set aside";
    case SlotStage::kAccepted: return "accepted";
    case SlotStage::kVerified: return "verified";
  }
  return "?";
}

bool SlotMoveAllowed(SlotStage from, SlotStage to) {
  using S = SlotStage;
  switch (to) {
    case S::kWaiting:  // released, or every answer forgotten
      return from == S::kComputing || from == S::kAnswered || from == S::kWantsAnswer || from == S::kSetAside ||
             from == S::kAccepted;
    case S::kComputing: return from == S::kWaiting;  // dispatched
    case S::kAnswered:                               // an answer came, or decided again at the head
      return from == S::kWaiting || from == S::kComputing || from == S::kAnswered || from == S::kWantsAnswer ||
             from == S::kAccepted;
    case S::kWantsAnswer:  // verification asks for one more, or answers forgotten and some left
      return from == S::kAnswered || from == S::kWantsAnswer || from == S::kSetAside || from == S::kAccepted;
    case S::kSetAside:
    case S::kAccepted:
    case S::kVerified: return from == S::kAnswered;  // decided (or set aside) on its answers
  }
  return false;
}

void RunPipeline::Slot::MoveTo(SlotStage to) {
  if (!SlotMoveAllowed(stage_, to)) {
    std::fprintf(stderr, "chainlab: a bug: evaluation %#llx moved from %s to %s (master/run_pipeline.h)\n",
                 static_cast<unsigned long long>(id), std::string(SlotStageName(stage_)).c_str(),
                 std::string(SlotStageName(to)).c_str());
    std::abort();
  }
  stage_ = to;
}

std::uint64_t EvaluationId(int run_id, std::int64_t ordinal, const RunState& state_at_prediction,
                           std::uint64_t hypothesis) {
  std::uint64_t h = SplitMix64(static_cast<std::uint64_t>(run_id));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(ordinal));
  h = SplitMix64(h ^ static_cast<std::uint64_t>(Decisions(state_at_prediction)));
  if (hypothesis != 0) h = SplitMix64(h ^ hypothesis);
  return h == 0 ? 1 : h;
}

RunPipeline::RunPipeline(const CampaignConfig& config, VerifyPolicy policy, RunState state)
    : config_(config), policy_(policy), state_(std::move(state)) {}

RunPipeline::Slot RunPipeline::NewSlot(PendingEvaluation pending, std::uint64_t id) const {
  Slot slot;
  slot.id = id;
  slot.pending = std::move(pending);
  slot.sampled = policy_ == VerifyPolicy::kAdopted && SpotChecked(config_.seed, id, config_.scheduler.verify_sample);
  return slot;
}

RunPipeline::Slot* RunPipeline::Mandatory() {
  if (slots_.empty()) {
    std::optional<PendingEvaluation> next = NextEvaluation(config_, state_);
    if (!next) return nullptr;
    const std::uint64_t id = EvaluationId(state_.run_id, next->ordinal, state_);
    slots_.push_back(NewSlot(std::move(*next), id));
  }
  Slot& head = slots_.front();
  return head.NeedsWorker() ? &head : nullptr;
}

RunPipeline::Slot* RunPipeline::Speculate(int limit) {
  if (limit <= 1 || slots_.empty() || Computing() >= limit || window() >= kMaxSpeculation || done()) return nullptr;
  Basis basis = BasisBefore(slots_.size());
  if (basis.ends) return nullptr;
  const RunState& from = basis.state ? *basis.state : state_;
  // An answer beyond the basis (waiting for an earlier slot) that will change the run voids
  // whatever would be predicted after it: predict nothing more until the slots before it are in.
  for (std::size_t i = static_cast<std::size_t>(basis.answered); i < slots_.size(); ++i) {
    if (!slots_[i].answers.empty() && MayChangeTheRun(from, slots_[i].answers.front().result)) return nullptr;
  }
  const int ahead = window() - basis.answered;
  std::optional<PendingEvaluation> predicted =
      ahead == 0 ? NextEvaluation(config_, *basis.state) : PredictedEvaluation(config_, from, ahead);
  if (!predicted) return nullptr;
  const std::uint64_t id = EvaluationId(state_.run_id, predicted->ordinal, state_, basis.hypothesis);
  Slot slot = NewSlot(std::move(*predicted), id);
  slot.speculative = true;
  slot.assumes = basis.answered;
  slots_.push_back(std::move(slot));
  ++state_.speculation.dispatched;
  return &slots_.back();
}

RunPipeline::Basis RunPipeline::BasisBefore(std::size_t until) const {
  Basis basis;
  for (std::size_t i = 0; i < until; ++i) {
    const Slot& slot = slots_[i];
    if (slot.answers.empty()) break;
    if (!basis.state) {
      basis.state = state_;
      basis.hypothesis = SplitMix64(static_cast<std::uint64_t>(state_.evaluations) + 1);
    }
    const EvaluationResult& answer = Assumed(slot);
    Apply(config_, *basis.state, slot.pending, answer);
    ++basis.answered;
    // What a prediction's input can depend on: adoption (fitness), success (harden), length.
    for (std::uint64_t part : {Bits(answer.fitness), static_cast<std::uint64_t>(answer.success),
                               static_cast<std::uint64_t>(answer.steps_simulated)}) {
      basis.hypothesis = SplitMix64(basis.hypothesis ^ part);
    }
    if (basis.hypothesis == 0) basis.hypothesis = 1;
    if (BudgetSpent(config_, *basis.state)) basis.ends = true;
  }
  return basis;
}

std::size_t RunPipeline::ValidPrefix() {
  RunState s = state_;
  std::size_t base = 0;  // the slot that is s's next evaluation
  for (std::size_t j = 0; j < slots_.size(); ++j) {
    const std::optional<PendingEvaluation> expected =
        j == base ? NextEvaluation(config_, s) : PredictedEvaluation(config_, s, static_cast<int>(j - base));
    if (!expected || !SameInput(*expected, slots_[j].pending)) return j;
    if (j == base && !slots_[j].answers.empty()) {  // answered in turn: later ones are predicted after it
      Apply(config_, s, slots_[j].pending, Assumed(slots_[j]));
      if (BudgetSpent(config_, s)) return j + 1;
      base = j + 1;
    }
  }
  return slots_.size();
}

bool RunPipeline::AnswerChangesTheRun(std::size_t index, Basis before) const {
  const EvaluationResult& answer = slots_[index].answers.front().result;
  RunState s = before.state ? std::move(*before.state) : state_;
  if (static_cast<std::size_t>(before.answered) < index) return MayChangeTheRun(s, answer);
  const Transition t = Apply(config_, s, slots_[index].pending, answer);
  return ChangesTheRun(t) || BudgetSpent(config_, s);
}

std::optional<std::size_t> RunPipeline::IndexOf(std::uint64_t id) const {
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (slots_[i].id == id) return i;
  }
  return std::nullopt;
}

void RunPipeline::DiscardFrom(std::size_t from, Outcome& outcome) {
  for (std::size_t i = from; i < slots_.size(); ++i) {
    ++state_.speculation.wasted;  // every slot after the head is a predicted one
    for (const Answer& a : slots_[i].answers) RecordWaste(a.result);
    outcome.discarded.push_back(std::move(slots_[i]));
  }
  slots_.erase(slots_.begin() + static_cast<std::ptrdiff_t>(from), slots_.end());
}

int RunPipeline::Computing() const {
  int n = 0;
  for (const Slot& slot : slots_) n += slot.stage() == SlotStage::kWaiting || slot.stage() == SlotStage::kComputing;
  return n;
}

RunPipeline::Slot* RunPipeline::Undispatched() {
  for (Slot& slot : slots_) {
    if (slot.NeedsWorker()) return &slot;
  }
  return nullptr;
}

RunPipeline::Slot* RunPipeline::Find(std::uint64_t id) {
  const std::optional<std::size_t> index = IndexOf(id);
  return index ? &slots_[*index] : nullptr;
}

void RunPipeline::Release(std::uint64_t id) {
  Slot* slot = Find(id);
  if (slot != nullptr && slot->stage() == SlotStage::kComputing) slot->MoveTo(SlotStage::kWaiting);
}

void RunPipeline::DecideSlot(Slot& slot, const RunState& before, Outcome& outcome, const ConfirmRules& rules) {
  if (slot.stage() != SlotStage::kAnswered) return;
  if (slot.answers.size() == 1) {
    if (NeedsVerification(policy_, before, slot.answers.front().result, slot.sampled)) {
      outcome.wants_answer.push_back(slot.id);
      slot.MoveTo(SlotStage::kWantsAnswer);
    } else {
      slot.result = slot.answers.front().result;
      slot.MoveTo(SlotStage::kAccepted);
    }
    return;
  }
  const Verdict verdict = Decide(slot.answers, rules);
  if (verdict.decided() || !verdict.disagreeing.empty()) {
    outcome.verified.push_back({slot.id, slot.pending.ordinal, slot.answers, verdict});
  }
  if (verdict.decided()) {
    slot.result = AgreedResult(slot.answers, verdict);  // (the agreeing answers' smallest CPU time counts)
    slot.self_confirmed = verdict.kind == Verdict::Kind::kSelfConfirmed;
    slot.MoveTo(SlotStage::kVerified);
  } else if (verdict.kind == Verdict::Kind::kSetAside) {
    slot.MoveTo(SlotStage::kSetAside);
    outcome.set_aside = slot.id;
  } else if (verdict.disagreeing.empty()) {  // (a worker contradicting itself: asked again once it is forgotten)
    outcome.wants_answer.push_back(slot.id);
    slot.MoveTo(SlotStage::kWantsAnswer);
  }
}

RunPipeline::Outcome RunPipeline::Offer(std::uint64_t id, const Answer& answer, const OnApplied& on_applied,
                                        const ConfirmRules& rules) {
  Outcome outcome;
  const std::optional<std::size_t> index = IndexOf(id);
  if (!index || slots_[*index].Decided()) {  // voided, unknown, or already decided
    outcome.stale = true;
    return outcome;
  }
  Slot* slot = &slots_[*index];
  slot->answers.push_back(answer);
  if (slot->stage() != SlotStage::kSetAside) slot->MoveTo(SlotStage::kAnswered);  // (set aside, it stays)
  const bool first_answer = slot->answers.size() == 1;
  // Decided ahead of time if it is not the head (against the state it will be applied to, as far as
  // the window tells), and again when it is.
  Basis before = BasisBefore(*index);  // (for the head: no copy, the run's state)
  DecideSlot(*slot, before.state ? *before.state : state_, outcome, rules);
  // Apply the head while it is decided; after a result that changes the run, or one a prediction
  // assumed, keep only the slots whose input is still the sequential climber's.
  while (!slots_.empty() && slots_.front().Decided()) {
    Slot& front = slots_.front();
    if (front.stage() == SlotStage::kAccepted) {  // decided ahead of time (one answer): again against this state
      front.result.reset();
      front.MoveTo(SlotStage::kAnswered);
      DecideSlot(front, state_, outcome, rules);
      if (!front.Decided()) break;  // this state asks for a confirmation
    }
    Slot head = std::move(front);
    slots_.pop_front();
    const Transition t = Apply(config_, state_, head.pending, *head.result);
    if (head.speculative) ++state_.speculation.applied;
    ++outcome.applied;
    bool recheck = ChangesTheRun(t);
    for (Slot& rest : slots_) {
      if (rest.assumes > 0) {
        --rest.assumes;
        recheck = true;
      }
    }
    std::size_t keep = slots_.size();
    if (BudgetSpent(config_, state_)) {
      FinishRun(state_);
      outcome.finished = true;
      keep = 0;
    } else if (recheck) {
      keep = ValidPrefix();
    }
    WorkerId worker = head.answers.empty() ? WorkerId() : head.answers.front().worker;
    for (const Answer& a : head.answers) {
      if (SameAnswer(a.result, *head.result)) {
        worker = a.worker;
        break;
      }
    }
    const Confirmation confirmation = head.stage() != SlotStage::kVerified ? Confirmation::kUnconfirmed
                                      : head.self_confirmed                ? Confirmation::kSelfConfirmed
                                                                           : Confirmation::kConfirmed;
    if (on_applied) {
      on_applied(Applied{std::move(head.pending), *head.result, t, head.speculative, worker, confirmation}, state_);
    }
    if (keep < slots_.size()) DiscardFrom(keep, outcome);
  }
  // An answer that will change the run, in ahead of its turn (or waiting for its confirmation):
  // the slots after it were predicted assuming it would not.
  // (Nothing applied means nothing moved: the slot is still at *index, and `before` still its state.)
  if (first_answer && outcome.applied == 0 && *index + 1 < slots_.size() &&
      AnswerChangesTheRun(*index, std::move(before))) {
    DiscardFrom(*index + 1, outcome);
  }
  return outcome;
}

std::vector<std::uint64_t> RunPipeline::ForgetAnswersOf(const WorkerId& worker) {
  std::vector<std::uint64_t> wanting;
  for (Slot& slot : slots_) {
    if (slot.stage() == SlotStage::kVerified) continue;
    const std::size_t before = slot.answers.size();
    std::erase_if(slot.answers, [&](const Answer& a) { return a.worker == worker; });
    if (slot.answers.size() == before) continue;
    slot.result.reset();
    if (slot.answers.empty()) {
      slot.MoveTo(SlotStage::kWaiting);
    } else {
      slot.MoveTo(SlotStage::kWantsAnswer);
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
  FinishRun(state_);
  slots_.clear();
  return true;
}

}  // namespace chainlab
