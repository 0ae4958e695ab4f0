// Which program this process is, for running it again: the numerics pin's re-exec, `chainlab run`
// starting its workers, the report and the dashboard calling `chainlab replay`, and finding the
// files installed beside it (share/chainlab/...).
//
// An installed or built chainlab is /proc/self/exe. In a bundle (deploy/bundle/README.md) the
// program runs under the bundle's own loader, so /proc/self/exe is that loader; the bundle's
// launcher, bin/chainlab, says where it is in $CHAINLAB_SELF, and every self-exec goes through it.
#pragma once

#include <string>

namespace chainlab {

// The environment variable the bundle's launcher sets to its own path.
inline constexpr const char* kSelfVariable = "CHAINLAB_SELF";
// A bundle's name file, at its root (beside bin/ and lib/): one line, e.g.
// "chainlab-0.2.0-59adc15-x86_64 (Debian 12 libraries, glibc 2.36)".
inline constexpr const char* kBundleNameFile = "BUNDLE";

// The path to execute to run this chainlab again: $CHAINLAB_SELF when this process runs inside the
// bundle it names (its /proc/self/exe is that bundle's lib/ loader), else /proc/self/exe's target
// (a $CHAINLAB_SELF inherited by an unbundled chainlab is ignored). "chainlab" (found on the PATH)
// if /proc is not mounted.
std::string SelfExecutable();

// The bundle's name (its BUNDLE file's first line) when this process runs in a bundle, else "".
std::string BundleName();

}  // namespace chainlab
