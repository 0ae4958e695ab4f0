// The rows of the campaign database's tables and views, as the C++ writes and reads them: one struct
// per table (or per view, or per part of a table one caller writes or reads), each commented with
// its table, in docs/schema.md's order. Plain values: no SQL and no logic of the master's (the SQL
// that writes and reads them is in store/*.cc, each table's reader one function beside its column
// list; what the master counts into them is in master/).
//
// Two tables' rows are types of campaign/: a runs row is the hill climber's RunState
// (campaign/hill_climber.h), written and read by the Store alone (store.cc), and a campaign_changes
// row a ConfigChange (campaign/growth.h) with its time. The Store's write buffer keeps its own
// private rows of lineage, scaffold_events, successes, reevaluations and evaluations (store.h).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "common/evaluation.h"
#include "common/genome.h"
#include "common/result_rules.h"

namespace chainlab {

// campaign: its one row.
struct CampaignRecord {
  std::string name;
  std::string config_toml;
  std::string model_fingerprint;
  std::string chainlab_version;
  int protocol_version = 0;
  std::uint64_t seed = 0;
  int total_runs = 0;
  std::string created_at;
  std::string budget_unit;  // "steps" or "cpu_seconds"
  double budget_per_run = 0;
  std::string numerics_fingerprint;  // computed by the command that created it; "" before schema 4
};

// variants: one row (schema 6); before schema 6, the campaign's one variant: 0, "default", no
// settings, the campaign's model fingerprint.
struct VariantRecord {
  std::int64_t variant = 0;
  std::string name;
  std::string settings;  // the open choices it sets, one `key = value` line each; "" for none
  std::string model_fingerprint;
};

// run_state (the view of runs with each run's place): one run's current state.
struct RunRecord {
  std::int64_t run_id = 0, regime = 0;
  std::string morphology;
  std::int64_t trial = 0;
  double initial_distance = 0;
  std::int64_t run_index = 0;
  std::int64_t variant = 0;  // runs.variant (0 before schema 6)
  std::string status;
  double target_distance = 0;
  std::int64_t target_cm = 0;  // the target distance in whole centimetres (run_state.target_cm)
  std::int64_t successes = 0, easings = 0, evaluations = 0, generation = 0, steps_spent = 0;
  double cpu_seconds_spent = 0, parent_fitness = 0;
  std::int64_t lineage_length = 0, evaluation_steps = 0;
};

// lineage or successes: what the campaign recorded about one evaluated controller (a lineage entry
// or a success), the evaluation's environment and result, and the controller itself.
struct RecordedController {
  std::int64_t number = 0;      // the lineage ordinal, or the success seq
  std::int64_t generation = 0;  // when it was adopted, or when it succeeded
  double fitness = 0;
  double target_distance = 0;
  int evaluation_steps = 0;
  std::optional<std::int64_t> evaluation_ordinal;  // the run's evaluation number; unset before schema 2
  Genome genome{GenomeShape{}};
};

// lineage and reevaluations: one point of a run's Fig. 3a, the parent's fitness after an adoption
// (a lineage row) or a re-evaluation (a reevaluations row).
struct FitnessPoint {
  std::string kind;  // "adoption" (a lineage entry) or "reevaluation" (schema 2)
  std::int64_t ordinal = 0, generation = 0;
  double fitness = 0, target_distance = 0;
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
};

// successes: one row, without its genome.
struct SuccessRecord {
  std::int64_t seq = 0;
  double target_distance = 0;
  std::int64_t generation = 0, evaluation_steps = 0;
  double fitness = 0;
  std::int64_t first_success_step = 0, steps_spent = 0;
  double cpu_seconds_spent = 0;
};

// scaffold_events: one row.
struct ScaffoldEventRecord {
  std::int64_t seq = 0;
  std::string kind;  // "harden" or "ease"
  std::int64_t generation = 0;
  double distance_before = 0, distance_after = 0;
  std::int64_t steps_before = 0, steps_after = 0;
  double parent_fitness = 0;
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
};

// workers: what a worker's Hello writes to its row.
struct WorkerRecord {
  std::string worker_id;
  std::string host;
  int pid = 0;
  int capacity = 0;
  bool null_evaluator = false;
  std::string group;       // the `chainlab worker` that started it ("host:pid"), or ""
  std::string public_key;  // its CURVE key (Z85), or "" (plaintext)
  std::string numerics_fingerprint;  // from its Hello
  std::string cpu;                   // from its Hello, e.g. "AMD EPYC (fma avx avx2 avx512f)"
  std::string peer_address;          // the address its connection came from (the socket's, not its word)
};

// workers, worker_rejections and unconfirmed_results: how a worker's results fared since its counts
// were last recorded (docs/verification.md), added to its rows (Store::RecordWorkerCounts). The
// master counts them (master/worker_counts.h).
struct WorkerCounts {
  std::int64_t accepted = 0;                              // results that kept the result rules
  std::array<std::int64_t, kResultRuleCount> rejected{};  // by the rule they broke
  std::int64_t verified = 0;                              // results another machine confirmed
  std::int64_t self_confirmed = 0;                        // results confirmed by its lone machine only
  std::int64_t disagreements = 0;                         // results that differed from the agreed answer
  // Results applied without a confirmation (verify did not ask), per run: how many, and the first and
  // last evaluation ordinals (a worker found lying later names the runs it may have moved).
  struct Unconfirmed {
    std::int64_t results = 0, first_ordinal = 0, last_ordinal = 0;
  };
  std::map<int, Unconfirmed> unconfirmed;
};

// workers: a worker the master cut off, as its row holds it.
struct CutOffWorker {
  std::string worker_id;
  std::string public_key;  // "" for plaintext
  std::string reason;
  std::string peer_address;     // where its connection came from ("" before schema 4)
  std::string unconfirmed_runs;  // the runs its results were applied to unconfirmed ("" if none; schema 5)
};

// A cut-off an operator lifted (`chainlab forgive`): a cut_off_lifts row (docs/schema.md).
struct CutOffLift {
  std::int64_t id = 0;     // set by the database
  std::string at;          // UTC ISO 8601, set when recorded
  std::string worker_id;   // the worker whose cut-off is lifted: let in again by its id
  std::string public_key;  // its CURVE key ("" for plaintext): let in again from `machine`
  std::string machine;     // MachineOfAddress of its connection ("local": the master's machine)
  std::string note;        // why, in the operator's words ("" if none given)
};

// workers: one row as the dashboard lists it.
struct WorkerSeen {
  std::string worker_id, host;
  std::int64_t pid = 0, slots = 0;
  bool null_evaluator = false;
  double first_seen = 0, last_seen = 0;  // Unix time
  std::int64_t evaluations = 0;
  std::string status;  // "ok" before schema 3
};

// disagreements: one answer that differed from the agreed answer of a verified evaluation.
struct DisagreementRecord {
  int run_id = 0;
  std::int64_t ordinal = 0;  // the run's evaluation
  std::string worker_id;     // who gave the differing answer
  EvaluationResult answer;
  std::optional<EvaluationResult> agreed;  // unset: no decision (set aside), or the worker contradicted itself
  std::string agreed_by;                   // the agreeing workers, comma-separated
  std::string outcome;                     // "" : "outvoted" with `agreed`, else "no agreement"; or
                                           // "contradicted itself"
};

// door_refusals: why a worker was refused at the door (its Hello), the reason column.
enum class DoorRefusal { kNumerics, kModel, kProtocol, kNullEvaluator, kBadHello };
std::string_view DoorRefusalName(DoorRefusal reason);  // "numerics", "model", ...

// door_refusals: one row (a worker id and reason, counted).
struct DoorRefusalRecord {
  std::string worker_id;
  DoorRefusal reason = DoorRefusal::kNumerics;
  std::string host, cpu;
  std::string detail;  // e.g. "numerics fingerprint 0123... (the campaign's: 4567...)"
  std::int64_t count = 1;
  double last_at = 0;  // as read back; ignored when recording (now)
};

// master_progress: the master's progress at one moment, as it writes the row (stamped now; `chainlab
// dashboard` reads them).
struct ProgressRecord {
  std::int64_t evaluations = 0;  // over every run, applied
  std::int64_t steps_spent = 0;
  double cpu_seconds_spent = 0;
  int runs_done = 0;
  int workers = 0, slots = 0;  // connected now
  std::string waiting;         // what runs wait for and since when, "" if none (master/progress.h)
};

// master_progress (schema 3): one row as the dashboard reads it.
struct ProgressPoint {
  double at = 0;  // Unix time
  std::int64_t evaluations = 0, steps_spent = 0;
  double cpu_seconds_spent = 0;
};

}  // namespace chainlab
