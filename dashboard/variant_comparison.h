// The variants side by side (docs/dashboard.md, /api/variants): per regime x trial group and per
// variant, its runs' current target distances, their median, and how many runs have reached each
// threshold distance; and the runs paired across the variants by their place (regime, trial,
// index), whose draws are the same in every variant (docs/config.md, "Common random numbers"), so
// that a pair's difference is the variants'.
#pragma once

#include <array>
#include <vector>

#include <nlohmann/json.hpp>

#include "store/campaign_reader.h"

namespace chainlab {

// The distances the comparison counts runs at or past, in whole centimetres (run_state.target_cm:
// 2.50 m may be stored as 2.4999999999999907). The JSON gives them in m.
inline constexpr std::array<int, 2> kComparisonThresholdsCm = {250, 300};

// The median of `values` (the mean of the two middle ones for an even count); NaN for none.
double Median(std::vector<double> values);

// /api/variants: {variants: [{variant, name, settings}], thresholds_m: [...], groups: [{regime,
// morphology, trial, initial_distance, variants: [{variant, runs, done, run_ids, distances, median,
// past}], pairs: [{run_index, run_ids, distances}]}]}. A group's variants are in variant order; a
// variant's run_ids and distances are its runs in index order; `past[k]` counts its runs with
// target_cm >= kComparisonThresholdsCm[k]; median is null for a variant without runs. A pair's
// run_ids and distances have one entry per variant (null where that variant lacks the index).
// Groups follow the config's regimes, and in each its trials by initial distance (TrialOrder), whatever
// the config's order.
nlohmann::json VariantComparisonJson(const VariantRuns& data);

}  // namespace chainlab
