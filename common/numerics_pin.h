// Pinning glibc's choice of libm code, so that every x86-64 CPU computes the same bits (README,
// "Determinism"). glibc chooses its exp, sin, cos, atan2, acos, asin, sincos, pow... per CPU when a
// process loads (IFUNCs): on a CPU with FMA and AVX2 it takes variants that round differently from
// the baseline SSE2 code an older CPU runs. Our controller calls exp, the scripted gaits sin and cos,
// and Debian's libode calls acos, asin, atan2 and sincos. The choice is made before main(), from the
// GLIBC_TUNABLES environment variable, so the only way to change it is to start the process with the
// mask set: PinNumerics() re-executes the program once (the same pid) with the mask merged into
// whatever GLIBC_TUNABLES already holds. Every chainlab process (master, worker supervisor, evaluator)
// is a `chainlab` executable, and its children inherit the environment, so all of them compute with
// the baseline code: what a CPU without AVX or FMA computes, on every CPU.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "common/status.h"

namespace chainlab {

// The tunable, and the CPU features our processes mask: glibc 2.33+'s names (Debian 12 has 2.36) and
// the `_Usable` names of glibc 2.26-2.32 (a glibc ignores names it does not know).
inline constexpr std::string_view kHwcapsTunable = "glibc.cpu.hwcaps";
inline constexpr std::array<std::string_view, 8> kMaskedCpuFeatures = {
    "-AVX2", "-FMA", "-FMA4", "-AVX", "-AVX2_Usable", "-FMA_Usable", "-FMA4_Usable", "-AVX_Usable"};

// Set to 1 to keep glibc's own choice (benchmarks measure the pin's cost with it). A worker so started
// on a CPU with FMA or AVX2 gives other bits, and a campaign refuses it at the door (its numerics
// fingerprint differs).
inline constexpr const char* kNativeLibmVariable = "CHAINLAB_NATIVE_LIBM";

// True if `tunables` (GLIBC_TUNABLES's value, or nullopt if unset) masks every feature above.
bool TunablesPinNumerics(const std::optional<std::string_view>& tunables);

// `tunables` with every feature above added to its glibc.cpu.hwcaps entry (one is appended if there
// is none); its other tunables are kept as they are, in their order.
std::string MergeNumericsTunables(const std::optional<std::string_view>& tunables);

// Whether this process's libm choice is pinned: the environment's GLIBC_TUNABLES masks every feature
// (it was set when the process started: glibc reads it only then).
bool NumericsPinned();

// Call first in main(). If this process is not pinned (and CHAINLAB_NATIVE_LIBM is not 1), sets
// GLIBC_TUNABLES to the merged value and re-executes itself (SelfExecutable()) with `argv`: it returns only if it
// need not, or if the exec failed (the error, naming why; the process then runs unpinned, and its
// numerics fingerprint says so). A process that was re-executed and is still not pinned (a glibc
// that drops the variable) is not re-executed again.
Status PinNumerics(char** argv);

}  // namespace chainlab
