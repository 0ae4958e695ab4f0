#include "common/self_executable.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace chainlab {
namespace {

namespace fs = std::filesystem;

// The bundle's root (the folder of bin/ and lib/) if this process is the bundle's loader running
// chainlab for the launcher named by $CHAINLAB_SELF; empty otherwise.
fs::path BundleRoot() {
  const char* self = std::getenv(kSelfVariable);
  if (self == nullptr || *self == '\0') return {};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  const fs::path root = fs::path(self).parent_path().parent_path();
  const fs::path lib = fs::weakly_canonical(root / "lib", ec);
  if (ec || exe.parent_path() != lib || exe.filename().string().rfind("ld-", 0) != 0) return {};
  return root;
}

}  // namespace

std::string SelfExecutable() {
  if (!BundleRoot().empty()) return std::getenv(kSelfVariable);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "chainlab" : exe.string();
}

std::string BundleName() {
  const fs::path root = BundleRoot();
  if (root.empty()) return "";
  std::ifstream in(root / kBundleNameFile);
  std::string line;
  std::getline(in, line);
  return line.empty() ? "unnamed bundle at " + root.string() : line;
}

}  // namespace chainlab
