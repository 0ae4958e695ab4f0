#include "cli/version_text.h"

#include <cstdlib>

#include "common/host.h"
#include "common/numerics_pin.h"
#include "common/self_executable.h"
#include "common/version.h"
#include "store/schema.h"
#include "worker/model_description.h"

namespace chainlab {

std::string VersionText(const Result<std::string>& numerics) {
  std::string out = std::string("chainlab ") + kChainlabVersion + " (" + CHAINLAB_BUILD_TYPE + " build)\n";
  out += "protocol " + std::to_string(kProtocolVersion) + ", database schema " + std::to_string(kSchemaVersion) + "\n";
  out += "model fingerprint " + ModelFingerprint() + "\n";
  out += "numerics fingerprint " + (numerics.ok() ? numerics.value() : "unknown: " + numerics.status().message()) + "\n";
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  out += "cpu " + CpuDescription() + "; glibc's libm choice " +
         (NumericsPinned() ? std::string("pinned to the baseline code (GLIBC_TUNABLES=") + tunables + ")"
                           : std::string("NOT pinned (") + kNativeLibmVariable + " set or the re-exec failed)") +
         "\n";
  const std::string bundle = BundleName();
  out += bundle.empty() ? std::string("not a bundle: the machine's own libraries\n")
                        : "bundle " + bundle + ": its own loader and libraries (deploy/bundle/README.md)\n";
  return out;
}

}  // namespace chainlab
