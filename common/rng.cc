#include "common/rng.h"

namespace chainlab {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t DeriveSeed(std::uint64_t campaign_seed, std::uint64_t run, std::uint64_t generation,
                         SeedPurpose purpose) {
  std::uint64_t h = SplitMix64(campaign_seed);
  h = SplitMix64(h ^ run);
  h = SplitMix64(h ^ generation);
  return SplitMix64(h ^ static_cast<std::uint64_t>(purpose));
}

}  // namespace chainlab
