// Helpers shared by the unit tests (tests/*): substring assertions, genome comparison, and a scratch
// directory per test that is removed afterwards.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "common/genome.h"
#include "common/morphology.h"
#include "common/rng.h"

namespace chainlab::testing {

// The standard quadruped's genome shape (209 genes).
inline GenomeShape Quadruped() { return GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard); }

// A random quadruped genome inside the paper's ranges, drawn with `seed`.
inline Genome ValidQuadruped(std::uint64_t seed = 3) {
  Rng rng(seed);
  return RandomGenome(Quadruped(), PaperRanges(), rng);
}

// Passes if `text` contains `part`; the failure shows both.
inline ::testing::AssertionResult Contains(std::string_view text, std::string_view part) {
  if (text.find(part) != std::string_view::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// Genome::operator== is declared defaulted but GenomeShape has no operator==, so genomes are
// compared here: shape and genes, bit for bit (operator== on doubles; no NaNs in these tests).
inline ::testing::AssertionResult SameGenome(const Genome& a, const Genome& b) {
  if (a.shape().neurons != b.shape().neurons || a.shape().sensors != b.shape().sensors) {
    return ::testing::AssertionFailure() << "shapes differ: " << a.shape().neurons << "/" << a.shape().sensors << " vs "
                                         << b.shape().neurons << "/" << b.shape().sensors;
  }
  if (a.genes().size() != b.genes().size()) return ::testing::AssertionFailure() << "sizes differ";
  for (std::size_t i = 0; i < a.genes().size(); ++i) {
    if (a.genes()[i] != b.genes()[i]) {
      return ::testing::AssertionFailure() << "gene " << i << " differs: " << a.genes()[i] << " vs " << b.genes()[i];
    }
  }
  return ::testing::AssertionSuccess();
}

inline int DifferingGenes(const Genome& a, const Genome& b) {
  int count = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) count += a.genes()[i] != b.genes()[i];
  return count;
}

// A fresh directory named after the running test and process, under gtest's temporary directory; removed
// (with everything in it) when the object goes out of scope.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("chainlab_") + info->test_suite_name() + "_" + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    // The process id too: two test runs on one machine (two checkouts) must not share a folder.
    path_ = std::filesystem::path(::testing::TempDir()) / (name + "_" + std::to_string(getpid()));
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string File(std::string_view name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace chainlab::testing
