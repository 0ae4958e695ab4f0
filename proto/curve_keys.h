// CurveZMQ keys on disk (docs/security.md): the key files `chainlab keygen` writes, the allow-list
// of worker public keys a master reads, and the checks on Z85 text. Every key here is held as its
// 40-character Z85 text, the form libzmq's socket options and the files use.
//
// File formats (docs/security.md is the prose reference):
//   NAME.pub  one line: the Z85 public key (40 characters) and a newline. Mode 0644.
//   NAME.key  `#` comment lines, then `public = <z85>` and `secret = <z85>` (spaces around `=`
//             optional, in either order, each exactly once). Mode 0600.
//   allow-list: a file of Z85 public keys, one per line; blank lines and lines starting with `#`
//             are ignored (so a .pub file is a one-key list); or a folder, whose every `*.pub`
//             file is such a list (other files are ignored).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace chainlab {

inline constexpr std::size_t kZ85KeyLength = 40;   // characters of a Z85-encoded CURVE key
inline constexpr std::size_t kCurveKeyBytes = 32;  // bytes of a binary CURVE key

struct CurveKeyPair {
  std::string public_z85;  // 40 characters
  std::string secret_z85;  // 40 characters
};

// The master's side: traffic encrypted, and only workers whose public key is in `allowed` get past
// the handshake (master/zap_handler.h).
struct CurveServerKeys {
  std::string secret_z85;            // the master's secret key
  std::vector<std::string> allowed;  // worker public keys; not empty
  std::string allow_path;            // where `allowed` was read from (re-read when it changes), or ""
};

// An evaluator's side: its own key pair, and the master's public key, which it checks the master
// against.
struct CurveClientKeys {
  std::string public_z85;
  std::string secret_z85;
  std::string server_public_z85;
};

// True if this libzmq was built with CURVE (zmq_has("curve")); without it no key option works.
bool CurveAvailable();

// The Z85 text of a 32-byte binary key (as ZAP hands the client's key over). REQUIRES: 32 bytes.
std::string Z85EncodeKey(std::string_view binary);

// "" if `text` is a valid Z85 CURVE key (40 characters of the Z85 alphabet), else what is wrong
// with it, e.g. "is 39 characters, a key is 40".
std::string Z85KeyProblem(std::string_view text);

// A fresh key pair from zmq_curve_keypair. Fails only if libzmq lacks CURVE.
Result<CurveKeyPair> GenerateKeyPair();

// Writes `out_base`.pub (mode 0644) and `out_base`.key (mode 0600). Without `force`, fails if
// either file exists and leaves both untouched; with it, replaces them. The folder must exist.
// On failure no half-written key file is left behind under either name, and neither is a
// mismatched pair: the .pub is installed first and put back as it was if the .key fails.
Status WriteKeyPairFiles(const std::string& out_base, const CurveKeyPair& keys, bool force);

// Reads a NAME.key file. Fails (naming the file and, for bad content, the line) if it cannot be
// read, a line is neither a comment nor `public = ...`/`secret = ...`, a key is missing,
// repeated or not valid Z85, or the public key is not the one the secret key gives.
Result<CurveKeyPair> ReadKeyPairFile(const std::string& path);

// "" if the secret key file `path` is accessible to its owner only (no group or other bits, as
// keygen writes it); else a warning naming the file and its mode, for the caller to log. The key
// is still usable: refusing would break shared set-ups that protect the folder instead.
std::string KeyFilePermissionProblem(const std::string& path);

// Reads an allow-list (a file or a folder of *.pub files, see above): the distinct keys, in the
// order first seen (folder entries in name order). Fails, naming the file and line, on a line
// that is not a valid key; and fails if the list holds no key at all.
Result<std::vector<std::string>> ReadAllowList(const std::string& path);

// What an allow-list looks like on disk now (names, sizes and modification times of the file, or of
// the folder and its *.pub files): equal strings mean nothing changed. "" if it cannot be read.
std::string AllowListSignature(const std::string& path);

// Reads a file holding exactly one public key in the allow-list format (e.g. MASTER.pub).
Result<std::string> ReadPublicKeyFile(const std::string& path);

}  // namespace chainlab
