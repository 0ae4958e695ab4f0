// The campaign database's schema: its DDL, its version and the migrations from older versions, in
// one place. docs/schema.md describes every table and column and the procedure for changing them:
// a change adds a migration to kMigrations (schema.cc) and increments kSchemaVersion; a new
// database gets version 1's DDL plus every migration, so a new and a migrated file are the same.
#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "store/sqlite_util.h"

namespace chainlab {

inline constexpr int kSchemaVersion = 6;
inline constexpr std::int64_t kApplicationId = 0x43484c42;  // "CHLB": marks a chainlab database

// What InspectSchema found in a file.
struct SchemaInfo {
  bool empty = false;  // no tables at all: a new file
  int version = 0;     // the schema_version row; 0 when empty
};

// Reads the header and schema_version of `db` (opened from `path`). Errors, naming the file: not an
// SQLite database (or corrupt), an SQLite database of another application, a chainlab database
// without a version row, of version < 1 (no chainlab wrote it) or newer than kSchemaVersion (naming
// the chainlab version and robot model its campaign row records, if it has one).
// Leaves no transaction open.
Result<SchemaInfo> InspectSchema(Database& db, const std::string& path);

// Creates the current schema in an empty database, in one transaction (16 KiB pages, WAL).
Status CreateSchema(Database& db);

// Migrates a database of schema `from` to kSchemaVersion in one transaction: unchanged on error.
// The version is read again under the write lock (another master may have migrated it first).
Status MigrateSchema(Database& db, int from);

}  // namespace chainlab
