#include "campaign/hill_climber.h"

#include "common/run_seeds.h"

namespace chainlab {
namespace {

// Harden: record the success at the current distance, move the target, reset the failure count,
// and re-evaluate the parent there.
void Harden(const CampaignConfig& config, RunState& s, const EvaluationResult& result, Transition& t) {
  t.success = SuccessEntry{s.generation,   s.target_distance,         s.evaluation_steps,
                           result.fitness, result.first_success_step, s.parent};
  const double before = s.target_distance;
  s.target_distance = before + config.scaffold.harden_distance;
  t.scaffold.push_back({ScaffoldEvent::kHarden, s.generation, before, s.target_distance, s.evaluation_steps,
                        s.evaluation_steps, s.parent_fitness});
  s.generations_since_event = 0;
  ++s.successes;
  s.phase = RunPhase::kReevaluate;
}

// Ease: lengthen the evaluation, reset the failure count, and re-evaluate the parent.
void Ease(const CampaignConfig& config, RunState& s, Transition& t) {
  const int before = s.evaluation_steps;
  s.evaluation_steps = before + config.scaffold.ease_steps;
  t.scaffold.push_back({ScaffoldEvent::kEase, s.generation, s.target_distance, s.target_distance, before,
                        s.evaluation_steps, s.parent_fitness});
  s.generations_since_event = 0;
  ++s.easings;
  s.phase = RunPhase::kReevaluate;
}

// The environment and ODE seed of the run's evaluation `ahead` evaluations after its next one, in the
// run's current environment (the genome is the caller's).
PendingEvaluation EvaluationAhead(const CampaignConfig& config, const RunState& s, int ahead) {
  PendingEvaluation p;
  p.ordinal = s.evaluations + ahead;
  p.target_distance = s.target_distance;
  p.steps = s.evaluation_steps;
  p.seed = EvaluationSeed(config.seed, s.seed_key(), p.ordinal);
  return p;
}

// The evaluation `ahead` evaluations after the next one when it is child number `child` (1-based)
// of the current parent from now on: the child of generation generation + child.
PendingEvaluation ChildAhead(const CampaignConfig& config, const RunState& s, int ahead, int child) {
  PendingEvaluation p = EvaluationAhead(config, s, ahead);
  Mutation m = ChildOfGeneration(config.seed, s.seed_key(), s.generation + child, s.parent, config.rules.ranges,
                                 config.expected_replacements);
  p.genome = std::move(m.child);
  p.replacements = m.replacements;
  return p;
}

LineageEntry Adopt(RunState& s, const PendingEvaluation& pending, double fitness) {
  s.parent = pending.genome;
  s.parent_fitness = fitness;
  ++s.lineage_length;
  return LineageEntry{s.generation,         fitness,       s.target_distance,   s.evaluation_steps,
                      pending.replacements, s.steps_spent, s.cpu_seconds_spent, s.lineage_length - 1};
}

}  // namespace

std::string_view RunPhaseName(RunPhase phase) {
  switch (phase) {
    case RunPhase::kInitial: return "initial";
    case RunPhase::kChild: return "child";
    case RunPhase::kReevaluate: return "reevaluate";
    case RunPhase::kDone: return "done";
  }
  return "?";
}

Result<RunPhase> ParseRunPhase(std::string_view name) {
  for (RunPhase phase : {RunPhase::kInitial, RunPhase::kChild, RunPhase::kReevaluate, RunPhase::kDone}) {
    if (name == RunPhaseName(phase)) return phase;
  }
  return Status::InvalidArgument("unknown run status '" + std::string(name) +
                                 "' (expected initial, child, reevaluate or done)");
}

RunState InitialRunState(const CampaignConfig& config, int run_id) {
  RunState s;
  s.run_id = run_id;
  s.index = run_id % config.runs_per_trial;
  s.variant = (run_id / config.runs_per_trial) % config.variant_count();
  s.trial = (run_id / (config.runs_per_trial * config.variant_count())) % config.trials();
  s.regime = run_id / (config.runs_per_trial * config.variant_count() * config.trials());
  s.morphology = config.regimes[s.regime];
  s.parent = Genome(GenomeShape::For(s.morphology, config.rules.layout));
  s.initial_distance = config.initial_distances[s.trial];
  s.target_distance = s.initial_distance;
  s.campaign_seed = config.seed;
  s.evaluation_steps = config.variants.empty() ? config.scaffold.initial_steps
                                               : VariantConfig(config, s.variant).scaffold.initial_steps;
  return s;
}

void FinishRun(RunState& s) {
  if (s.phase == RunPhase::kDone) return;
  s.resume_phase = s.phase;
  s.phase = RunPhase::kDone;
}

bool BudgetSpent(const CampaignConfig& config, const RunState& s) {
  return config.budget_unit == BudgetUnit::kSteps ? static_cast<double>(s.steps_spent) >= config.budget_per_run
                                                  : s.cpu_seconds_spent >= config.budget_per_run;
}

std::optional<PendingEvaluation> NextEvaluation(const CampaignConfig& config, RunState& s) {
  if (s.phase == RunPhase::kDone) return std::nullopt;
  if (BudgetSpent(config, s)) {
    FinishRun(s);
    return std::nullopt;
  }
  switch (s.phase) {
    case RunPhase::kInitial: {
      PendingEvaluation p = EvaluationAhead(config, s, 0);
      p.genome = InitialParent(config.seed, s.seed_key(), GenomeShape::For(s.morphology, config.rules.layout),
                               config.rules.ranges);
      return p;
    }
    case RunPhase::kChild: return ChildAhead(config, s, 0, 1);
    case RunPhase::kReevaluate: {
      PendingEvaluation p = EvaluationAhead(config, s, 0);
      p.genome = s.parent;
      return p;
    }
    case RunPhase::kDone: break;
  }
  return std::nullopt;
}

std::optional<PendingEvaluation> PredictedEvaluation(const CampaignConfig& config, const RunState& s, int ahead) {
  if (ahead < 1) return std::nullopt;
  // The children of the current parent from now on: after the next evaluation if it is a child,
  // after the re-evaluation if it is one (then the first child is `ahead` 1).
  int child = 0;
  if (s.phase == RunPhase::kChild) child = ahead + 1;
  else if (s.phase == RunPhase::kReevaluate) child = ahead;
  else return std::nullopt;  // the initial parent is not known yet
  // The children before this one must all be rejected without the Failure() that comes with the
  // failure_generations-th child since the last event (it eases: a scaffold event).
  if (s.generations_since_event + child - 1 >= config.scaffold.failure_generations) return std::nullopt;
  return ChildAhead(config, s, ahead, child);
}

bool ChangesTheRun(const Transition& t) {
  return t.adopted.has_value() || !t.scaffold.empty() || t.success.has_value();
}

bool MayChangeTheRun(const RunState& s, const EvaluationResult& result) {
  switch (s.phase) {
    case RunPhase::kInitial: return true;
    case RunPhase::kChild: return result.success || result.fitness >= s.parent_fitness;
    case RunPhase::kReevaluate: return result.success;
    case RunPhase::kDone: return false;
  }
  return true;
}

EvaluationInput InputFor(const CampaignConfig& config, const RunState& s, const PendingEvaluation& pending) {
  EvaluationInput input;
  input.morphology = s.morphology;
  input.genome = pending.genome;
  input.target_distance = pending.target_distance;
  input.steps = pending.steps;
  input.seed = pending.seed;
  input.rules = config.rules;
  input.model = config.model;
  return input;
}

Transition Apply(const CampaignConfig& config, RunState& s, const PendingEvaluation& pending,
                 const EvaluationResult& result) {
  Transition t;
  ++s.evaluations;
  s.steps_spent += result.steps_simulated;
  s.cpu_seconds_spent += result.cpu_seconds;
  switch (s.phase) {
    case RunPhase::kInitial:
      t.adopted = Adopt(s, pending, result.fitness);
      if (result.success) Harden(config, s, result, t);
      else s.phase = RunPhase::kChild;
      break;
    case RunPhase::kChild: {
      ++s.generation;
      ++s.generations_since_event;
      const bool adopted = result.fitness >= s.parent_fitness;
      if (adopted) t.adopted = Adopt(s, pending, result.fitness);
      if (s.generations_since_event >= config.scaffold.failure_generations) {
        Ease(config, s, t);  // Failure(): then the re-evaluated parent may succeed and harden
      } else if (adopted && result.success) {
        Harden(config, s, result, t);
      } else {
        s.phase = RunPhase::kChild;
      }
      break;
    }
    case RunPhase::kReevaluate:
      t.reevaluated = true;
      s.parent_fitness = result.fitness;
      if (result.success) Harden(config, s, result, t);
      else s.phase = RunPhase::kChild;
      break;
    case RunPhase::kDone: break;
  }
  return t;
}

}  // namespace chainlab
