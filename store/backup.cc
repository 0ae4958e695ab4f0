#include "store/backup.h"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <system_error>
#include <thread>

namespace chainlab {
namespace {

namespace fs = std::filesystem;

void RemoveDatabaseFiles(const std::string& path) {
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ignored);
}

}  // namespace

std::string MigrationBackupPath(const std::string& path, int from_version) {
  return path + ".schema-" + std::to_string(from_version) + ".bak";
}

Status BackupDatabaseTo(Database& source, const std::string& to, bool overwrite) {
  std::error_code ec;
  if (!overwrite && fs::exists(to, ec)) {
    return Status::FailedPrecondition("'" + to + "' exists: not overwritten (--force replaces it)");
  }
  const std::string partial = to + ".partial-" + std::to_string(getpid());
  RemoveDatabaseFiles(partial);
  sqlite3* dest = nullptr;
  auto fail = [&](const std::string& what) {
    std::string message = "backing '" + source.path() + "' up to '" + to + "': " + what;
    if (dest != nullptr) {
      message += ": " + std::string(sqlite3_errmsg(dest));
      sqlite3_close(dest);
      dest = nullptr;
    }
    RemoveDatabaseFiles(partial);
    return Status::IoError(message);
  };
  if (sqlite3_open_v2(partial.c_str(), &dest, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    return fail("cannot create '" + partial + "'");
  }
  sqlite3_backup* backup = sqlite3_backup_init(dest, "main", source.handle(), "main");
  if (backup == nullptr) return fail("cannot start the backup");
  // Every page in one step: one read transaction on the source, so one state of the campaign. BUSY
  // or LOCKED (a writer holding a lock the reader needs for an instant): retry for up to ~30 s.
  int rc = SQLITE_OK;
  for (int attempt = 0; attempt < 3000; ++attempt) {
    rc = sqlite3_backup_step(backup, -1);
    if (rc != SQLITE_BUSY && rc != SQLITE_LOCKED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const int finished = sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) return fail(std::string("copying failed (") + sqlite3_errstr(rc) + ")");
  if (finished != SQLITE_OK) return fail("finishing the copy failed");
  // Closing checkpoints the copy's own WAL into its main file: one self-contained file.
  if (sqlite3_close(dest) != SQLITE_OK) return fail("closing the copy failed");
  dest = nullptr;
  // An overwritten file's -wal would be replayed onto the copy: gone before the copy takes its name.
  for (const char* suffix : {"-wal", "-shm"}) fs::remove(to + suffix, ec);
  fs::rename(partial, to, ec);
  if (ec) return fail("renaming '" + partial + "' to '" + to + "': " + ec.message());
  RemoveDatabaseFiles(partial);  // (any -wal or -shm left of the partial name)
  return Status::Ok();
}

Status BackupDatabaseFile(const std::string& from, const std::string& to, bool overwrite) {
  std::error_code ec;
  if (!fs::is_regular_file(from, ec)) return Status::NotFound("no database at '" + from + "'");
  if (fs::equivalent(from, to, ec)) return Status::InvalidArgument("'" + to + "' is the database itself");
  auto db = Database::Open(from, Database::Mode::kReadOnly);
  if (!db.ok()) return db.status();
  return BackupDatabaseTo(db.value(), to, overwrite);
}

}  // namespace chainlab
