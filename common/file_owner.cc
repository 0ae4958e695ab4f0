#include "common/file_owner.h"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <vector>

namespace chainlab {
namespace {

// A decimal id, or nothing if `text` is not one.
bool ParseId(std::string_view text, unsigned long* id) {
  if (text.empty()) return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), *id);
  return error == std::errc() && end == text.data() + text.size();
}

// The reentrant lookups want a caller's buffer; this size holds any sane entry.
constexpr std::size_t kLookupBuffer = 16384;

}  // namespace

Result<FileOwner> ParseFileOwner(std::string_view spec) {
  const std::size_t colon = spec.find(':');
  const std::string_view user = spec.substr(0, colon);
  const std::string_view group = colon == std::string_view::npos ? std::string_view() : spec.substr(colon + 1);
  if (user.empty() || (colon != std::string_view::npos && group.empty())) {
    return Status::InvalidArgument("not USER or USER:GROUP: '" + std::string(spec) + "'");
  }
  FileOwner owner;
  owner.text = std::string(spec);
  std::vector<char> buffer(kLookupBuffer);

  passwd pw{};
  passwd* found_user = nullptr;
  const std::string user_name(user);
  unsigned long id = 0;
  if (ParseId(user, &id)) {
    owner.uid = static_cast<uid_t>(id);
    getpwuid_r(owner.uid, &pw, buffer.data(), buffer.size(), &found_user);
  } else {
    getpwnam_r(user_name.c_str(), &pw, buffer.data(), buffer.size(), &found_user);
    if (found_user == nullptr) return Status::NotFound("no user '" + user_name + "' on this machine");
    owner.uid = pw.pw_uid;
  }

  if (group.empty()) {
    if (found_user == nullptr) {
      return Status::InvalidArgument("user id " + user_name + " has no entry here to take a group from: give USER:GROUP");
    }
    owner.gid = pw.pw_gid;
    return owner;
  }
  const std::string group_name(group);
  if (ParseId(group, &id)) {
    owner.gid = static_cast<gid_t>(id);
    return owner;
  }
  ::group gr{};
  ::group* found_group = nullptr;
  getgrnam_r(group_name.c_str(), &gr, buffer.data(), buffer.size(), &found_group);
  if (found_group == nullptr) return Status::NotFound("no group '" + group_name + "' on this machine");
  owner.gid = gr.gr_gid;
  return owner;
}

std::string FileOwnerProblem(const FileOwner& owner) {
  if (geteuid() == 0) return "";
  if (owner.uid != geteuid()) {
    return "only root can give a file to another user (" + owner.text + "): run it as root, or without --owner";
  }
  if (owner.gid == getegid()) return "";
  std::vector<gid_t> groups(static_cast<std::size_t>(getgroups(0, nullptr)) + 1);
  const int n = getgroups(static_cast<int>(groups.size()), groups.data());
  for (int i = 0; i < n; ++i) {
    if (groups[static_cast<std::size_t>(i)] == owner.gid) return "";
  }
  return "this user is not in the group of " + owner.text + ": only root can give a file to it";
}

Status GiveFileTo(const std::string& path, const FileOwner& owner) {
  if (chown(path.c_str(), owner.uid, owner.gid) != 0) {
    return Status::IoError("cannot give " + path + " to " + owner.text + ": " + std::strerror(errno));
  }
  return Status::Ok();
}

}  // namespace chainlab
