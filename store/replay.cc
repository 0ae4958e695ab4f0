#include "store/replay.h"

#include <cstdint>
#include <cstdio>

#include "campaign/hill_climber.h"
#include "common/run_seeds.h"

namespace chainlab {
namespace {

std::string RunName(int run_id) { return "run " + std::to_string(run_id); }

// The recorded environment, ODE seed and controller of `c` into `target`.
void SetRecorded(const CampaignConfig& config, int run_id, RecordedController c, ReplayTarget& target) {
  target.recorded_fitness = c.fitness;
  target.input.target_distance = c.target_distance;
  target.input.steps = c.evaluation_steps;
  target.exact_seed = c.evaluation_ordinal.has_value();
  target.input.seed = EvaluationSeed(config.seed, InitialRunState(config, run_id).seed_key(), c.evaluation_ordinal.value_or(0));
  target.input.genome = std::move(c.genome);
}

}  // namespace

Result<ReplayTarget> FindReplayTarget(Store& store, const CampaignConfig& config, const ReplaySelection& sel) {
  if (sel.run_id < 0 || sel.run_id >= config.total_runs()) {
    return Status::InvalidArgument("no run " + std::to_string(sel.run_id) + ": the campaign has runs 0 to " +
                                   std::to_string(config.total_runs() - 1));
  }
  if (sel.generation && sel.success) return Status::InvalidArgument("give a generation or a success, not both");
  if (sel.generation && *sel.generation < 0) return Status::InvalidArgument("the generation must be >= 0");
  if (sel.success && *sel.success < -1)
    return Status::InvalidArgument("the success number must be >= 0, or -1 for the last");
  ReplayTarget target;
  const RunState run = InitialRunState(config, sel.run_id);
  const CampaignConfig variant = VariantConfig(config, run.variant);  // the run's rules and model
  target.input.morphology = run.morphology;
  target.input.rules = variant.rules;
  target.input.model = variant.model;
  if (sel.success) {
    auto found = store.Success(config, sel.run_id, *sel.success);
    if (!found.ok()) return found.status();
    if (!found.value()) {
      return Status::NotFound(RunName(sel.run_id) + " has " +
                              (*sel.success < 0 ? "no success yet" : "no success " + std::to_string(*sel.success)));
    }
    const RecordedController& c = *found.value();
    char distance[32];
    std::snprintf(distance, sizeof distance, "%.2f", c.target_distance);
    target.description = RunName(sel.run_id) + ", success " + std::to_string(c.number) + " (at " + distance +
                         " m, generation " + std::to_string(c.generation) + ")";
    SetRecorded(config, sel.run_id, std::move(*found.value()), target);
    return target;
  }
  auto found = store.ParentAfterGeneration(config, sel.run_id, sel.generation);
  if (!found.ok()) return found.status();
  if (!found.value()) {
    return Status::NotFound(RunName(sel.run_id) + " has no parent yet" +
                            (sel.generation ? " at generation " + std::to_string(*sel.generation) : std::string()) +
                            " (its first evaluation has not been recorded)");
  }
  const RecordedController& c = *found.value();
  target.description = RunName(sel.run_id) + ", lineage entry " + std::to_string(c.number) +
                       " (adopted at generation " + std::to_string(c.generation) + ")";
  SetRecorded(config, sel.run_id, std::move(*found.value()), target);
  return target;
}

}  // namespace chainlab
