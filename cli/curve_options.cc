#include "cli/curve_options.h"

#include <spdlog/spdlog.h>

namespace chainlab {
namespace {

// The pair of flags (own key pair file, other side's keys) that go together: an error if only one
// of them is given, or if libzmq cannot do CURVE; else the key pair read from `key_file`.
Result<CurveKeyPair> ReadOwnKeyPair(const std::string& key_flag, const std::string& key_file,
                                    const std::string& other_flag, const std::string& other_path,
                                    const std::string& why_together) {
  if (key_file.empty() || other_path.empty()) {
    return Status::InvalidArgument(
        (key_file.empty() ? other_flag + " needs " + key_flag : key_flag + " needs " + other_flag) + " (" +
        why_together + ")");
  }
  if (!CurveAvailable()) {
    return Status::FailedPrecondition(
        "this libzmq was built without CURVE support (zmq_has(\"curve\") is false): " + key_flag + " cannot work");
  }
  auto pair = ReadKeyPairFile(key_file);
  if (!pair.ok()) return Status::InvalidArgument(key_flag + ": " + pair.status().message());
  if (std::string problem = KeyFilePermissionProblem(key_file); !problem.empty()) spdlog::warn("{}", problem);
  return pair;
}

}  // namespace

Result<std::optional<CurveServerKeys>> LoadCurveServerKeys(const std::string& curve_secret, const std::string& allow) {
  if (curve_secret.empty() && allow.empty()) return std::optional<CurveServerKeys>();
  auto pair = ReadOwnKeyPair("--curve-key", curve_secret, "--allow", allow,
                             "the master's key pair and the allow-list of worker public keys go together");
  if (!pair.ok()) return pair.status();
  auto allowed = ReadAllowList(allow);
  if (!allowed.ok()) return Status::InvalidArgument("--allow: " + allowed.status().message());
  spdlog::info("CURVE: master public key {}; {} worker key(s) allowed from {}", pair.value().public_z85,
               allowed.value().size(), allow);
  return std::optional<CurveServerKeys>(CurveServerKeys{pair.value().secret_z85, std::move(allowed.value()), allow});
}

Result<std::optional<CurveClientKeys>> LoadCurveClientKeys(const std::string& curve_key,
                                                           const std::string& server_public) {
  if (curve_key.empty() && server_public.empty()) return std::optional<CurveClientKeys>();
  auto pair = ReadOwnKeyPair("--curve-key", curve_key, "--server-public", server_public,
                             "this worker's key pair and the master's public key go together");
  if (!pair.ok()) return pair.status();
  auto server = ReadPublicKeyFile(server_public);
  if (!server.ok()) return Status::InvalidArgument("--server-public: " + server.status().message());
  return std::optional<CurveClientKeys>(
      CurveClientKeys{pair.value().public_z85, pair.value().secret_z85, server.value()});
}

}  // namespace chainlab
