// `chainlab export`: every table and view of a campaign database as CSV files, for pandas or R.
// One file per table and view (NAME.csv: a header row of the column names, then one record per row,
// common/csv.h's RFC 4180 quoting): the tables and the views of docs/schema.md (run_state,
// run_performance_hourly, run_performance_by_share) and Fig. 4's views of store/fig4.sql (created
// TEMP on the reader's own connection: nothing is written to the database). Values as SQLite holds
// them: integers in decimal, reals with 17 significant digits (they read back bit for bit), text
// as it is, NULL as an empty field, BLOBs (genomes: docs/schema.md) in lowercase hex. Read in one
// read transaction, so every file is of one state the campaign passed through, also while a master
// writes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace chainlab {

struct ExportedTable {
  std::string name;  // the table or view; its file is NAME.csv
  bool view = false;
  std::int64_t rows = 0;
};

// Writes NAME.csv for every table and view of the database at `db_path` (opened read-only) into the
// existing directory `dir`, overwriting files of those names. Returns what it wrote, tables first,
// each group by name. Errors: the database cannot be opened or read, a file cannot be written (named).
Result<std::vector<ExportedTable>> ExportTables(const std::string& db_path, const std::string& dir);

}  // namespace chainlab
