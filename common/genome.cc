#include "common/genome.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace chainlab {

std::string_view GeneGroupName(GeneGroup group) {
  switch (group) {
    case GeneGroup::kTau: return "tau";
    case GeneGroup::kWeight: return "w";
    case GeneGroup::kBias: return "theta";
    case GeneGroup::kSensorWeight: return "n";
  }
  return "?";
}

const GeneRange& GeneRanges::of(GeneGroup group) const {
  switch (group) {
    case GeneGroup::kTau: return tau;
    case GeneGroup::kWeight: return weight;
    case GeneGroup::kBias: return bias;
    case GeneGroup::kSensorWeight: return sensor_weight;
  }
  return tau;
}

GeneRanges PaperRanges() { return GeneRanges{}; }

GeneRanges WideBiasRanges() {
  GeneRanges ranges;
  ranges.bias = {-4.0, 4.0};
  return ranges;
}

GeneGroup GenomeShape::GroupOf(std::size_t index) const {
  const std::size_t n = static_cast<std::size_t>(neurons);
  if (index < n) return GeneGroup::kTau;
  if (index < n + n * n) return GeneGroup::kWeight;
  if (index < n + n * n + n) return GeneGroup::kBias;
  return GeneGroup::kSensorWeight;
}

Genome RandomGenome(GenomeShape shape, const GeneRanges& ranges, Rng& rng) {
  Genome genome(shape);
  for (std::size_t i = 0; i < genome.size(); ++i) {
    const GeneRange& r = ranges.of(shape.GroupOf(i));
    genome.genes()[i] = rng.Uniform(r.lo, r.hi);
  }
  return genome;
}

Status ValidateGenome(const Genome& genome, GenomeShape expected, const GeneRanges& ranges) {
  if (genome.size() != expected.size()) {
    return Status::InvalidArgument("genome has " + std::to_string(genome.size()) + " genes, expected " +
                                   std::to_string(expected.size()) + " (" + std::to_string(expected.neurons) +
                                   " neurons, " + std::to_string(expected.sensors) + " sensors)");
  }
  for (std::size_t i = 0; i < genome.size(); ++i) {
    const double v = genome.genes()[i];
    const GeneGroup group = expected.GroupOf(i);
    const GeneRange& r = ranges.of(group);
    if (!std::isfinite(v) || v < r.lo || v > r.hi) {
      char buffer[200];
      std::snprintf(buffer, sizeof buffer, "gene %zu (%s) is %s, outside its range [%g, %g]", i,
                    std::string(GeneGroupName(group)).c_str(),
                    std::isfinite(v) ? std::to_string(v).c_str() : (std::isnan(v) ? "NaN" : "infinite"), r.lo, r.hi);
      return Status::InvalidArgument(buffer);
    }
  }
  return Status::Ok();
}

std::string FormatGenome(const Genome& genome, std::string_view comment) {
  std::string out = "# chainlab genome: " + std::to_string(genome.size()) + " genes, " +
                    std::to_string(genome.shape().neurons) + " neurons; order tau, w, theta, n\n";
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    out += "# " + std::string(comment.substr(start, end - start)) + "\n";
    start = end + 1;
  }
  char buffer[40];
  for (std::size_t i = 0; i < genome.size(); ++i) {
    std::snprintf(buffer, sizeof buffer, "%.17g\n", genome.genes()[i]);
    out += buffer;
  }
  return out;
}

Result<Genome> ParseGenome(std::string_view text, GenomeShape shape) {
  std::vector<double> genes;
  genes.reserve(shape.size());
  std::istringstream lines{std::string(text)};
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream tokens(line);
    std::string token;
    while (tokens >> token) {
      // strtod accepts "nan" and "inf": they parse here and are refused by ValidateGenome.
      char* end = nullptr;
      errno = 0;
      const double value = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') {
        return Status::InvalidArgument("line " + std::to_string(line_number) + ": '" + token + "' is not a number");
      }
      genes.push_back(value);
    }
  }
  if (genes.size() != shape.size()) {
    return Status::InvalidArgument("genome has " + std::to_string(genes.size()) + " genes, expected " +
                                   std::to_string(shape.size()) + " (" + std::to_string(shape.neurons) + " neurons)");
  }
  return Genome(shape, std::move(genes));
}

Result<Genome> ReadGenomeFile(const std::string& path, GenomeShape shape) {
  struct stat info;
  if (stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
    return Status::IoError("cannot read genome file '" + path + "': Is a directory");
  }
  std::ifstream in(path);
  if (!in) {
    return Status::IoError("cannot read genome file '" + path + "': " + std::strerror(errno));
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return Status::IoError("error reading genome file '" + path + "'");
  Result<Genome> genome = ParseGenome(buffer.str(), shape);
  if (!genome.ok()) return Status::InvalidArgument("genome file '" + path + "': " + genome.status().message());
  return genome;
}

}  // namespace chainlab
