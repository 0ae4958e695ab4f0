#include "store/integrity.h"

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace chainlab {

IntegrityReport QuickCheck(Database& db) {
  IntegrityReport report;
  Statement check = db.Prepare("PRAGMA quick_check(" + std::to_string(kQuickCheckLines) + ")");
  if (!check.ok()) {
    report.lines.push_back(sqlite3_errmsg(db.handle()));
    return report;
  }
  // A row may hold several lines, under a "*** in database main ***" heading: one line each, without it.
  while (check.Step()) {
    const std::string row = check.Text(0);
    for (std::size_t start = 0; start <= row.size();) {
      std::size_t end = row.find('\n', start);
      if (end == std::string::npos) end = row.size();
      const std::string line = row.substr(start, end - start);
      if (!line.empty() && line.rfind("*** in database", 0) != 0 &&
          static_cast<int>(report.lines.size()) < kQuickCheckLines) {
        report.lines.push_back(line);
      }
      start = end + 1;
    }
  }
  if (!check.error().ok()) {
    // The check could not go on (SQLITE_CORRUPT on a page it could not parse): damage too.
    report.lines.push_back(sqlite3_errmsg(db.handle()));
    return report;
  }
  report.intact = report.lines.size() == 1 && report.lines.front() == "ok";
  return report;
}

Result<IntegrityReport> QuickCheckFile(const std::string& path) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0) return Status::NotFound("no database at '" + path + "'");
  if (!HasSqliteHeader(path)) {
    return Status::InvalidArgument("'" + path + "' is not an SQLite database (or its first page is damaged)");
  }
  auto db = Database::Open(path, Database::Mode::kReadOnly);
  if (!db.ok()) return db.status();
  return QuickCheck(db.value());
}

std::vector<std::string> MigrationBackupsBeside(const std::string& path) {
  const std::filesystem::path file(path);
  const std::string prefix = file.filename().string() + ".schema-", suffix = ".bak";
  std::vector<std::pair<int, std::string>> found;
  std::error_code ec;
  const std::filesystem::path folder = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string number = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (number.empty() || !std::all_of(number.begin(), number.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      continue;
    }
    found.push_back({std::stoi(number), (file.has_parent_path() ? entry.path() : entry.path().filename()).string()});
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

std::string QuickCheckSummary(const IntegrityReport& report) {
  std::string said;
  for (const std::string& line : report.lines) said += (said.empty() ? "" : "; ") + line;
  if (static_cast<int>(report.lines.size()) >= kQuickCheckLines) said += "; ...";
  return said;
}

Status DamagedDatabase(const std::string& path, const IntegrityReport& report) {
  const std::string said = QuickCheckSummary(report);
  std::string backups;
  for (const std::string& b : MigrationBackupsBeside(path)) backups += (backups.empty() ? "" : ", ") + b;
  return Status::DataLoss(
      "database '" + path + "' is damaged (SQLite's quick_check: " + said +
      "); nothing was written to it. To get back, stop everything that uses it and restore the latest good copy "
      "over it: one made with `chainlab backup`" +
      (backups.empty() ? std::string(" (no FILE.schema-N.bak is beside it)")
                       : ", or the copy made before a schema migration (" + backups +
                             ": for the chainlab of that schema)") +
      ": cp COPY " + path + " && rm -f " + path + "-wal " + path +
      "-shm; resumed, a steps-budget campaign computes the rest to the same lineage (docs/cluster.md, \"5a. Keep "
      "a copy\")");
}

bool HasSqliteHeader(const std::string& path) {
  static constexpr char kMagic[] = "SQLite format 3";  // and its NUL: the header's first 16 bytes
  char head[sizeof kMagic] = {};
  std::ifstream in(path, std::ios::binary);
  return in.read(head, sizeof head) && std::equal(head, head + sizeof head, kMagic);
}

Status RequireIntact(Database& db, const std::string& path) {
  const IntegrityReport report = QuickCheck(db);
  return report.intact ? Status::Ok() : DamagedDatabase(path, report);
}

}  // namespace chainlab
