#include "store/sqlite_util.h"

namespace chainlab {

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) != SQLITE_OK) {
    error_ = Status::Internal(std::string("SQL error: ") + sqlite3_errmsg(db) + " in: " + std::string(sql));
    stmt_ = nullptr;
  }
}

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
    : db_(other.db_),
      stmt_(other.stmt_),
      error_(std::move(other.error_)),
      bind_error_(std::move(other.bind_error_)),
      names_(std::move(other.names_)),
      next_name_(other.next_name_),
      columns_(std::move(other.columns_)),
      next_column_(other.next_column_),
      column_error_(std::move(other.column_error_)) {
  other.stmt_ = nullptr;
}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    if (stmt_) sqlite3_finalize(stmt_);
    db_ = other.db_;
    stmt_ = other.stmt_;
    error_ = std::move(other.error_);
    bind_error_ = std::move(other.bind_error_);
    names_ = std::move(other.names_);
    next_name_ = other.next_name_;
    columns_ = std::move(other.columns_);
    next_column_ = other.next_column_;
    column_error_ = std::move(other.column_error_);
    other.stmt_ = nullptr;
  }
  return *this;
}

Statement& Statement::Bind(int index, std::int64_t value) {
  sqlite3_bind_int64(stmt_, index, value);
  return *this;
}
Statement& Statement::Bind(int index, double value) {
  sqlite3_bind_double(stmt_, index, value);
  return *this;
}
Statement& Statement::Bind(int index, std::string_view value) {
  sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::BindBlob(int index, const void* data, int bytes) {
  sqlite3_bind_blob(stmt_, index, data, bytes, SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::BindNull(int index) {
  sqlite3_bind_null(stmt_, index);
  return *this;
}

int Statement::Index(std::string_view name) {
  if (stmt_ == nullptr) return 0;  // error_ already says why it was not prepared
  if (names_.empty()) {
    const int count = sqlite3_bind_parameter_count(stmt_);
    for (int i = 1; i <= count; ++i) {
      const char* n = sqlite3_bind_parameter_name(stmt_, i);
      names_.push_back(n != nullptr ? n : "");
    }
  }
  int index = 0;
  for (std::size_t tried = 0; tried < names_.size(); ++tried) {
    const std::size_t i = (next_name_ + tried) % names_.size();
    if (names_[i] == name) {
      index = static_cast<int>(i) + 1;
      next_name_ = i + 1;
      break;
    }
  }
  if (index == 0 && bind_error_.ok()) {
    bind_error_ = Status::Internal("SQL error: no parameter " + std::string(name) + " in: " + sqlite3_sql(stmt_));
  }
  return index;
}

int Statement::Column(std::string_view name) const {
  if (stmt_ == nullptr) return -1;  // error_ already says why it was not prepared
  if (columns_.empty()) {
    const int count = sqlite3_column_count(stmt_);
    for (int i = 0; i < count; ++i) {
      const char* n = sqlite3_column_name(stmt_, i);
      columns_.push_back(n != nullptr ? n : "");
    }
  }
  for (std::size_t tried = 0; tried < columns_.size(); ++tried) {
    const std::size_t i = (next_column_ + tried) % columns_.size();
    if (columns_[i] == name) {
      next_column_ = i + 1;
      return static_cast<int>(i);
    }
  }
  if (column_error_.ok()) {
    column_error_ = Status::Internal("SQL error: no result column " + std::string(name) + " in: " + sqlite3_sql(stmt_));
  }
  return -1;
}

std::int64_t Statement::Int(std::string_view column) const {
  const int i = Column(column);
  return i < 0 ? 0 : Int(i);
}
double Statement::Real(std::string_view column) const {
  const int i = Column(column);
  return i < 0 ? 0.0 : Real(i);
}
std::string Statement::Text(std::string_view column) const {
  const int i = Column(column);
  return i < 0 ? std::string() : Text(i);
}
std::vector<std::uint8_t> Statement::Blob(std::string_view column) const {
  const int i = Column(column);
  return i < 0 ? std::vector<std::uint8_t>() : Blob(i);
}
bool Statement::IsNull(std::string_view column) const {
  const int i = Column(column);
  return i < 0 || IsNull(i);
}

bool Statement::Step() {
  if (!bind_error_.ok()) {
    error_ = bind_error_;
    return false;
  }
  if (!column_error_.ok()) return false;  // error() reports it
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc != SQLITE_DONE) error_ = Status::IoError(std::string("SQLite: ") + sqlite3_errmsg(db_));
  return false;
}

Status Statement::Run() {
  error_ = Status::Ok();
  while (Step()) {
  }
  Status result = error();
  Reset();
  return result;
}

void Statement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_ = Status::Ok();
  next_name_ = 0;
}

std::string InsertSql(std::string_view table, std::initializer_list<std::string_view> columns,
                      std::string_view conflict) {
  std::string names, parameters;
  for (std::string_view column : columns) {
    names += (names.empty() ? "" : ", ") + std::string(column);
    parameters += (parameters.empty() ? ":" : ", :") + std::string(column);
  }
  return "INSERT " + (conflict.empty() ? std::string() : "OR " + std::string(conflict) + " ") + "INTO " +
         std::string(table) + " (" + names + ") VALUES (" + parameters + ")";
}

std::string Statement::Text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  return text ? std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(stmt_, column)) : "";
}

std::vector<std::uint8_t> Statement::Blob(int column) const {
  const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, column));
  return data ? std::vector<std::uint8_t>(data, data + sqlite3_column_bytes(stmt_, column))
              : std::vector<std::uint8_t>{};
}

Result<Database> Database::Open(const std::string& path, Mode mode) {
  Database db;
  db.path_ = path;
  const int flags = mode == Mode::kReadOnly ? SQLITE_OPEN_READONLY
                    : mode == Mode::kCreate ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                                            : SQLITE_OPEN_READWRITE;
  if (sqlite3_open_v2(path.c_str(), &db.db_, flags, nullptr) != SQLITE_OK) {
    Status error =
        Status::IoError("cannot open database '" + path + "': " + (db.db_ ? sqlite3_errmsg(db.db_) : "out of memory"));
    return error;
  }
  sqlite3_busy_timeout(db.db_, 5000);
  return db;
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    if (db_) sqlite3_close_v2(db_);
    db_ = other.db_;
    path_ = std::move(other.path_);
    other.db_ = nullptr;
  }
  return *this;
}

Status Database::Exec(std::string_view sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, std::string(sql).c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    Status error = Status::IoError("database '" + path_ + "': " + (message ? message : "error"));
    sqlite3_free(message);
    return error;
  }
  return Status::Ok();
}

Status Database::LastError(std::string_view what) const {
  return Status::IoError("database '" + path_ + "': " + std::string(what) + ": " + sqlite3_errmsg(db_));
}

bool HasColumn(Database& db, std::string_view table, std::string_view column) {
  Statement q = db.Prepare("SELECT count(*) FROM pragma_table_info(:table) WHERE name = :column");
  q.Bind(":table", table).Bind(":column", column);
  return q.ok() && q.Step() && q.Int(0) > 0;
}

}  // namespace chainlab
