// One run's hill climber and scaffold: the paper's Fig. 2 as the rulings read it, as an explicit
// state machine with one transition function. No I/O and no clocks: the scheduler asks a run for
// its next evaluation (NextEvaluation), sends it to a worker, and hands the result back (Apply),
// which returns what happened so that the store can record it.
//
//   kInitial  --result-->  (harden while the parent succeeds) --> kChild
//   kChild    --result-->  adopt if child >= parent; then Failure()? ease + kReevaluate
//                          : parent succeeded? harden + kReevaluate : kChild
//   kReevaluate --result--> parent fitness replaced; succeeded? harden + kReevaluate : kChild
//   any phase: budget spent before the next evaluation --> kDone
//
// All randomness is derived from (campaign seed, run, generation) as common/run_seeds.h says: the
// initial parent, the child of generation g, and ODE's seed of the run's n-th evaluation. So a run's lineage depends
// only on the config and the seed: not on which worker evaluates what, nor when, nor how often the master was
// interrupted (its state is committed between transitions).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "campaign/campaign_config.h"
#include "common/evaluation.h"
#include "common/genome.h"
#include "common/run_seeds.h"
#include "common/status.h"

namespace chainlab {

enum class RunPhase { kInitial = 0, kChild = 1, kReevaluate = 2, kDone = 3 };
std::string_view RunPhaseName(RunPhase phase);  // "initial", "child", "reevaluate", "done"
// The phase RunPhaseName names; an error for any other text.
Result<RunPhase> ParseRunPhase(std::string_view name);

// Speculative evaluation's accounting for one run (docs/speculation.md).
struct SpeculationStats {
  std::int64_t dispatched = 0;    // speculative evaluations sent to workers
  std::int64_t applied = 0;       // of those, applied in order (the sequential climber made them)
  std::int64_t wasted = 0;        // of those, discarded (an earlier result changed the run, or the budget ended)
  std::int64_t wasted_steps = 0;  // simulated steps of the discarded ones whose results came back
  double wasted_cpu_seconds = 0;  // their CPU seconds (not counted in cpu_seconds_spent)
};

// Everything a run is: what the store keeps in the runs table.
struct RunState {
  int run_id = 0;  // 0-based index over the campaign: regime, then trial, then variant, then run (RunId)
  Morphology morphology = Morphology::kQuadruped;
  int regime = 0;                   // index into config.regimes
  int trial = 0;                    // index into config.initial_distances
  int variant = 0;                  // index into config.variants (0 without variants)
  int index = 0;                    // run within its trial and variant
  double initial_distance = 0;      // the trial's initial target distance, m
  std::uint64_t campaign_seed = 0;  // every draw of the run derives from (campaign_seed, seed_key(), ...)
  RunPhase phase = RunPhase::kInitial;
  Genome parent{GenomeShape{}};
  double parent_fitness = 0;
  double target_distance = 0;  // m
  int evaluation_steps = 0;
  std::int64_t generation = 0;      // children evaluated so far
  int generations_since_event = 0;  // since the last success or easing (Failure() at 100)
  std::int64_t evaluations = 0;     // evaluations of any kind so far (initial, child, re-)
  std::int64_t steps_spent = 0;     // simulated steps over all evaluations
  double cpu_seconds_spent = 0;     // CPU seconds the workers reported
  std::int64_t lineage_length = 0;  // parents adopted so far, initial included
  int successes = 0;
  int easings = 0;
  SpeculationStats speculation;  // the scheduler's, not the climber's: no decision reads it
  // For a run done by its budget: the phase it was in, which a larger budget continues from
  // (FinishRun); kInitial otherwise.
  RunPhase resume_phase = RunPhase::kInitial;

  // The key its draws derive from (common/run_seeds.h): its place, not its id, so that it keeps its
  // draws whatever the campaign's number of runs; not its variant, so that the runs at one place of
  // every variant draw the same numbers (their differences are the variants').
  std::uint64_t seed_key() const { return RunSeedKey(regime, trial, index); }
};

// Marks the run done because its budget is spent, keeping in resume_phase the phase it was in, so
// that the campaign grown to a larger budget continues it exactly where it stopped.
void FinishRun(RunState& s);

// The initial state of run `run_id` of `config` (before its first evaluation), in its variant's
// scaffold. REQUIRES: 0 <= run_id < config.total_runs().
//
// The functions below take the run's variant's config (VariantConfig(config, state.variant)): its
// rules, scaffold and model are the run's.
RunState InitialRunState(const CampaignConfig& config, int run_id);

// What a run needs evaluated next. `replacements` is set for a child.
struct PendingEvaluation {
  std::int64_t ordinal = 0;  // the run's evaluation number (RunState::evaluations at dispatch)
  Genome genome{GenomeShape{}};
  double target_distance = 0;
  int steps = 0;
  std::uint64_t seed = 0;  // ODE's seed
  std::array<int, kGeneGroupCount> replacements{};
};

// The evaluation the run needs next; nullopt if the run is done (or its budget is spent: then the
// state moves to kDone). Deterministic in (config, state).
std::optional<PendingEvaluation> NextEvaluation(const CampaignConfig& config, RunState& state);

// The evaluation the run makes `ahead` (>= 1) evaluations after its next one if nothing before it
// changes the run (ChangesTheRun): a child of the current parent, in the current environment, with
// the ODE seed of evaluation evaluations + ahead, exactly what NextEvaluation will return then. From
// kChild that is the child of generation generation + 1 + ahead (every child before rejected); from
// kReevaluate, the child of generation generation + ahead (the re-evaluation did not succeed, every
// child after it rejected). nullopt when that cannot be predicted: the initial parent is not known
// yet, or a Failure() comes first (the failure_generations-th child since the last event eases:
// never predicted across).
std::optional<PendingEvaluation> PredictedEvaluation(const CampaignConfig& config, const RunState& state, int ahead);

// The evaluation function's input for `pending`, a run's next evaluation.
EvaluationInput InputFor(const CampaignConfig& config, const RunState& state, const PendingEvaluation& pending);

// What one result did to the run.
struct LineageEntry {  // a parent adopted
  std::int64_t generation;
  double fitness;
  double target_distance;
  int evaluation_steps;
  std::array<int, kGeneGroupCount> replacements;
  std::int64_t steps_spent;
  double cpu_seconds_spent;
  std::int64_t ordinal;  // lineage_length - 1 at adoption: 0 for the initial parent
};
struct ScaffoldEvent {
  enum Kind { kHarden, kEase } kind;
  std::int64_t generation;
  double distance_before, distance_after;
  int steps_before, steps_after;
  double parent_fitness;
};
struct SuccessEntry {
  std::int64_t generation;
  double target_distance;  // the distance at which the parent succeeded
  int evaluation_steps;
  double fitness;
  int first_success_step;
  Genome genome{GenomeShape{}};
};
struct Transition {
  std::optional<LineageEntry> adopted;
  std::vector<ScaffoldEvent> scaffold;
  std::optional<SuccessEntry> success;
  bool reevaluated = false;  // the result was a re-evaluation of the parent
};

// Applies the result of `pending` (which NextEvaluation produced from this state) to the run.
Transition Apply(const CampaignConfig& config, RunState& state, const PendingEvaluation& pending,
                 const EvaluationResult& result);

// True if the transition changed what later evaluations are given (an adoption: another parent; a
// scaffold event: another environment; a success, which hardens): every prediction made before it
// is void. A rejected child changes only counters (evaluations, generation, steps, CPU), and a
// re-evaluation that does not succeed only the parent's recorded fitness, which decides later
// adoptions but is no part of any evaluation's input: predictions made before them still hold.
bool ChangesTheRun(const Transition& transition);

// True if `result`, applied to `state` next, would change the run (ChangesTheRun): the initial
// parent; a child as fit as the parent (adopted) or claiming a success; a re-evaluation that
// succeeds. (A Failure() is known in advance and not judged here.)
bool MayChangeTheRun(const RunState& state, const EvaluationResult& result);

// True once the run's budget is spent (steps or CPU seconds, per the config).
bool BudgetSpent(const CampaignConfig& config, const RunState& state);

}  // namespace chainlab
