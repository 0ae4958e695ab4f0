#include "proto/curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <zmq.h>

#include "common/read_file.h"
#include "common/text.h"

namespace chainlab {
namespace {

constexpr std::string_view kZ85Alphabet =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

std::string Where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

// Key files and allow-lists are small: anything larger is not one (and /dev/zero never ends).
constexpr std::uintmax_t kMaxKeyFileBytes = 1 << 20;

Result<std::string> ReadWholeFile(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) return Status::InvalidArgument(path + " is a folder, not a key file");
  if (std::filesystem::exists(path, error) && !std::filesystem::is_regular_file(path, error)) {
    return Status::InvalidArgument(path + " is not a regular file");
  }
  if (const std::uintmax_t size = std::filesystem::file_size(path, error); !error && size > kMaxKeyFileBytes) {
    return Status::InvalidArgument(path + " is " + std::to_string(size) +
                                   " bytes: too large for a key file or allow-list");
  }
  return ReadFileText(path);
}

// Writes `text` to a new temporary file beside `path` with `mode` (whatever the umask), synced.
Result<std::string> WriteTemporary(const std::string& path, const std::string& text, mode_t mode) {
  std::string temporary = path + ".partial-XXXXXX";
  const int fd = mkstemp(temporary.data());
  if (fd < 0) return Status::IoError("cannot create a file beside " + path + ": " + std::strerror(errno));
  bool ok = fchmod(fd, mode) == 0;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = ok && fsync(fd) == 0;
  const int saved = errno;
  ok = (close(fd) == 0) && ok;
  if (!ok) {
    unlink(temporary.c_str());
    return Status::IoError("cannot write " + path + ": " + std::strerror(saved));
  }
  return temporary;
}

// Moves a temporary file to `path`: replacing what is there with `force`, else only if nothing is.
Status Install(const std::string& temporary, const std::string& path, bool force) {
  int rc = force ? rename(temporary.c_str(), path.c_str()) : link(temporary.c_str(), path.c_str());
  int saved = errno;
  if (!force && rc != 0 && (saved == EPERM || saved == EOPNOTSUPP)) {
    // A file system without hard links: check, then rename (not atomic, but keygen is run by hand).
    struct stat info;
    if (lstat(path.c_str(), &info) == 0) {
      saved = EEXIST;
    } else {
      rc = rename(temporary.c_str(), path.c_str());
      saved = errno;
      if (rc == 0) return Status::Ok();
    }
  }
  if (!force || rc != 0) unlink(temporary.c_str());
  if (rc == 0) return Status::Ok();
  if (saved == EEXIST) return Status::FailedPrecondition(path + " exists; add --force to replace it");
  return Status::IoError("cannot write " + path + ": " + std::strerror(saved));
}

// Adds the keys of one list file to `keys` (skipping those in `seen`).
Status ReadListFile(const std::string& path, std::vector<std::string>& keys, std::set<std::string>& seen) {
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  std::istringstream in(text.value());
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const std::string content = std::string(TrimSpace(line));
    if (content.empty() || content.front() == '#') continue;
    if (std::string problem = Z85KeyProblem(content); !problem.empty()) {
      return Status::InvalidArgument(Where(path, number) + ": not a public key: the line " + problem);
    }
    if (seen.insert(content).second) keys.push_back(content);
  }
  return Status::Ok();
}

}  // namespace

bool CurveAvailable() { return zmq_has("curve") == 1; }

std::string Z85EncodeKey(std::string_view binary) {
  char text[kZ85KeyLength + 1] = {0};
  if (binary.size() != kCurveKeyBytes) return "";
  zmq_z85_encode(text, reinterpret_cast<const uint8_t*>(binary.data()), binary.size());
  return text;
}

std::string Z85KeyProblem(std::string_view text) {
  if (text.size() != kZ85KeyLength) {
    return "is " + std::to_string(text.size()) + " characters, a Z85 key is " + std::to_string(kZ85KeyLength);
  }
  for (std::size_t group = 0; group < kZ85KeyLength; group += 5) {
    std::uint64_t value = 0;
    for (std::size_t i = group; i < group + 5; ++i) {
      const std::size_t digit = kZ85Alphabet.find(text[i]);
      if (digit == std::string_view::npos) {
        return "holds '" + std::string(1, text[i]) + "' (character " + std::to_string(i + 1) + "), not a Z85 character";
      }
      value = value * 85 + digit;
    }
    if (value > 0xffffffffu)
      return "is not valid Z85 (characters " + std::to_string(group + 1) + "-" + std::to_string(group + 5) +
             " overflow 32 bits)";
  }
  return "";
}

Result<CurveKeyPair> GenerateKeyPair() {
  if (!CurveAvailable()) return Status::FailedPrecondition("this libzmq was built without CURVE support");
  char public_key[kZ85KeyLength + 1] = {0}, secret_key[kZ85KeyLength + 1] = {0};
  if (zmq_curve_keypair(public_key, secret_key) != 0) {
    return Status::Internal(std::string("zmq_curve_keypair failed: ") + zmq_strerror(zmq_errno()));
  }
  return CurveKeyPair{public_key, secret_key};
}

Status WriteKeyPairFiles(const std::string& out_base, const CurveKeyPair& keys, bool force) {
  const std::string pub = out_base + ".pub", key = out_base + ".key";
  if (!force) {
    for (const std::string& path : {pub, key}) {
      struct stat info;
      if (lstat(path.c_str(), &info) == 0)
        return Status::FailedPrecondition(path + " exists; add --force to replace it");
    }
  }
  const std::string key_text =
      "# chainlab CURVE key pair (chainlab keygen; format in docs/security.md).\n"
      "# SECRET: keep this file on the machine that uses it, mode 0600. Share only " +
      std::filesystem::path(pub).filename().string() + ".\n" + "public = " + keys.public_z85 + "\n" +
      "secret = " + keys.secret_z85 + "\n";
  auto key_tmp = WriteTemporary(key, key_text, 0600);
  if (!key_tmp.ok()) return key_tmp.status();
  auto pub_tmp = WriteTemporary(pub, keys.public_z85 + "\n", 0644);
  if (!pub_tmp.ok()) {
    unlink(key_tmp.value().c_str());
    return pub_tmp.status();
  }
  // A pair is installed whole or not at all: the .pub first, then the .key. If the .key fails,
  // the .pub is put back as it was: without `force` the one just made is removed; with it, the
  // old one (read beforehand) is written back, or the new one removed if there was none. A
  // mismatched pair (a .pub that is not the .key's) is thus never left behind.
  std::optional<std::string> old_pub;  // with force: the .pub being replaced, if any
  if (force) {
    struct stat info;
    if (lstat(pub.c_str(), &info) == 0) {
      auto text = ReadWholeFile(pub);
      if (!text.ok()) {
        unlink(key_tmp.value().c_str());
        unlink(pub_tmp.value().c_str());
        return Status::IoError("cannot replace " + pub + ": " + text.status().message());
      }
      old_pub = text.value();
    }
  }
  if (Status s = Install(pub_tmp.value(), pub, force); !s.ok()) {
    unlink(key_tmp.value().c_str());
    return s;
  }
  if (Status s = Install(key_tmp.value(), key, force); !s.ok()) {
    if (!old_pub) {
      unlink(pub.c_str());  // the .pub just made
      return s;
    }
    auto restore = WriteTemporary(pub, *old_pub, 0644);
    if (!restore.ok() || rename(restore.value().c_str(), pub.c_str()) != 0) {
      if (restore.ok()) unlink(restore.value().c_str());
      unlink(pub.c_str());  // no .pub rather than one of another pair
      return Status::IoError(s.message() + "; and the previous " + pub + " could not be restored: removed it");
    }
    return s;
  }
  return Status::Ok();
}

Result<CurveKeyPair> ReadKeyPairFile(const std::string& path) {
  auto text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  CurveKeyPair keys;
  std::istringstream in(text.value());
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const std::string content = std::string(TrimSpace(line));
    if (content.empty() || content.front() == '#') continue;
    const std::size_t equals = content.find('=');
    // The first '=' separates: a name never holds one (a Z85 key may).
    const std::string name =
        equals == std::string::npos ? "" : std::string(TrimSpace(std::string_view(content).substr(0, equals)));
    if (name != "public" && name != "secret") {
      if (Z85KeyProblem(content).empty()) {
        return Status::InvalidArgument(
            Where(path, number) + ": a bare public key: this is a .pub file, the key pair is the .key file beside it");
      }
      return Status::InvalidArgument(
          Where(path, number) +
          ": expected `public = <z85 key>` or `secret = <z85 key>` (a key file from chainlab keygen)");
    }
    const std::string value = std::string(TrimSpace(std::string_view(content).substr(equals + 1)));
    if (std::string problem = Z85KeyProblem(value); !problem.empty()) {
      return Status::InvalidArgument(Where(path, number) + ": the " + name + " key " + problem);
    }
    std::string& slot = name == "public" ? keys.public_z85 : keys.secret_z85;
    if (!slot.empty()) return Status::InvalidArgument(Where(path, number) + ": a second " + name + " key");
    slot = value;
  }
  if (keys.public_z85.empty() || keys.secret_z85.empty()) {
    return Status::InvalidArgument(path + ": no " + std::string(keys.secret_z85.empty() ? "secret" : "public") +
                                   " key (is this a .pub file? the key pair is the .key file)");
  }
  char derived[kZ85KeyLength + 1] = {0};
  if (zmq_curve_public(derived, keys.secret_z85.c_str()) != 0) {
    return Status::FailedPrecondition(path + ": cannot derive the public key: " + zmq_strerror(zmq_errno()) +
                                      (CurveAvailable() ? "" : " (this libzmq lacks CURVE)"));
  }
  if (keys.public_z85 != derived) {
    return Status::InvalidArgument(path + ": the public key is not the one of the secret key (a mixed-up pair?)");
  }
  return keys;
}

std::string KeyFilePermissionProblem(const std::string& path) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0 || (info.st_mode & 077) == 0) return "";
  char mode[8];
  std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(info.st_mode & 07777));
  return path + " holds a secret key but is accessible to others (mode " + mode + "); chmod 600 " + path;
}

Result<std::vector<std::string>> ReadAllowList(const std::string& path) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(path, error)) {
      if (entry.path().extension() == ".pub" && !entry.is_directory()) files.push_back(entry.path().string());
    }
    if (error) return Status::IoError("cannot list " + path + ": " + error.message());
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) {
      if (Status s = ReadListFile(file, keys, seen); !s.ok()) return s;
    }
    if (keys.empty()) return Status::InvalidArgument("allow-list folder " + path + " holds no *.pub file with a key");
    return keys;
  }
  if (Status s = ReadListFile(path, keys, seen); !s.ok()) return s;
  if (keys.empty())
    return Status::InvalidArgument("allow-list " + path + " holds no key (only blank lines or comments)");
  return keys;
}

std::string AllowListSignature(const std::string& path) {
  auto describe = [](const std::string& file) {
    struct stat info;
    if (stat(file.c_str(), &info) != 0) return std::string();
    return file + ":" + std::to_string(info.st_size) + ":" + std::to_string(info.st_mtim.tv_sec) + "." +
           std::to_string(info.st_mtim.tv_nsec) + ";";
  };
  std::string signature = describe(path);
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    std::vector<std::string> files;
    for (const auto& entry : std::filesystem::directory_iterator(path, error)) {
      if (entry.path().extension() == ".pub") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
    for (const std::string& file : files) signature += describe(file);
  }
  return signature;
}

Result<std::string> ReadPublicKeyFile(const std::string& path) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  if (Status s = ReadListFile(path, keys, seen); !s.ok()) return s;
  if (keys.size() != 1) {
    return Status::InvalidArgument(path + ": expected one public key, found " + std::to_string(keys.size()));
  }
  return keys.front();
}

}  // namespace chainlab
