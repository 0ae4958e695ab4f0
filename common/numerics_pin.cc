#include "common/numerics_pin.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/self_executable.h"

namespace chainlab {
namespace {

// Set before the re-exec, so that a process that is still not pinned after it does not loop.
constexpr const char* kReexecGuard = "CHAINLAB_NUMERICS_REEXEC";

std::vector<std::string> Split(std::string_view text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find(separator, start), text.size());
    parts.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

std::string Join(const std::vector<std::string>& parts, char separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += separator;
    out += parts[i];
  }
  return out;
}

// The value of `entry` if it is `glibc.cpu.hwcaps=VALUE`.
std::optional<std::string> HwcapsValue(const std::string& entry) {
  const std::string prefix = std::string(kHwcapsTunable) + "=";
  if (entry.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  return entry.substr(prefix.size());
}

std::optional<std::string_view> Environment(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr) return std::nullopt;
  return std::string_view(value);
}

}  // namespace

bool TunablesPinNumerics(const std::optional<std::string_view>& tunables) {
  if (!tunables) return false;
  std::vector<std::string> masked;
  for (const std::string& entry : Split(*tunables, ':')) {
    if (auto value = HwcapsValue(entry)) {
      for (std::string& feature : Split(*value, ',')) masked.push_back(std::move(feature));
    }
  }
  return std::all_of(kMaskedCpuFeatures.begin(), kMaskedCpuFeatures.end(), [&](std::string_view feature) {
    return std::find(masked.begin(), masked.end(), feature) != masked.end();
  });
}

std::string MergeNumericsTunables(const std::optional<std::string_view>& tunables) {
  std::vector<std::string> entries;
  if (tunables && !tunables->empty()) entries = Split(*tunables, ':');
  auto hwcaps = std::find_if(entries.begin(), entries.end(),
                             [](const std::string& entry) { return HwcapsValue(entry).has_value(); });
  std::vector<std::string> features;
  if (hwcaps != entries.end()) {
    const std::string value = *HwcapsValue(*hwcaps);
    if (!value.empty()) features = Split(value, ',');
  }
  for (std::string_view feature : kMaskedCpuFeatures) {
    if (std::find(features.begin(), features.end(), feature) == features.end()) features.emplace_back(feature);
  }
  const std::string entry = std::string(kHwcapsTunable) + "=" + Join(features, ',');
  if (hwcaps != entries.end()) *hwcaps = entry;
  else entries.push_back(entry);
  return Join(entries, ':');
}

bool NumericsPinned() { return TunablesPinNumerics(Environment("GLIBC_TUNABLES")); }

Status PinNumerics(char** argv) {
  if (NumericsPinned()) {
    unsetenv(kReexecGuard);  // pinned: its children need no guard
    return Status::Ok();
  }
  if (Environment(kNativeLibmVariable) == std::optional<std::string_view>("1")) return Status::Ok();
  if (Environment(kReexecGuard)) {
    return Status::FailedPrecondition(
        "GLIBC_TUNABLES did not survive re-executing chainlab: this process computes with glibc's own choice of "
        "libm code for this CPU");
  }
  const std::string merged = MergeNumericsTunables(Environment("GLIBC_TUNABLES"));
  if (setenv("GLIBC_TUNABLES", merged.c_str(), 1) != 0 || setenv(kReexecGuard, "1", 1) != 0) {
    return Status::Internal(std::string("cannot set GLIBC_TUNABLES: ") + std::strerror(errno));
  }
  const std::string self = SelfExecutable();  // in a bundle, its launcher (common/self_executable.h)
  execv(self.c_str(), argv);
  const int error = errno;
  unsetenv(kReexecGuard);
  return Status::Internal("cannot re-execute " + self + " to pin glibc's libm choice: " +
                          std::strerror(error));
}

}  // namespace chainlab
