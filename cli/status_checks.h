// What `chainlab status` says beyond the campaign's own record: whether the file is damaged
// (SQLite's quick_check, store/integrity.h) and whether this chainlab can resume it (the decision
// of CheckResumable, store/campaign.h, that `run` and `master` take; and whether this machine
// computes the campaign's numerics, which `run` requires of its local workers). Computed by the
// status command (it knows this build's fingerprints), formatted here.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "common/status.h"
#include "store/integrity.h"

namespace chainlab {

struct StatusChecks {
  std::optional<IntegrityReport> integrity;  // unset: not checked (--no-check)
  std::string path;                          // the database
  // The resume verdict; unset when the campaign could not be read (e.g. damaged).
  std::optional<Status> resume;
  std::string made_by_version, made_with_model;  // the campaign's record
  std::string chainlab_version, model;           // this chainlab's
  int schema_version = 0;                        // the file's (< the current one: resuming migrates it)
  std::string numerics;                          // this machine's ("" if it could not be computed)
  std::string campaign_numerics;                 // the campaign's ("" before schema 4)
};

// The damage line ("DAMAGED: ..." with quick_check's first lines and how to restore; "" when intact
// or not checked), for the top of the status.
std::string FormatIntegrityLine(const StatusChecks& checks);

// The resume lines: "resume: this chainlab (V, model M) can resume it" (and the migration it would
// make first, and the numerics of this machine), or "... cannot resume it: made by chainlab V' with
// robot model M': REASON". "" when unset.
std::string FormatResumeLines(const StatusChecks& checks);

// For `status --json`: {"integrity": {checked, intact, quick_check [lines]}, "resume": {possible,
// reason, made_by {chainlab_version, model}, this {chainlab_version, model}, migrates_from_schema,
// numerics {this_machine, campaign, same}}} ("resume" null when unset).
nlohmann::json StatusChecksJson(const StatusChecks& checks);

}  // namespace chainlab
