// The store's reads for the commands: the status summary, what replay re-evaluates, and lineage
// genomes rebuilt from their checkpoints (store.h).
#include <limits>

#include "common/run_seeds.h"
#include "store/store.h"

namespace chainlab {
namespace {

// The evaluation_ordinal column, or NULL in a schema-1 database (opened read-only, not migrated).
std::string OrdinalColumn(int schema_version) { return schema_version >= 2 ? "evaluation_ordinal" : "NULL"; }

// Columns 0 to 5 of both controller queries: number, generation, fitness, target_distance,
// evaluation_steps and evaluation_ordinal (NULL in a schema-1 row).
RecordedController FromRow(const Statement& row) {
  RecordedController c;
  c.number = row.Int(0);
  c.generation = row.Int(1);
  c.fitness = row.Real(2);
  c.target_distance = row.Real(3);
  c.evaluation_steps = static_cast<int>(row.Int(4));
  if (!row.IsNull(5)) c.evaluation_ordinal = row.Int(5);
  return c;
}

}  // namespace

Result<std::vector<TrialSummary>> Store::TrialSummaries() {
  const std::string variant = schema_version_ >= 6 ? "variant" : "0";  // (one variant before schema 6)
  Statement q = db_.Prepare(
      "SELECT regime, morphology, trial, initial_distance, count(*), sum(status = 'done'), max(target_distance), "
      "avg(target_distance), sum(successes), sum(evaluations), sum(steps_spent), sum(cpu_seconds_spent), " +
      variant + " AS v FROM run_state GROUP BY regime, trial, v ORDER BY regime, trial, v");
  if (!q.ok()) return q.error();
  std::vector<TrialSummary> trials;
  while (q.Step()) {
    TrialSummary t;
    t.regime = static_cast<int>(q.Int(0));
    t.morphology = q.Text(1);
    t.trial = static_cast<int>(q.Int(2));
    t.initial_distance = q.Real(3);
    t.runs = q.Int(4);
    t.done = q.Int(5);
    t.best_distance = q.Real(6);
    t.mean_distance = q.Real(7);
    t.successes = q.Int(8);
    t.evaluations = q.Int(9);
    t.steps = q.Int(10);
    t.cpu_seconds = q.Real(11);
    t.variant = static_cast<int>(q.Int(12));
    trials.push_back(std::move(t));
  }
  if (!q.error().ok()) return q.error();
  return trials;
}

Result<SpeculationStats> Store::SpeculationTotals() {
  SpeculationStats total;
  if (schema_version_ < 3) return total;
  Statement q = db_.Prepare(
      "SELECT total(speculative_dispatched), total(speculative_applied), total(speculative_wasted), "
      "total(wasted_steps), total(wasted_cpu_seconds) FROM runs");
  if (!q.ok()) return q.error();
  if (!q.Step()) return q.error();
  total = {static_cast<std::int64_t>(q.Real(0)), static_cast<std::int64_t>(q.Real(1)),
           static_cast<std::int64_t>(q.Real(2)), static_cast<std::int64_t>(q.Real(3)), q.Real(4)};
  return total;
}

Result<std::optional<RecordedController>> Store::ParentAfterGeneration(const CampaignConfig& config, int run_id,
                                                                       std::optional<std::int64_t> generation) {
  // The parent after generation G: the last entry adopted at or before G (ordinal 0 at generation 0).
  Statement q = db_.Prepare("SELECT ordinal, generation, fitness, target_distance, evaluation_steps, " +
                            OrdinalColumn(schema_version_) +
                            " FROM lineage WHERE run_id = :run_id AND generation <= :generation "
                            "ORDER BY ordinal DESC LIMIT 1");
  q.Bind(":run_id", run_id).Bind(":generation", generation.value_or(std::numeric_limits<std::int64_t>::max()));
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return std::optional<RecordedController>();
  }
  RecordedController c = FromRow(q);
  auto genome = LineageGenome(config, run_id, c.number);
  if (!genome.ok()) return genome.status();
  c.genome = std::move(genome).value();
  return std::optional<RecordedController>(std::move(c));
}

Result<std::optional<RecordedController>> Store::Success(const CampaignConfig& config, int run_id, int seq) {
  Statement q = db_.Prepare("SELECT seq, generation, fitness, target_distance, evaluation_steps, " +
                            OrdinalColumn(schema_version_) + ", genome FROM successes WHERE run_id = :run_id " +
                            (seq < 0 ? "ORDER BY seq DESC LIMIT 1" : "AND seq = :seq"));
  q.Bind(":run_id", run_id);
  if (seq >= 0) q.Bind(":seq", seq);
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return std::optional<RecordedController>();
  }
  RecordedController c = FromRow(q);
  auto genome = GenomeFromBlob(q.Blob(6), InitialRunState(config, run_id).parent.shape());
  if (!genome.ok()) {
    return Status::InvalidArgument("run " + std::to_string(run_id) + ", success " + std::to_string(c.number) + ": " +
                                   genome.status().message());
  }
  c.genome = std::move(genome).value();
  return std::optional<RecordedController>(std::move(c));
}

Result<Genome> Store::LineageGenome(const CampaignConfig& config, int run_id, std::int64_t ordinal) {
  Statement checkpoint = db_.Prepare(
      "SELECT ordinal, genome FROM lineage WHERE run_id = :run_id AND ordinal <= :ordinal AND genome IS NOT NULL "
      "ORDER BY ordinal DESC LIMIT 1");
  checkpoint.Bind(":run_id", run_id).Bind(":ordinal", ordinal);
  if (!checkpoint.Step()) {
    if (!checkpoint.error().ok()) return checkpoint.error();
    return Status::NotFound("run " + std::to_string(run_id) + " has no lineage entry " + std::to_string(ordinal));
  }
  const RunState initial = InitialRunState(config, run_id);
  const CampaignConfig variant = VariantConfig(config, initial.variant);  // its mutation's ranges and rate
  auto genome = GenomeFromBlob(checkpoint.Blob(1), initial.parent.shape());
  if (!genome.ok()) return genome.status();
  Genome current = std::move(genome).value();
  Statement steps = db_.Prepare(
      "SELECT ordinal, generation FROM lineage WHERE run_id = :run_id AND ordinal > :from AND ordinal <= :to "
      "ORDER BY ordinal");
  steps.Bind(":run_id", run_id).Bind(":from", checkpoint.Int(0)).Bind(":to", ordinal);
  std::int64_t reached = checkpoint.Int(0);
  while (steps.Step()) {
    // Entry k was the child of generation g: the mutation of entry k-1 that generation drew.
    current =
        ChildOfGeneration(variant.seed, initial.seed_key(), steps.Int(1), current, variant.rules.ranges,
                          variant.expected_replacements)
            .child;
    reached = steps.Int(0);
  }
  if (!steps.error().ok()) return steps.error();
  if (reached != ordinal) {
    return Status::NotFound("run " + std::to_string(run_id) + " has no lineage entry " + std::to_string(ordinal));
  }
  return current;
}

}  // namespace chainlab
