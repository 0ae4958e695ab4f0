// A consistent copy of a campaign database with SQLite's online backup API (sqlite3_backup_*):
// safe while a master writes (WAL: the copy is one state the campaign passed through, read in one
// read transaction that never blocks the master's commits). The copy is written beside the target
// under a temporary name and renamed into place only when complete, so the target is either absent,
// the old file (with overwrite false: never touched) or the whole copy. A plain `cp` of a live WAL
// database is not safe: the -wal file holds committed pages the main file does not yet.
// `chainlab backup` and the backup Store::Open makes before a schema migration use it.
#pragma once

#include <string>

#include "common/status.h"
#include "store/sqlite_util.h"

namespace chainlab {

// Copies the database `source` (any open connection to it) to the file `to`. Errors (nothing left
// at `to` but what was there): `to` exists and !overwrite (FailedPrecondition, naming it), a
// directory that cannot be written, a read or write that fails (IoError, naming both files).
Status BackupDatabaseTo(Database& source, const std::string& to, bool overwrite);

// Opens the database at `from` read-only (NotFound if there is no file) and copies it to `to` as
// BackupDatabaseTo does.
Status BackupDatabaseFile(const std::string& from, const std::string& to, bool overwrite);

// Where Store::Open backs a database of schema `from_version` up before it migrates it:
// "PATH.schema-N.bak" beside it.
std::string MigrationBackupPath(const std::string& path, int from_version);

}  // namespace chainlab
