#include "common/morphology.h"

namespace chainlab {

std::string_view MorphologyName(Morphology m) { return m == Morphology::kQuadruped ? "quadruped" : "hexapod"; }

std::string_view NeuronLayoutName(NeuronLayout layout) {
  return layout == NeuronLayout::kStandard ? "standard" : "compact";
}

Result<Morphology> ParseMorphology(std::string_view name) {
  if (name == "quadruped") return Morphology::kQuadruped;
  if (name == "hexapod") return Morphology::kHexapod;
  return Status::InvalidArgument("unknown morphology '" + std::string(name) + "' (expected quadruped or hexapod)");
}

Result<NeuronLayout> ParseNeuronLayout(std::string_view name) {
  if (name == "standard") return NeuronLayout::kStandard;
  if (name == "compact") return NeuronLayout::kCompact;
  return Status::InvalidArgument("unknown neuron layout '" + std::string(name) + "' (expected standard or compact)");
}

}  // namespace chainlab
