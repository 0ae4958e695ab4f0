#include "store/campaign_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace chainlab {

CampaignLock::~CampaignLock() { close(fd_); }  // releases the flock

Result<std::unique_ptr<CampaignLock>> CampaignLock::Acquire(const std::string& db_path) {
  const std::string path = db_path + ".writer.lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError("cannot open the lock file '" + path + "': " + std::strerror(errno));
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char holder[32] = {0};
    const ssize_t n = pread(fd, holder, sizeof holder - 1, 0);
    close(fd);
    if (error != EWOULDBLOCK) {
      return Status::IoError("cannot lock '" + path + "': " + std::strerror(error));
    }
    std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "unknown";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    return Status::FailedPrecondition("database '" + db_path + "' is being written by another chainlab (pid " + pid +
                                      ", a master or a grow; lock file " + path +
                                      "): stop it first (SIGTERM: it commits and exits)");
  }
  // Best effort: without the pid the lock still holds, only a refused writer's message is poorer.
  const std::string pid = std::to_string(getpid()) + "\n";
  (void)!ftruncate(fd, 0);
  (void)!pwrite(fd, pid.data(), pid.size(), 0);
  return std::unique_ptr<CampaignLock>(new CampaignLock(fd));
}

}  // namespace chainlab
