#include "master/verification.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "common/rng.h"

namespace chainlab {
namespace {

void AddOnce(std::vector<WorkerId>& list, const WorkerId& worker) {
  if (std::find(list.begin(), list.end(), worker) == list.end()) list.push_back(worker);
}

Machine MachineOf(const Answer& a) { return a.machine.empty() ? Machine("worker " + a.worker.str()) : a.machine; }

}  // namespace

bool NeedsVerification(VerifyPolicy policy, const RunState& before, const EvaluationResult& first, bool sampled) {
  switch (policy) {
    case VerifyPolicy::kNone: return false;
    case VerifyPolicy::kAll: return true;
    case VerifyPolicy::kAdopted: break;
  }
  // What reaches the lineage: whatever changes the run, and every re-evaluation (the parent's
  // fitness from now on, which decides every later adoption); and what the spot check picked.
  return sampled || before.phase == RunPhase::kReevaluate || MayChangeTheRun(before, first);
}

bool SpotChecked(std::uint64_t seed, std::uint64_t evaluation_id, double fraction) {
  if (fraction <= 0) return false;
  const std::uint64_t draw = DeriveSeed(seed, evaluation_id, 0, SeedPurpose::kSpotCheck);
  return static_cast<double>(draw >> 11) * 0x1.0p-53 < fraction;
}

bool SameAnswer(const EvaluationResult& a, const EvaluationResult& b) {
  return std::memcmp(&a.fitness, &b.fitness, sizeof a.fitness) == 0 && a.success == b.success &&
         a.first_success_step == b.first_success_step && a.steps_simulated == b.steps_simulated;
}

Culprit Answer::Culprit() const {
  return key.empty() ? chainlab::Culprit("worker " + worker.str())
                     : chainlab::Culprit(key.str() + "@" + MachineOf(*this).str());
}

bool OtherMachines(const Answer& a, const Answer& b, bool keys_name_machines) {
  if (MachineOf(a) == MachineOf(b)) return false;
  return !keys_name_machines || a.key.empty() || b.key.empty() || a.key != b.key;
}

bool Disputed(const std::vector<Answer>& answers) {
  return std::any_of(answers.begin(), answers.end(),
                     [&](const Answer& a) { return !SameAnswer(a.result, answers.front().result); });
}

EvaluationResult AgreedResult(const std::vector<Answer>& answers, const Verdict& verdict) {
  EvaluationResult result = answers[*verdict.agreed].result;
  for (const Answer& a : answers) {
    if (SameAnswer(a.result, result)) result.cpu_seconds = std::min(result.cpu_seconds, a.result.cpu_seconds);
  }
  return result;
}

Verdict Decide(const std::vector<Answer>& answers, const ConfirmRules& rules) {
  const bool keys_name_machines = rules.keys_name_machines;
  Verdict verdict;
  // A worker (a key from a machine) that contradicts itself is not deterministic, whatever the
  // others say: it is cut off, and its answers count for nothing.
  verdict.disputed = Disputed(answers);
  std::set<Culprit> contradicting;
  for (std::size_t i = 0; i < answers.size(); ++i) {
    for (std::size_t j = i + 1; j < answers.size(); ++j) {
      if (answers[i].Culprit() == answers[j].Culprit() && !SameAnswer(answers[i].result, answers[j].result)) {
        contradicting.insert(answers[i].Culprit());
      }
    }
  }
  std::vector<std::size_t> live;
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (contradicting.count(answers[i].Culprit())) AddOnce(verdict.disagreeing, answers[i].worker);
    else live.push_back(i);
  }
  // The distinct answers (by their first index), and which of them two other machines agree on.
  std::vector<std::size_t> values, confirmed;
  for (std::size_t i : live) {
    const bool known = std::any_of(values.begin(), values.end(),
                                   [&](std::size_t v) { return SameAnswer(answers[v].result, answers[i].result); });
    if (!known) values.push_back(i);
  }
  for (std::size_t v : values) {
    bool agreed = false;
    for (std::size_t i : live) {
      for (std::size_t j : live) {
        agreed = agreed || (i < j && SameAnswer(answers[i].result, answers[v].result) &&
                            SameAnswer(answers[j].result, answers[v].result) &&
                            OtherMachines(answers[i], answers[j], keys_name_machines));
      }
    }
    if (agreed) confirmed.push_back(v);
  }
  const bool lone = std::any_of(live.begin(), live.end(), [&](std::size_t i) { return answers[i].lone; });
  bool one_machine = true;
  for (std::size_t i : live) {
    for (std::size_t j : live) one_machine = one_machine && !OtherMachines(answers[i], answers[j], keys_name_machines);
  }
  if (confirmed.size() == 1) {
    verdict.kind = Verdict::Kind::kConfirmed;
    verdict.agreed = confirmed.front();
  } else if (rules.lone_machine_confirms && confirmed.empty() && lone && one_machine && contradicting.empty() &&
             live.size() >= 2) {
    if (values.size() == 1) {  // undisputed: the lone machine confirms itself
      verdict.kind = Verdict::Kind::kSelfConfirmed;
      verdict.agreed = values.front();
    } else {  // its processes disagree: two of them against each single other one decide
      std::optional<std::size_t> majority;
      bool singles = true;
      for (std::size_t v : values) {
        std::set<Culprit> culprits;
        for (std::size_t i : live) {
          if (SameAnswer(answers[i].result, answers[v].result)) culprits.insert(answers[i].Culprit());
        }
        if (culprits.size() >= 2) {
          singles = singles && !majority;
          majority = v;
        }
      }
      if (majority && singles) {
        verdict.kind = Verdict::Kind::kSelfConfirmed;
        verdict.agreed = majority;
      }
    }
  }
  if (verdict.decided()) {
    const EvaluationResult& agreed = answers[*verdict.agreed].result;
    for (std::size_t i : live) {
      if (SameAnswer(answers[i].result, agreed)) AddOnce(verdict.agreeing, answers[i].worker);
      else AddOnce(verdict.disagreeing, answers[i].worker);
    }
    // A worker id both agreeing and contradicting itself counts as disagreeing only.
    std::erase_if(verdict.agreeing, [&](const WorkerId& w) {
      return std::find(verdict.disagreeing.begin(), verdict.disagreeing.end(), w) != verdict.disagreeing.end();
    });
  } else if (answers.size() >= kMaxAnswers) {
    verdict.kind = Verdict::Kind::kSetAside;
  }
  return verdict;
}

}  // namespace chainlab
