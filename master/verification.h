// Verification of what reaches the lineage (docs/verification.md): a result that would change a run
// is applied only once two machines agree on it bit for bit. Evaluations are deterministic, so an
// honest worker always gives the answer any other honest worker gives; a broken or lying one shows
// itself by disagreeing with the agreed answer.
//
//   verify = "none"     results are applied as they come (after the result rules)
//            "adopted"  the default: every result that reaches the lineage is confirmed first: the
//                       initial parent, re-evaluations, and every child that would be adopted or
//                       that claims a success (a child rejected on its own word is not, unless a spot
//                       check picks it: scheduler.verify_sample)
//            "all"      every result is confirmed (twice the evaluations)
//
// Who answered is what the master sees, not what the worker says: the machine is the peer address
// its connection came from (every loopback address is one machine: this one), the CURVE key is who
// was let in. Two answers are from other machines when their addresses differ and, where the
// campaign's keys name machines (an allow-list of more than one key), their keys differ too.
//
//   - Two equal answers from other machines confirm an answer; every answer that differs from it was
//     outvoted (its worker is cut off), unless two other machines agree on another answer too
//     (then nothing is decided).
//   - One answer against one answer decides nothing and cuts nobody off: a third machine decides.
//   - A worker (with a key: that key from that address) whose own answers differ contradicts
//     itself: it is cut off, whatever the others say.
//   - A machine alone (no other machine connected when its answer was asked again: `lone`) may
//     confirm itself, where one machine confirms (scheduler.confirm_machines = 1, or `auto` while
//     every worker came from the master's own machine: ConfirmRules), only an undisputed answer:
//     every answer the same. Where two machines must confirm, a lone machine's answers wait. That is "self-confirmed (one
//     machine)": it catches a flaky process, not a lie or a bad build. Among the processes of a lone
//     machine, one whose answer differs from two others' equal answers is outvoted (a bad local
//     evaluator, cut off alone) and the two self-confirm.
//   - kMaxAnswers answers without a decision: the evaluation is set aside (its run waits, the
//     machines are named); the master never stops because of what workers answered.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "campaign/hill_climber.h"
#include "campaign/verify_policy.h"
#include "common/evaluation.h"
#include "common/status.h"
#include "master/identities.h"

namespace chainlab {

// The most answers one evaluation may collect without a decision; then it is set aside.
inline constexpr std::size_t kMaxAnswers = 4;

// Whether `first`, the first answer for the next evaluation of a run in state `before`, must be
// confirmed before it is applied under `policy` (above); `sampled`: a spot check picked it (it is
// confirmed whatever the policy says, except "none"). Also used ahead of time (for evaluations
// predicted after the next one) with the state the window says they will be applied to: then it may
// be wrong either way, and is decided again when the result reaches the head of the run.
bool NeedsVerification(VerifyPolicy policy, const RunState& before, const EvaluationResult& first,
                       bool sampled = false);

// Whether the spot check of `fraction` picks evaluation `evaluation_id` of a campaign of seed
// `seed`: a draw of the master's own stream (seeded by the campaign seed, keyed by the evaluation),
// the same whoever answers and in whatever order, so the lineage stays deterministic.
bool SpotChecked(std::uint64_t seed, std::uint64_t evaluation_id, double fraction);

// Bit-identical in what the run's decisions read: fitness, success, first success step, steps.
bool SameAnswer(const EvaluationResult& a, const EvaluationResult& b);

struct Answer {
  WorkerId worker;  // the worker id that computed it (its Hello's: for records only)
  EvaluationResult result;
  bool lone = false;  // asked while no other machine could answer it
  Machine machine{};  // MachineOfAddress (common/net_address.h) of its connection; empty only where none is known
                      // (tests of the pipeline alone): then each worker counts as a machine of its own
  PublicKey key{};    // the CURVE key it connected with, empty in plaintext

  // Who is cut off for it: with a key, that key from that machine (every connection of it); without,
  // the worker.
  chainlab::Culprit Culprit() const;
};

// Whether `a` and `b` come from other machines (above). `keys_name_machines`: the allow-list has
// more than one key, so one key on two addresses is still one party.
bool OtherMachines(const Answer& a, const Answer& b, bool keys_name_machines);

// Who may confirm an answer, as the campaign stands (docs/verification.md).
struct ConfirmRules {
  bool keys_name_machines = false;  // for OtherMachines
  // One machine confirms (scheduler.confirm_machines in force is 1): a lone machine may confirm
  // itself. False: only two machines confirm, whatever one machine's processes, keys or names.
  bool lone_machine_confirms = true;
};

struct Verdict {
  enum class Kind {
    kUndecided,      // more answers are wanted (from a machine that has not answered)
    kConfirmed,      // two other machines agree
    kSelfConfirmed,  // a lone machine agrees with itself on an undisputed answer
    kSetAside,       // kMaxAnswers answers and no decision
  };
  Kind kind = Kind::kUndecided;
  std::optional<std::size_t> agreed;     // an answer of the deciding group, if decided
  std::vector<WorkerId> agreeing;        // its workers (each once)
  std::vector<WorkerId> disagreeing;     // workers to cut off: outvoted, or contradicting themselves
  bool disputed = false;                 // two answers differ (then no lone machine may decide it)
  bool decided() const { return kind == Kind::kConfirmed || kind == Kind::kSelfConfirmed; }
};

// The verdict on an evaluation's answers (the rules above).
Verdict Decide(const std::vector<Answer>& answers, const ConfirmRules& rules = {});

// Whether two of `answers` differ (SameAnswer).
bool Disputed(const std::vector<Answer>& answers);

// The result a decided verdict applies: the agreed answer, counting the smallest CPU seconds of the
// answers that agree with it. REQUIRES: verdict.decided(), and `verdict` is Decide(answers).
EvaluationResult AgreedResult(const std::vector<Answer>& answers, const Verdict& verdict);

}  // namespace chainlab
