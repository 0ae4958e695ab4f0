#include "store/export.h"

#include <cstdio>
#include <fstream>

#include "common/csv.h"
#include "store/fig4_sql.h"
#include "store/sqlite_util.h"

namespace chainlab {
namespace {

std::string ValueText(sqlite3_stmt* q, int column) {
  switch (sqlite3_column_type(q, column)) {
    case SQLITE_NULL:
      return "";
    case SQLITE_INTEGER:
      return std::to_string(sqlite3_column_int64(q, column));
    case SQLITE_FLOAT: {
      char buffer[40];
      std::snprintf(buffer, sizeof buffer, "%.17g", sqlite3_column_double(q, column));
      return buffer;
    }
    case SQLITE_BLOB: {
      const auto* bytes = static_cast<const unsigned char*>(sqlite3_column_blob(q, column));
      const int n = sqlite3_column_bytes(q, column);
      static const char* kHex = "0123456789abcdef";
      std::string out;
      out.reserve(static_cast<std::size_t>(n) * 2);
      for (int i = 0; i < n; ++i) {
        out += kHex[bytes[i] >> 4];
        out += kHex[bytes[i] & 15];
      }
      return out;
    }
    default: {
      const unsigned char* text = sqlite3_column_text(q, column);
      return text ? std::string(reinterpret_cast<const char*>(text), sqlite3_column_bytes(q, column)) : "";
    }
  }
}

// Writes `name` (a table or view) as dir/NAME.csv; its row count.
Result<std::int64_t> WriteCsv(Database& db, const std::string& name, const std::string& dir) {
  const std::string path = dir + "/" + name + ".csv";
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Status::IoError("cannot write '" + path + "'");
  sqlite3_stmt* q = nullptr;
  const std::string sql = "SELECT * FROM \"" + name + "\"";
  if (sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &q, nullptr) != SQLITE_OK) {
    return db.LastError("reading " + name);
  }
  const int columns = sqlite3_column_count(q);
  std::vector<std::string> fields(static_cast<std::size_t>(columns));
  for (int c = 0; c < columns; ++c) fields[static_cast<std::size_t>(c)] = sqlite3_column_name(q, c);
  out << CsvRecord(fields);
  std::int64_t rows = 0;
  int rc;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    for (int c = 0; c < columns; ++c) fields[static_cast<std::size_t>(c)] = ValueText(q, c);
    out << CsvRecord(fields);
    ++rows;
  }
  sqlite3_finalize(q);
  if (rc != SQLITE_DONE) return db.LastError("reading " + name);
  out.flush();
  if (!out) return Status::IoError("writing '" + path + "' failed");
  return rows;
}

}  // namespace

Result<std::vector<ExportedTable>> ExportTables(const std::string& db_path, const std::string& dir) {
  auto opened = Database::Open(db_path, Database::Mode::kReadOnly);
  if (!opened.ok()) return opened.status();
  Database& db = opened.value();
  if (Status s = db.Exec("BEGIN"); !s.ok()) return s;
  std::vector<ExportedTable> out;
  Status status = db.Exec(kFig4Sql);  // Fig. 4's TEMP views (store/fig4.sql)
  if (status.ok()) {
    Statement names = db.Prepare(
        "SELECT name, type = 'view' FROM sqlite_master WHERE type IN ('table', 'view') AND name NOT LIKE 'sqlite_%' "
        "UNION ALL SELECT name, 1 FROM sqlite_temp_master WHERE type = 'view' ORDER BY 2, 1");
    while (names.Step()) out.push_back({names.Text(0), names.Int(1) != 0, 0});
    status = names.error();
  }
  for (std::size_t i = 0; status.ok() && i < out.size(); ++i) {
    auto rows = WriteCsv(db, out[i].name, dir);
    if (rows.ok()) out[i].rows = rows.value();
    else status = rows.status();
  }
  db.Exec("ROLLBACK");  // a read transaction: nothing to keep
  if (!status.ok()) return status;
  return out;
}

}  // namespace chainlab
