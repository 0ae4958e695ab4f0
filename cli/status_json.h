// `chainlab status --json`: one JSON object for scripts, everything read from the database (so it
// works beside a quiet -q master). Keys (docs/cluster.md, "5. Follow it"):
//   campaign {name, seed, created_at, chainlab_version, schema_version, budget_unit, budget_per_run}
//   now (Unix time); runs {total, done, active}; evaluations;
//   trials [{regime, regime_name, morphology, trial (the paper's number), variant, initial_distance,
//            initial_cm, runs, done, active, best_distance, best_cm, mean_distance, successes,
//            evaluations, cpu_hours}]  (per regime, trial and variant: by regime, then by initial
//            distance, whatever the config's order, then by variant; distances in m and whole cm)
//   budget {unit, per_run, total, used, spent (0..1), remaining}
//   rate {evaluations_per_second, budget_per_second, window_seconds} or null (the master not running,
//        or the campaign finished: never a stale rate)
//   eta_seconds, eta (text) or null (unknown); finished
//   master {last_progress_at (null: no row), last_progress_seconds_ago, running}
//   workers {connected, slots, by_host [{host, workers, slots, evaluations}], seen, keyed}
//   waiting (the master's last progress record's: string, or null when nothing waits)
//   set_aside [strings]: evaluations with answers and no decision
//   verification {confirmed, self_confirmed, unconfirmed, accepted, rejected, disagreements, cut_off}
//   cut_off_lifts [{at, worker_id, machine, public_key (null: plaintext), note}]  (chainlab forgive)
//   and, added by the status command (cli/status_checks.h): integrity {checked, intact, quick_check},
//   resume {possible, reason, made_by, this, migrates_from_schema, numerics} or null
//   not_recorded [strings]: what a script may ask for that the database does not hold
#pragma once

#include <nlohmann/json.hpp>

#include "common/status.h"
#include "store/campaign_reader.h"
#include "store/store.h"

namespace chainlab {

// The object for the campaign in `store` and `reader` (two read-only connections to one file) at
// Unix time `now`. Errors: whatever a read returns.
Result<nlohmann::json> StatusJson(Store& store, CampaignReader& reader, double now);

}  // namespace chainlab
