// Who owns a file: a user and a group, named as chown(1) names them ("USER" or "USER:GROUP", names or
// numeric ids), for `chainlab keygen --owner`, which writes a key as root for the account that will
// read it (docs/security.md, "Who reads each key").
#pragma once

#include <string>
#include <string_view>

#include <sys/types.h>

#include "common/status.h"

namespace chainlab {

struct FileOwner {
  uid_t uid = 0;
  gid_t gid = 0;
  std::string text;  // as given, for messages
};

// "USER" (the group is USER's primary group) or "USER:GROUP"; each a name of this machine's user
// and group databases or a decimal id. An error names what is unknown or malformed.
Result<FileOwner> ParseFileOwner(std::string_view spec);

// Whether this process may give files to `owner` (chown(2) needs CAP_CHOWN unless the owner is this
// process's user and a group it is in): "" if so, else why not. Checked before anything is written.
std::string FileOwnerProblem(const FileOwner& owner);

// chown(2) of `path` to `owner`; an error names the file, the owner and the system's reason.
Status GiveFileTo(const std::string& path, const FileOwner& owner);

}  // namespace chainlab
