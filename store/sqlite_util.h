// A thin RAII layer over the SQLite C API: a connection and prepared statements, with errors as
// Status values that carry SQLite's message.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace chainlab {

class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, std::string_view sql);  // check ok() after
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  bool ok() const { return stmt_ != nullptr; }
  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view value);
  Statement& BindBlob(int index, const void* data, int bytes);
  Statement& BindNull(int index);
  // By parameter name (":name", as InsertSql writes them). An unknown name is an error that the
  // next Step() or Run() reports (a misspelt column is never silently left unbound).
  Statement& Bind(std::string_view name, std::int64_t value) { return Bind(Index(name), value); }
  Statement& Bind(std::string_view name, int value) { return Bind(Index(name), static_cast<std::int64_t>(value)); }
  Statement& Bind(std::string_view name, double value) { return Bind(Index(name), value); }
  Statement& Bind(std::string_view name, std::string_view value) { return Bind(Index(name), value); }
  Statement& Bind(std::string_view name, const char* value) { return Bind(Index(name), std::string_view(value)); }
  Statement& BindBlob(std::string_view name, const void* data, int bytes) { return BindBlob(Index(name), data, bytes); }
  Statement& BindNull(std::string_view name) { return BindNull(Index(name)); }
  // Steps once. Returns true while a row is available; false when done; sets error() on failure.
  bool Step();
  // Runs to completion and resets for reuse; the Status of the run.
  Status Run();
  void Reset();

  // The current row's value in result column `column` (0-based).
  std::int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }
  double Real(int column) const { return sqlite3_column_double(stmt_, column); }
  std::string Text(int column) const;
  std::vector<std::uint8_t> Blob(int column) const;
  bool IsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  // The same by result column name: a table's or view's column by its own name, an expression by
  // the name its `AS` gives it. An unknown name reads as NULL (0, "", no bytes) and is an error that
  // error() reports and that ends the next Step() (a misspelt column is never silently read as 0).
  std::int64_t Int(std::string_view column) const;
  double Real(std::string_view column) const;
  std::string Text(std::string_view column) const;
  std::vector<std::uint8_t> Blob(std::string_view column) const;
  bool IsNull(std::string_view column) const;
  // A Step() or Run() failure, else the first unknown column name read (else Ok).
  const Status& error() const { return error_.ok() ? column_error_ : error_; }

 private:
  int Index(std::string_view name);  // sets bind_error_ for an unknown name
  int Column(std::string_view name) const;  // -1 (and column_error_ set) for an unknown name
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  Status error_;
  Status bind_error_;  // the first unknown parameter name since the last Reset()
  // The statement's parameter names by index - 1, read once; binds usually come in this order, so a
  // lookup starts where the last one ended (sqlite3_bind_parameter_index compares every name).
  std::vector<std::string> names_;
  std::size_t next_name_ = 0;
  // The result column names, read on the first lookup by name, and where the next lookup starts
  // (rows are usually read in column order); the first unknown name read.
  mutable std::vector<std::string> columns_;
  mutable std::size_t next_column_ = 0;
  mutable Status column_error_;
};

// "INSERT [OR conflict] INTO table (a, b, ...) VALUES (:a, :b, ...)": every column named, bound by
// name. `conflict` is empty or e.g. "REPLACE".
std::string InsertSql(std::string_view table, std::initializer_list<std::string_view> columns,
                      std::string_view conflict = "");

class Database {
 public:
  enum class Mode { kReadWrite, kCreate, kReadOnly };
  // Opens the file: read-write, read-write creating it if missing, or read-only (nothing is ever
  // written through it). Errors name the path.
  static Result<Database> Open(const std::string& path, Mode mode);
  Database() = default;
  ~Database();
  Database(Database&& other) noexcept : db_(other.db_), path_(std::move(other.path_)) { other.db_ = nullptr; }
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements without results.
  Status Exec(std::string_view sql);
  Statement Prepare(std::string_view sql) { return Statement(db_, sql); }
  // The Status for the last failed call on this connection, naming the file.
  Status LastError(std::string_view what) const;
  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

// True if `table` of `db` has a column named `column` (an older schema's file, opened read-only, may
// lack one a migration adds).
bool HasColumn(Database& db, std::string_view table, std::string_view column);

}  // namespace chainlab
