// The genome: every evolvable parameter of one CTRNN, in one flat vector laid out as
//   tau[N], w[N*N], theta[N], n[S*N]
// with N motor neurons and S = 6 sensors; w(j, i) is the weight from neuron j to neuron i, stored
// at w[j*N + i]; n(k, i) from sensor k to neuron i at n[k*N + i]. Its size P = N + N*N + N + S*N is
// derived from the morphology and neuron layout: 209 / 345 (standard), 180 / 308 (compact).
// The text file format is documented in docs/genome-format.md.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/morphology.h"
#include "common/rng.h"
#include "common/status.h"

namespace chainlab {

enum class GeneGroup { kTau = 0, kWeight = 1, kBias = 2, kSensorWeight = 3 };
inline constexpr int kGeneGroupCount = 4;
std::string_view GeneGroupName(GeneGroup group);  // "tau", "w", "theta", "n"

struct GeneRange {
  double lo;
  double hi;
};

// The range each group is drawn from. Defaults are the paper's; theta is configurable to the
// original code's [-4, 4] (WideBiasRanges).
struct GeneRanges {
  GeneRange tau{0.1, 0.5};
  GeneRange weight{-16.0, 16.0};
  GeneRange bias{-1.0, 1.0};
  GeneRange sensor_weight{-16.0, 16.0};

  const GeneRange& of(GeneGroup group) const;
};
GeneRanges PaperRanges();
GeneRanges WideBiasRanges();  // theta in [-4, 4]

// The shape of a genome: neuron and sensor counts. Cheap to copy.
struct GenomeShape {
  int neurons = 0;
  int sensors = kSensorCount;

  static GenomeShape For(Morphology m, NeuronLayout layout) {
    return GenomeShape{NeuronCount(m, layout), kSensorCount};
  }
  std::size_t size() const {
    return static_cast<std::size_t>(neurons + neurons * neurons + neurons + sensors * neurons);
  }
  // The group a flat index belongs to. REQUIRES: index < size().
  GeneGroup GroupOf(std::size_t index) const;
  bool operator==(const GenomeShape&) const = default;
};

class Genome {
 public:
  // A genome of `shape` with every gene 0 (not valid for the paper's ranges: tau must be >= 0.1).
  explicit Genome(GenomeShape shape) : shape_(shape), genes_(shape.size(), 0.0) {}
  Genome(GenomeShape shape, std::vector<double> genes) : shape_(shape), genes_(std::move(genes)) {}

  const GenomeShape& shape() const { return shape_; }
  std::size_t size() const { return genes_.size(); }
  const std::vector<double>& genes() const { return genes_; }
  std::vector<double>& genes() { return genes_; }

  double tau(int i) const { return genes_[i]; }
  double w(int from, int to) const { return genes_[TauEnd() + from * shape_.neurons + to]; }
  double theta(int i) const { return genes_[WeightEnd() + i]; }
  double n(int sensor, int to) const { return genes_[BiasEnd() + sensor * shape_.neurons + to]; }

  double& tau(int i) { return genes_[i]; }
  double& w(int from, int to) { return genes_[TauEnd() + from * shape_.neurons + to]; }
  double& theta(int i) { return genes_[WeightEnd() + i]; }
  double& n(int sensor, int to) { return genes_[BiasEnd() + sensor * shape_.neurons + to]; }

  bool operator==(const Genome& other) const = default;

 private:
  std::size_t TauEnd() const { return shape_.neurons; }
  std::size_t WeightEnd() const { return TauEnd() + shape_.neurons * shape_.neurons; }
  std::size_t BiasEnd() const { return WeightEnd() + shape_.neurons; }

  GenomeShape shape_;
  std::vector<double> genes_;
};

// A genome whose every gene is drawn uniformly from its group's range, in flat-index order.
Genome RandomGenome(GenomeShape shape, const GeneRanges& ranges, Rng& rng);

// OK if the genome has the shape's size and every gene is finite and inside its group's range;
// otherwise an error naming the first bad gene (index, group, value, range) or the size mismatch.
Status ValidateGenome(const Genome& genome, GenomeShape expected, const GeneRanges& ranges);

// The text format (docs/genome-format.md): '#' starts a comment to the end of the line; every other
// token is one gene, in flat-index order, printed with 17 significant digits so that a genome
// survives a write and a read bit for bit. Every line of `comment` becomes a '#' line.
std::string FormatGenome(const Genome& genome, std::string_view comment);
// Parses the text format into a genome of `shape`. Errors name the line and token of a token that is
// not a number, and a count that differs from shape.size(). Ranges are not checked here.
Result<Genome> ParseGenome(std::string_view text, GenomeShape shape);
// Reads and parses a genome file; an unreadable file (missing, a directory, no permission) is an
// I/O error naming the path and the reason.
Result<Genome> ReadGenomeFile(const std::string& path, GenomeShape shape);

}  // namespace chainlab
