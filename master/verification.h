// Verification of what reaches the lineage (docs/verification.md): a result that would change a run
// is applied only once two workers agree on it bit for bit. Evaluations are deterministic, so an
// honest worker always gives the answer any other honest worker gives; a broken or lying one shows
// itself by disagreeing with the agreed answer.
//
//   verify = "none"     results are applied as they come (after the result rules)
//            "adopted"  the default: every result that reaches the lineage is confirmed first: the
//                       initial parent, re-evaluations, and every child that would be adopted or
//                       that claims a success (a child rejected on its own word is not)
//            "all"      every result is confirmed (twice the evaluations)
//
// Answers come from different workers (the scheduler picks the most different one connected:
// another host, then another `chainlab worker`, then another evaluator process). Two agreeing
// answers from different workers decide; every worker whose answer differs from the agreed one
// disagreed (and is cut off). With only one evaluator connected its own second answer is taken as
// the confirmation (it catches a flaky machine, not a bad build): the scheduler marks such an answer
// `alone`.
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

namespace chainlab {

// The most answers one evaluation may collect without two agreeing; then the campaign stops with an
// error (the evaluation does not reproduce on these machines).
inline constexpr std::size_t kMaxAnswers = 4;

// Whether `first`, the first answer for the next evaluation of a run in state `before`, must be
// confirmed before it is applied under `policy` (above). Also used ahead of time (for evaluations
// predicted after the next one) with the state the window says they will be applied to: then it may
// be wrong either way, and is decided again when the result reaches the head of the run.
bool NeedsVerification(VerifyPolicy policy, const RunState& before, const EvaluationResult& first);

// Bit-identical in what the run's decisions read: fitness, success, first success step, steps.
bool SameAnswer(const EvaluationResult& a, const EvaluationResult& b);

struct Answer {
  std::string worker;  // the worker id that computed it
  EvaluationResult result;
  bool alone = false;  // asked of the same worker again: no other was connected
};

struct Verdict {
  std::optional<std::size_t> agreed;     // an answer of the deciding group, if there is one
  std::vector<std::string> agreeing;     // its workers (each once)
  std::vector<std::string> disagreeing;  // workers whose answer differs from it (each once), or whose
                                         // own answers differ from each other
};

// Two answers that are the same and come from different workers, or one of them `alone`, decide.
Verdict Decide(const std::vector<Answer>& answers);

}  // namespace chainlab
