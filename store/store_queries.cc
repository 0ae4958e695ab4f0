// The store's reads for the commands: the status summary, what replay re-evaluates, and lineage
// genomes rebuilt from their checkpoints (store.h).
#include <limits>

#include "common/run_seeds.h"
#include "store/store.h"

namespace chainlab {
namespace {

// The columns RecordedControllerFrom reads of a lineage or successes row: the entry's `number` (its
// ordinal or seq: `number_column`), generation, fitness, target_distance, evaluation_steps and
// evaluation_ordinal (NULL in a schema-1 database, opened read-only, not migrated).
std::string RecordedControllerColumns(std::string_view number_column, int schema_version) {
  return std::string(number_column) + " AS number, generation, fitness, target_distance, evaluation_steps, " +
         (schema_version >= 2 ? "evaluation_ordinal" : "NULL AS evaluation_ordinal");
}

// A lineage or successes row (RecordedControllerColumns), without its genome.
RecordedController RecordedControllerFrom(const Statement& row) {
  RecordedController c;
  c.number = row.Int("number");
  c.generation = row.Int("generation");
  c.fitness = row.Real("fitness");
  c.target_distance = row.Real("target_distance");
  c.evaluation_steps = static_cast<int>(row.Int("evaluation_steps"));
  if (!row.IsNull("evaluation_ordinal")) c.evaluation_ordinal = row.Int("evaluation_ordinal");
  return c;
}

// The run_state columns TrialSummaryFrom reads, each group of runs summed (before schema 6 every
// run is of the one variant).
std::string TrialSummaryColumns(int schema_version) {
  return "regime, morphology, trial, initial_distance, count(*) AS runs, sum(status = 'done') AS done, "
         "max(target_distance) AS best_distance, avg(target_distance) AS mean_distance, sum(successes) AS successes, "
         "sum(evaluations) AS evaluations, sum(steps_spent) AS steps, sum(cpu_seconds_spent) AS cpu_seconds, " +
         std::string(schema_version >= 6 ? "variant" : "0") + " AS v";
}

TrialSummary TrialSummaryFrom(const Statement& q) {
  TrialSummary t;
  t.regime = static_cast<int>(q.Int("regime"));
  t.morphology = q.Text("morphology");
  t.trial = static_cast<int>(q.Int("trial"));
  t.initial_distance = q.Real("initial_distance");
  t.runs = q.Int("runs");
  t.done = q.Int("done");
  t.best_distance = q.Real("best_distance");
  t.mean_distance = q.Real("mean_distance");
  t.successes = q.Int("successes");
  t.evaluations = q.Int("evaluations");
  t.steps = q.Int("steps");
  t.cpu_seconds = q.Real("cpu_seconds");
  t.variant = static_cast<int>(q.Int("v"));
  return t;
}

}  // namespace

Result<std::vector<TrialSummary>> Store::TrialSummaries() {
  Statement q = db_.Prepare("SELECT " + TrialSummaryColumns(schema_version_) +
                            " FROM run_state GROUP BY regime, trial, v ORDER BY regime, initial_distance, trial, v");
  if (!q.ok()) return q.error();
  std::vector<TrialSummary> trials;
  while (q.Step()) trials.push_back(TrialSummaryFrom(q));
  if (!q.error().ok()) return q.error();
  return trials;
}

Result<SpeculationStats> Store::SpeculationTotals() {
  SpeculationStats total;
  if (schema_version_ < 3) return total;
  Statement q = db_.Prepare(
      "SELECT total(speculative_dispatched) AS dispatched, total(speculative_applied) AS applied, "
      "total(speculative_wasted) AS wasted, total(wasted_steps) AS wasted_steps, total(wasted_cpu_seconds) AS "
      "wasted_cpu_seconds FROM runs");
  if (!q.ok()) return q.error();
  if (!q.Step()) return q.error();
  total = {static_cast<std::int64_t>(q.Real("dispatched")), static_cast<std::int64_t>(q.Real("applied")),
           static_cast<std::int64_t>(q.Real("wasted")), static_cast<std::int64_t>(q.Real("wasted_steps")),
           q.Real("wasted_cpu_seconds")};
  if (!q.error().ok()) return q.error();
  return total;
}

Result<std::optional<RecordedController>> Store::ParentAfterGeneration(const CampaignConfig& config, int run_id,
                                                                       std::optional<std::int64_t> generation) {
  // The parent after generation G: the last entry adopted at or before G (ordinal 0 at generation 0).
  Statement q = db_.Prepare("SELECT " + RecordedControllerColumns("ordinal", schema_version_) +
                            " FROM lineage WHERE run_id = :run_id AND generation <= :generation "
                            "ORDER BY ordinal DESC LIMIT 1");
  q.Bind(":run_id", run_id).Bind(":generation", generation.value_or(std::numeric_limits<std::int64_t>::max()));
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return std::optional<RecordedController>();
  }
  RecordedController c = RecordedControllerFrom(q);
  if (!q.error().ok()) return q.error();
  auto genome = LineageGenome(config, run_id, c.number);
  if (!genome.ok()) return genome.status();
  c.genome = std::move(genome).value();
  return std::optional<RecordedController>(std::move(c));
}

Result<std::optional<RecordedController>> Store::Success(const CampaignConfig& config, int run_id, int seq) {
  Statement q = db_.Prepare("SELECT " + RecordedControllerColumns("seq", schema_version_) +
                            ", genome FROM successes WHERE run_id = :run_id " +
                            (seq < 0 ? "ORDER BY seq DESC LIMIT 1" : "AND seq = :seq"));
  q.Bind(":run_id", run_id);
  if (seq >= 0) q.Bind(":seq", seq);
  if (!q.Step()) {
    if (!q.error().ok()) return q.error();
    return std::optional<RecordedController>();
  }
  RecordedController c = RecordedControllerFrom(q);
  auto genome = GenomeFromBlob(q.Blob("genome"), InitialRunState(config, run_id).parent.shape());
  if (!q.error().ok()) return q.error();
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
  auto genome = GenomeFromBlob(checkpoint.Blob("genome"), initial.parent.shape());
  if (!genome.ok()) return genome.status();
  Genome current = std::move(genome).value();
  Statement steps = db_.Prepare(
      "SELECT ordinal, generation FROM lineage WHERE run_id = :run_id AND ordinal > :from AND ordinal <= :to "
      "ORDER BY ordinal");
  steps.Bind(":run_id", run_id).Bind(":from", checkpoint.Int("ordinal")).Bind(":to", ordinal);
  std::int64_t reached = checkpoint.Int("ordinal");
  while (steps.Step()) {
    // Entry k was the child of generation g: the mutation of entry k-1 that generation drew.
    current =
        ChildOfGeneration(variant.seed, initial.seed_key(), steps.Int("generation"), current, variant.rules.ranges,
                          variant.expected_replacements)
            .child;
    reached = steps.Int("ordinal");
  }
  if (!steps.error().ok()) return steps.error();
  if (reached != ordinal) {
    return Status::NotFound("run " + std::to_string(run_id) + " has no lineage entry " + std::to_string(ordinal));
  }
  return current;
}

}  // namespace chainlab
