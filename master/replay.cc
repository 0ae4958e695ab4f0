#include "master/replay.h"

#include <cstdint>
#include <cstdio>
#include <limits>

#include "common/rng.h"
#include "master/hill_climber.h"

namespace chainlab {
namespace {

std::uint64_t EvaluationSeed(const CampaignConfig& config, int run_id, std::int64_t ordinal) {
  return DeriveSeed(config.seed, static_cast<std::uint64_t>(run_id), static_cast<std::uint64_t>(ordinal),
                    SeedPurpose::kEvaluation);
}

std::string RunName(int run_id) { return "run " + std::to_string(run_id); }

// The evaluation_ordinal column, or NULL in a schema-1 database (opened read-only, not migrated).
std::string OrdinalColumn(const Store& store) {
  return store.schema_version() >= 2 ? "evaluation_ordinal" : "NULL";
}

// Both queries below select, as columns 2 to 5: fitness, target_distance, evaluation_steps and
// evaluation_ordinal (NULL in a schema-1 row). Sets the recorded fitness, the environment and the
// ODE seed from them.
void SetRecorded(const CampaignConfig& config, int run_id, const Statement& row, ReplayTarget& target) {
  target.recorded_fitness = row.Real(2);
  target.input.target_distance = row.Real(3);
  target.input.steps = static_cast<int>(row.Int(4));
  target.exact_seed = !row.IsNull(5);
  target.input.seed = EvaluationSeed(config, run_id, target.exact_seed ? row.Int(5) : 0);
}

Result<ReplayTarget> FromLineage(Store& store, const CampaignConfig& config, const ReplaySelection& sel,
                                 ReplayTarget target) {
  // The parent after generation G: the last entry adopted at or before G (ordinal 0 at generation 0).
  Statement q = store.db().Prepare(
      "SELECT ordinal, generation, fitness, target_distance, evaluation_steps, " + OrdinalColumn(store) +
      " FROM lineage WHERE run_id = ? AND generation <= ? ORDER BY ordinal DESC LIMIT 1");
  q.Bind(1, static_cast<std::int64_t>(sel.run_id)).Bind(2, sel.generation.value_or(std::numeric_limits<std::int64_t>::max()));
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return Status::NotFound(RunName(sel.run_id) + " has no parent yet" +
                            (sel.generation ? " at generation " + std::to_string(*sel.generation) : std::string()) +
                            " (its first evaluation has not been recorded)");
  }
  const std::int64_t ordinal = q.Int(0);
  auto genome = store.LineageGenome(config, sel.run_id, ordinal);
  if (!genome.ok()) return genome.status();
  target.input.genome = std::move(genome).value();
  SetRecorded(config, sel.run_id, q, target);
  target.description = RunName(sel.run_id) + ", lineage entry " + std::to_string(ordinal) + " (adopted at generation " +
                       std::to_string(q.Int(1)) + ")";
  return target;
}

Result<ReplayTarget> FromSuccess(Store& store, const CampaignConfig& config, const ReplaySelection& sel,
                                 ReplayTarget target) {
  Statement q = store.db().Prepare(
      "SELECT seq, generation, fitness, target_distance, evaluation_steps, " + OrdinalColumn(store) +
      ", genome FROM successes WHERE run_id = ? " +
      (*sel.success < 0 ? "ORDER BY seq DESC LIMIT 1" : "AND seq = ?"));
  q.Bind(1, static_cast<std::int64_t>(sel.run_id));
  if (*sel.success >= 0) q.Bind(2, static_cast<std::int64_t>(*sel.success));
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return Status::NotFound(RunName(sel.run_id) + " has " +
                            (*sel.success < 0 ? "no success yet" : "no success " + std::to_string(*sel.success)));
  }
  auto genome = GenomeFromBlob(q.Blob(6), target.input.genome.shape());
  if (!genome.ok()) return Status::InvalidArgument(RunName(sel.run_id) + ", success " + std::to_string(q.Int(0)) +
                                                   ": " + genome.status().message());
  target.input.genome = std::move(genome).value();
  SetRecorded(config, sel.run_id, q, target);
  char distance[32];
  std::snprintf(distance, sizeof distance, "%.2f", q.Real(3));
  target.description = RunName(sel.run_id) + ", success " + std::to_string(q.Int(0)) + " (at " + distance +
                       " m, generation " + std::to_string(q.Int(1)) + ")";
  return target;
}

}  // namespace

Result<ReplayTarget> FindReplayTarget(Store& store, const CampaignConfig& config, const ReplaySelection& sel) {
  if (sel.run_id < 0 || sel.run_id >= config.total_runs()) {
    return Status::InvalidArgument("no run " + std::to_string(sel.run_id) + ": the campaign has runs 0 to " +
                                   std::to_string(config.total_runs() - 1));
  }
  if (sel.generation && sel.success) return Status::InvalidArgument("give a generation or a success, not both");
  if (sel.generation && *sel.generation < 0) return Status::InvalidArgument("the generation must be >= 0");
  if (sel.success && *sel.success < -1) return Status::InvalidArgument("the success number must be >= 0, or -1 for the last");
  const RunState run = InitialRunState(config, sel.run_id);
  ReplayTarget target;
  target.input.morphology = run.morphology;
  target.input.rules = config.rules;
  target.input.genome = run.parent;  // the right shape; replaced below
  return sel.success ? FromSuccess(store, config, sel, std::move(target))
                     : FromLineage(store, config, sel, std::move(target));
}

}  // namespace chainlab
