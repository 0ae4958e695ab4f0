// The campaign summary that `chainlab run` prints at the end and `chainlab status` prints for any
// campaign database: per regime and trial, the runs, how many are done, the best and mean target
// distance (the best also in whole centimetres, round(d * 100): the scaffold's 0.01 m grid), and the successes; and what speculative evaluation cost. Read through the run_state view
// (docs/schema.md).
#pragma once

#include <string>

#include "common/status.h"
#include "store/store.h"

namespace chainlab {

Result<std::string> FormatSummary(Store& store);


}  // namespace chainlab
