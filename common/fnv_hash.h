// FNV-1a, 64 bits: the one non-cryptographic hash chainlab uses (the model fingerprint, the lineage
// hash of a campaign database, the null evaluator's synthetic fitness). Stable across builds and
// machines: it hashes bytes in the order they are added.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace chainlab {

class Fnv1a64 {
 public:
  void Add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) hash_ = (hash_ ^ p[i]) * 0x100000001b3ull;
  }
  void Add(std::string_view text) { Add(text.data(), text.size()); }
  std::uint64_t value() const { return hash_; }
  // 16 lower-case hex digits.
  std::string Hex() const {
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash_));
    return buffer;
  }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

}  // namespace chainlab
