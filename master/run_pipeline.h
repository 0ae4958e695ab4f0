// One run's evaluations in flight, and the rule that makes speculation invisible in the lineage
// (docs/speculation.md):
//
//   A run's results are applied strictly in the order of its evaluations, each to the state the
//   sequential climber would have then, and an evaluation is applied only if its input is exactly
//   the one the sequential climber gives it; so the lineage is the same whatever was evaluated ahead.
//
// The window holds the run's next evaluation (slot 0, mandatory: the one the sequential climber
// makes now) and evaluations predicted after it, at most K of them being computed. A prediction is
// made from the *basis*: the run's state with the answers of the window's leading answered slots
// applied (an adoption waiting for its confirmation, say), as NextEvaluation or PredictedEvaluation
// give it from there (every later child rejected). Results may arrive in any order; Offer stores
// one and applies every result at the head of the window. After a result that changes the run
// (ChangesTheRun), or one a prediction assumed, the rest of the window is checked again against the
// sequential climber's inputs (ValidPrefix) and discarded from the first slot that differs; the end
// of the budget discards it all. An answer that will change the run, arriving ahead of its turn,
// discards at once the slots after it, which were predicted assuming it would not.
//
// Verification (master/verification.h): a slot's first answer is applied only if the policy does
// not ask for a confirmation (and the spot check did not pick the slot); otherwise the slot wants
// another answer, from another machine, and is applied once Decide decides it (kVerified); a slot
// Decide sets aside holds its run until the master is restarted. Verification is decided again when
// a slot reaches the head, against the state it is applied to. A slot's stages: SlotStage, below.
// No I/O and no clocks: the scheduler leases slots to workers and records what Offer returns.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/evaluation.h"
#include "master/verification.h"

namespace chainlab {

// How an applied result was confirmed: not at all (the policy did not ask), by two machines, or by a
// lone machine only (verification.h).
enum class Confirmation { kUnconfirmed, kConfirmed, kSelfConfirmed };

// The id of a run's evaluation on the wire: a hash of (run, evaluation ordinal, the number of
// decisions the run had made: adoptions + successes + easings, and `hypothesis`: 0 for a
// prediction from the run's state, else a hash of the answers the prediction assumed and where they
// start: the basis's). Two evaluations with the same id have the same input, so a late or repeated
// result for an id is the right answer for it; one predicted before a decision that voided it gets
// an id no later evaluation has. Never 0.
std::uint64_t EvaluationId(int run_id, std::int64_t ordinal, const RunState& state_at_prediction,
                           std::uint64_t hypothesis = 0);

// Where a slot of the window is in its life (RunPipeline::Slot::stage). A slot is made kWaiting; it
// leaves the window applied (from kAccepted or kVerified, at the head) or discarded (from any stage).
// The moves, and what makes each (SlotMoveAllowed permits exactly these):
//   kWaiting     -> kComputing    dispatched: a worker computes its first answer (RunQueue::Next)
//   kComputing   -> kWaiting      released: that lease was lost (Release)
//   kWaiting, kComputing, kAnswered, kWantsAnswer
//                -> kAnswered     an answer came (Offer; for a kWaiting slot, one more answer asked
//                                 before its answers were forgotten)
//   kAnswered    -> kAccepted     one answer, and verification asks for no other (DecideSlot)
//                -> kVerified     agreeing answers decided it (Decide)
//                -> kWantsAnswer  verification asks for one more answer, from another worker
//                -> kSetAside     kMaxAnswers answers and no decision
//   kAccepted    -> kAnswered     it reached the head: decided again against the state it is applied to
//   kAnswered, kWantsAnswer, kSetAside, kAccepted
//                -> kWantsAnswer  answers of a cut-off worker forgotten (ForgetAnswersOf), some left
//                -> kWaiting      ... none left
// A kAnswered slot that no move leaves at once holds a verdict naming a worker that contradicts
// itself: the scheduler cuts it off, which forgets its answers. An answer for a kSetAside slot is
// kept, and the slot stays set aside.
enum class SlotStage {
  kWaiting,      // needs a worker for its first answer: new, its lease lost, or its answers forgotten
  kComputing,    // its first answer is being computed by a worker
  kAnswered,     // it has answers, not decided yet
  kWantsAnswer,  // verification asks for one more answer, from another worker than those that answered
  kSetAside,     // kMaxAnswers answers and no decision: the run waits (until the master is restarted)
  kAccepted,     // decided on one answer that needs no confirmation (`result`); decided again at the head
  kVerified,     // decided by agreeing answers (`result`): final
};
std::string_view SlotStageName(SlotStage stage);  // "waiting", "computing", ...
// Whether a slot may move from `from` to `to` (the table above). Staying is a move too, allowed only
// where the table lists it (kAnswered, kWantsAnswer): a slot dispatched twice, say, is a bug.
bool SlotMoveAllowed(SlotStage from, SlotStage to);

class RunPipeline {
 public:
  struct Slot {
    PendingEvaluation pending;
    std::uint64_t id = 0;
    bool speculative = false;  // predicted: not the run's next evaluation when it was made
    std::vector<Answer> answers;
    std::optional<EvaluationResult> result;  // the answer to apply: with kAccepted and kVerified only
    bool self_confirmed = false;             // kVerified by one lone machine only
    bool sampled = false;                    // picked by the spot check (scheduler.verify_sample)
    // The slots before it whose answers its prediction assumed (the basis) and that are not applied
    // yet: it is checked again (ValidPrefix) as each of them is applied.
    int assumes = 0;

    SlotStage stage() const { return stage_; }
    // Moves the slot to `to`. REQUIRES: SlotMoveAllowed(stage(), to); an illegal move is a bug of
    // the pipeline, and aborts the process, naming both stages (whatever the build type).
    void MoveTo(SlotStage to);
    // Needs its first answer dispatched (again, after a lost lease or a forgotten answer).
    bool NeedsWorker() const { return stage_ == SlotStage::kWaiting; }
    // It holds the answer to apply (kAccepted or kVerified).
    bool Decided() const { return stage_ == SlotStage::kAccepted || stage_ == SlotStage::kVerified; }

   private:
    SlotStage stage_ = SlotStage::kWaiting;
  };

  // A result that reached the run, in order.
  struct Applied {
    PendingEvaluation pending;
    EvaluationResult result;
    Transition transition;
    bool speculative = false;  // it had been evaluated ahead
    WorkerId worker;           // who computed it (the first agreeing worker when verified)
    Confirmation confirmation = Confirmation::kUnconfirmed;
  };
  // Called for each applied result, in order, with the run's state right after it.
  using OnApplied = std::function<void(const Applied&, const RunState& after)>;

  // A verdict that decided a slot, or named workers to cut off (a worker contradicting itself).
  struct Verified {
    std::uint64_t id;
    std::int64_t ordinal;
    std::vector<Answer> answers;
    Verdict verdict;
  };
  struct Outcome {
    bool stale = false;                           // the id is not (or no longer) open: nothing happened
    int applied = 0;                              // results applied, in order (each passed to OnApplied)
    std::vector<Slot> discarded;                  // voided slots (cancel their leases; wasted if answered)
    bool finished = false;                        // the run's budget is spent: it is done now
    std::vector<std::uint64_t> wants_answer;      // slots that now want one more answer
    std::vector<Verified> verified;               // verdicts reached by this answer (above)
    std::optional<std::uint64_t> set_aside;       // a slot set aside by this answer (Decide)
  };

  RunPipeline(const CampaignConfig& config, VerifyPolicy policy, RunState state);

  const RunState& state() const { return state_; }
  int run_id() const { return state_.run_id; }
  bool done() const { return state_.phase == RunPhase::kDone; }
  int window() const { return static_cast<int>(slots_.size()); }
  // The slots not answered yet: the evaluations of the run being computed (or waiting for a worker).
  // Answered slots waiting for an earlier one, or for a confirmation, use no worker.
  int Computing() const;

  // The run's next evaluation, made if the window is empty; nullptr if it is already answered or
  // being computed, or the run is done (a spent budget moves it to kDone).
  Slot* Mandatory();
  // A new predicted slot at the end of the window, if fewer than `limit` slots are being computed
  // (Computing), the window holds fewer than kMaxSpeculation, no answered slot beyond the basis
  // will change the run, and the next evaluation can be predicted from the basis; nullptr otherwise.
  Slot* Speculate(int limit);
  // The first slot that NeedsWorker(), or nullptr.
  Slot* Undispatched();
  // The slot with this id, or nullptr.
  Slot* Find(std::uint64_t id);

  // The first answer of slot `id` is no longer being computed (its lease expired, its worker left):
  // a kComputing slot is kWaiting again; any other is left as it is.
  void Release(std::uint64_t id);
  // Records `answer` for slot `id`, decides what it can, and applies what can be applied (above).
  // `rules`: who may confirm, as for Decide.
  Outcome Offer(std::uint64_t id, const Answer& answer, const OnApplied& on_applied, const ConfirmRules& rules = {});
  // Drops the answers `worker` gave that are not applied yet (it was cut off). Returns the slots
  // that want one more answer now; slots left with no answer need a worker again (NeedsWorker).
  std::vector<std::uint64_t> ForgetAnswersOf(const WorkerId& worker);
  // Counts a late result of a voided slot as wasted work.
  void RecordWaste(const EvaluationResult& result);
  // Moves the run to kDone if its budget is spent; true if it did now.
  bool FinishIfSpent();

 private:
  // The window's leading answered slots before `until` applied to a copy of the state (each with
  // the answer a prediction assumes of it: Assumed), up to the first unanswered one or the end of
  // the budget: what the next prediction is made from (until = window()), and the state a slot will
  // be applied to as far as the window tells (until = its index; the slots after the first
  // unanswered one assumed rejected).
  struct Basis {
    std::optional<RunState> state;  // nullopt: the first slot is not answered (the basis is state_)
    int answered = 0;               // the leading answered slots applied
    std::uint64_t hypothesis = 0;   // a hash of their answers and where they start (0: none)
    bool ends = false;              // the budget ends within them: nothing follows
  };
  Basis BasisBefore(std::size_t until) const;
  // How many of the window's slots, from the first, have exactly the input the sequential climber
  // gives that evaluation if the answered slots among them keep their answers (the basis rule above).
  std::size_t ValidPrefix();
  // Whether slot `index`'s first answer changes the run (or ends its budget) when applied after the
  // slots before it (`before`: BasisBefore(index)); for a slot behind an unanswered one, as far as
  // that basis tells (MayChangeTheRun).
  bool AnswerChangesTheRun(std::size_t index, Basis before) const;
  // The index of slot `id` in the window, or nullopt.
  std::optional<std::size_t> IndexOf(std::uint64_t id) const;
  // Discards slots [from, end) into `outcome`, counting them as wasted.
  void DiscardFrom(std::size_t from, Outcome& outcome);
  // Decides slot `slot` from its answers against `before` (the state it will be applied to, as far
  // as known: BasisBefore ahead of time); records what happened in `outcome`.
  void DecideSlot(Slot& slot, const RunState& before, Outcome& outcome, const ConfirmRules& rules);
  // A new slot for `pending` with `id`, the spot check drawn for it.
  Slot NewSlot(PendingEvaluation pending, std::uint64_t id) const;

  const CampaignConfig& config_;
  VerifyPolicy policy_;
  RunState state_;
  std::deque<Slot> slots_;  // ordinals state_.evaluations, +1, ...
};

}  // namespace chainlab
