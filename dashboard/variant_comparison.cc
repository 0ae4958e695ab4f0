#include "dashboard/variant_comparison.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

namespace chainlab {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

json VariantComparisonJson(const VariantRuns& data) {
  const CampaignConfig& config = data.layout->config;
  const std::size_t variant_count = data.variants.size();
  // The runs by place: (regime, trial) -> variant -> index -> run.
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::map<std::int64_t, const RunRecord*>>> places;
  for (const RunRecord& r : data.runs) {
    auto& by_variant = places[{r.regime, r.trial}];
    by_variant.resize(variant_count);
    if (r.variant >= 0 && static_cast<std::size_t>(r.variant) < variant_count) by_variant[r.variant][r.run_index] = &r;
  }

  json variants = json::array();
  for (const VariantRecord& v : data.variants) {
    variants.push_back({{"variant", v.variant}, {"name", v.name}, {"settings", v.settings}});
  }
  json thresholds = json::array();
  for (int cm : kComparisonThresholdsCm) thresholds.push_back(cm / 100.0);

  json groups = json::array();
  for (std::size_t g = 0; g < config.regimes.size(); ++g) {
    for (const int t : TrialOrder(config)) {  // by initial distance, whatever the config's order
      auto found = places.find({static_cast<std::int64_t>(g), t});
      std::vector<std::map<std::int64_t, const RunRecord*>> by_variant(variant_count);
      if (found != places.end()) by_variant = found->second;
      json group_variants = json::array();
      std::int64_t indices = 0;  // one more than the largest run index of any variant
      for (std::size_t v = 0; v < variant_count; ++v) {
        json run_ids = json::array(), distances = json::array(), past = json::array();
        std::vector<double> values;
        int done = 0;
        for (const auto& [index, run] : by_variant[v]) {
          run_ids.push_back(run->run_id);
          distances.push_back(run->target_distance);
          values.push_back(run->target_distance);
          done += run->status == "done";
          indices = std::max(indices, index + 1);
        }
        for (int cm : kComparisonThresholdsCm) {
          past.push_back(std::count_if(by_variant[v].begin(), by_variant[v].end(),
                                       [cm](const auto& entry) { return entry.second->target_cm >= cm; }));
        }
        group_variants.push_back({{"variant", data.variants[v].variant},
                                  {"runs", values.size()},
                                  {"done", done},
                                  {"run_ids", std::move(run_ids)},
                                  {"distances", std::move(distances)},
                                  {"median", Number(Median(values))},
                                  {"past", std::move(past)}});
      }
      json pairs = json::array();
      for (std::int64_t index = 0; index < indices; ++index) {
        json run_ids = json::array(), distances = json::array();
        for (std::size_t v = 0; v < variant_count; ++v) {
          auto run = by_variant[v].find(index);
          const bool has = run != by_variant[v].end();
          run_ids.push_back(has ? json(run->second->run_id) : json(nullptr));
          distances.push_back(has ? json(run->second->target_distance) : json(nullptr));
        }
        pairs.push_back({{"run_index", index}, {"run_ids", std::move(run_ids)}, {"distances", std::move(distances)}});
      }
      groups.push_back({{"regime", g},
                        {"morphology", std::string(MorphologyName(config.regimes[g]))},
                        {"trial", t},
                        {"initial_distance", config.initial_distances[static_cast<std::size_t>(t)]},
                        {"variants", std::move(group_variants)},
                        {"pairs", std::move(pairs)}});
    }
  }
  return {{"variants", std::move(variants)}, {"thresholds_m", std::move(thresholds)}, {"groups", std::move(groups)}};
}

}  // namespace chainlab
