// Whether a campaign database is damaged, found with SQLite's `PRAGMA quick_check` (the b-trees'
// structure, every page of every table and index read once; not the index contents, which
// `integrity_check` also compares) before anything writes to it: a bad disk or a torn copy leaves a
// file whose damaged pages SQLite reads only when a query reaches them, so a master that resumed it
// would write to it for hours before failing, or never fail. Store::Open checks before any write,
// schema migration or backup (run, master, grow, forgive); `chainlab status` names the damage.
// Cost: one read of the whole file (docs/cluster.md, "5a. Keep a copy", has the figures).
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "store/sqlite_util.h"

namespace chainlab {

// At most this many of quick_check's lines are kept (and so shown): the first say where the damage
// is, and a torn file can give thousands.
inline constexpr int kQuickCheckLines = 8;

struct IntegrityReport {
  bool intact = false;
  // quick_check's lines ("ok" alone when intact; the first kQuickCheckLines otherwise, without its
  // "*** in database main ***" headings), then SQLite's error when the check itself could not go on
  // (e.g. "database disk image is malformed").
  std::vector<std::string> lines;
};

// Runs quick_check on `db` (any connection; read-only is enough) in one read transaction: a
// consistent state also while a master writes. Damage is a report, never an error.
IntegrityReport QuickCheck(Database& db);

// QuickCheck of the file at `path`, opened read-only (nothing is written). Errors: no such file
// (NotFound), a file without SQLite's header (InvalidArgument: not a database, or its first page is
// gone), or it cannot be opened.
Result<IntegrityReport> QuickCheckFile(const std::string& path);

// The backups of `path` that chainlab wrote beside it before migrations ("PATH.schema-N.bak",
// store/backup.h), newest schema first: the first candidates to restore.
std::vector<std::string> MigrationBackupsBeside(const std::string& path);

// quick_check's lines of `report` as one text, "; " between them and "; ..." when they were cut at
// kQuickCheckLines: what the errors quote.
std::string QuickCheckSummary(const IntegrityReport& report);

// The error for a damaged `path` (report not intact): that it is damaged, what quick_check said,
// that nothing was written to it, and how to get back (the backups beside it, `chainlab backup`
// copies; docs/cluster.md, "5a. Keep a copy"). DataLoss (common/exit_codes.h kExitDamaged).
Status DamagedDatabase(const std::string& path, const IntegrityReport& report);

// True if the file at `path` begins with SQLite's header ("SQLite format 3"): a database, damaged or
// not (a file without it is not one, or its first page is gone: InspectSchema says so).
bool HasSqliteHeader(const std::string& path);

// Ok if `db` (opened from `path`) is intact; else DamagedDatabase.
Status RequireIntact(Database& db, const std::string& path);

}  // namespace chainlab
