// The paper's Fig. 4 as store/fig4.sql defines it, once, for every reader: `chainlab report` reads
// the same views (analysis/campaign_db.py), so the dashboard's table and the report's are the same
// numbers (tests/dashboard/test_dashboard_api.py compares them on a real campaign).
//
// Per regime and trial: the best 30 % of the runs by their current target distance (rounded half
// up, at least one; ties by run id), and their performance (target distance) at each budget point:
// the start and each CPU hour before the budget's end (a CPU budget of 2 h or more), or each 18th of
// the budget before its end (otherwise), then the end (each run's current target distance). A run
// counts at a point only once it has spent that much.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "store/sqlite_util.h"

namespace chainlab {

// Mean ± standard error of the best runs' values at one point. se is NaN for fewer than 2 values;
// mean and se both NaN for none.
struct Fig4Cell {
  double mean = 0, se = 0;
  int n = 0;         // how many of the best runs have reached the point
  int not_done = 0;  // at the end: best runs still going
};

struct Fig4Trial {
  int trial = 0;
  int variant = 0;              // the variant the figure was restricted to (0 for all runs)
  int runs = 0;                 // in the group
  std::vector<int> best_runs;   // best first
  std::vector<Fig4Cell> cells;  // one per label
};

struct Fig4 {
  std::vector<std::string> labels;  // "start", "1 h", ... or "0/18", "1/18", ...; then "end"
  std::string x_label;
  bool hourly = false;
  double best_fraction = 0;                     // of each group's runs (the paper's 30 of 100)
  std::vector<std::vector<Fig4Trial>> regimes;  // [regime][trial]
};

// Fig. 4 of the campaign in `db`, whose config has `regimes` x `trials` groups (a group without
// runs has no best runs and NaN cells; runs of a group outside them are left out). Creates
// store/fig4.sql's TEMP views on `db` (allowed on a read-only connection) and reads them; call it
// inside a read transaction for one consistent state. With `variant`, the figure of that variant's
// runs alone (runs.variant, schema 6: fig4.sql's fig4_runs restricted to them), else of every run.
// Errors: SQLite's, naming the view read, and InvalidArgument for a harden of a run the runs table
// lacks (a damaged database).
Result<Fig4> ReadFig4(Database& db, int regimes, int trials, std::optional<int> variant = std::nullopt);

}  // namespace chainlab
