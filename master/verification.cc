#include "master/verification.h"

#include <algorithm>
#include <cstring>

namespace chainlab {
namespace {

void AddOnce(std::vector<std::string>& list, const std::string& worker) {
  if (std::find(list.begin(), list.end(), worker) == list.end()) list.push_back(worker);
}

}  // namespace

bool NeedsVerification(VerifyPolicy policy, const RunState& before, const EvaluationResult& first) {
  switch (policy) {
    case VerifyPolicy::kNone: return false;
    case VerifyPolicy::kAll: return true;
    case VerifyPolicy::kAdopted: break;
  }
  // What reaches the lineage: whatever changes the run, and every re-evaluation (the parent's
  // fitness from now on, which decides every later adoption).
  return before.phase == RunPhase::kReevaluate || MayChangeTheRun(before, first);
}

bool SameAnswer(const EvaluationResult& a, const EvaluationResult& b) {
  return std::memcmp(&a.fitness, &b.fitness, sizeof a.fitness) == 0 && a.success == b.success &&
         a.first_success_step == b.first_success_step && a.steps_simulated == b.steps_simulated;
}

Verdict Decide(const std::vector<Answer>& answers) {
  Verdict verdict;
  // A worker that contradicts itself is not deterministic, whatever the others say.
  for (std::size_t i = 0; i < answers.size(); ++i) {
    for (std::size_t j = i + 1; j < answers.size(); ++j) {
      if (answers[i].worker == answers[j].worker && !SameAnswer(answers[i].result, answers[j].result)) {
        AddOnce(verdict.disagreeing, answers[i].worker);
      }
    }
  }
  for (std::size_t i = 0; i < answers.size() && !verdict.agreed; ++i) {
    for (std::size_t j = i + 1; j < answers.size(); ++j) {
      const bool distinct = answers[i].worker != answers[j].worker || answers[i].alone || answers[j].alone;
      if (distinct && SameAnswer(answers[i].result, answers[j].result)) {
        verdict.agreed = i;
        break;
      }
    }
  }
  if (!verdict.agreed) return verdict;
  const EvaluationResult& agreed = answers[*verdict.agreed].result;
  for (const Answer& a : answers) {
    if (SameAnswer(a.result, agreed)) AddOnce(verdict.agreeing, a.worker);
    else AddOnce(verdict.disagreeing, a.worker);
  }
  // A worker both agreeing and contradicting itself counts as disagreeing only.
  std::erase_if(verdict.agreeing, [&](const std::string& w) {
    return std::find(verdict.disagreeing.begin(), verdict.disagreeing.end(), w) != verdict.disagreeing.end();
  });
  return verdict;
}

}  // namespace chainlab
