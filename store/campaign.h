// Opening a campaign database for the master: create the campaign from a config, or resume the one
// the database holds, with the checks that keep a database from being mixed up with another
// campaign or another robot model.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "campaign/campaign_config.h"
#include "campaign/hill_climber.h"
#include "common/status.h"
#include "store/store.h"

namespace chainlab {

struct OpenCampaign {
  CampaignConfig config;
  std::unique_ptr<Store> store;
  std::vector<RunState> runs;
  bool resumed = false;
  CampaignFingerprints fingerprints;  // as recorded at creation (numerics "" before schema 4), with
                                      // every variant's
};

// Opens `db_path`. With no campaign in it, creates one from `config_arg` (a preset name or a
// file; required then). With a campaign in it, resumes it: `config_arg`, if given, must describe
// the same campaign (else an error says the database holds another campaign), and CheckResumable
// must pass (else the database was made with another robot model).
// A new campaign records both fingerprints; a resumed one keeps the numerics fingerprint it was
// created with (OpenCampaign::fingerprints), whatever this machine computes.
// Each variant's model fingerprint is `fingerprint_of` its open choices: recorded for a new
// campaign, checked against the recorded one for a resumed one (an error names the variant). Without
// `fingerprint_of`, only a campaign without variants can be opened (its variant's is `model`).
Result<OpenCampaign> OpenOrCreateCampaign(const std::string& db_path, const std::optional<std::string>& config_arg,
                                          const CampaignFingerprints& fingerprints,
                                          const ModelFingerprinter& fingerprint_of = {});

// Whether a chainlab that simulates robot model `model` (and each variant's open choices as
// `fingerprint_of` fingerprints them) may resume the campaign whose campaign row is `record` and
// whose variants' recorded model fingerprints are `recorded_variants` (in variant order): Ok, or
// FailedPrecondition naming the database, the model (or the variant) it was made with and this
// chainlab's, ending "resuming would mix two models" (or the stored config's parse error). The one
// decision OpenOrCreateCampaign takes before it resumes, and the one `chainlab status` reports.
// Without `fingerprint_of`, variants are not checked.
Status CheckResumable(const CampaignRecord& record, const std::vector<std::string>& recorded_variants,
                      std::string_view model, const ModelFingerprinter& fingerprint_of, const std::string& db_path);

// Ok if `campaign` (opened from `db_path`) was made with robot model `fingerprint`; else an error
// naming the database and both models, ending in `consequence` (what this model would do to it).
// OpenOrCreateCampaign checks it itself; the commands that only read a campaign call this.
Status RequireModel(const OpenCampaign& campaign, std::string_view fingerprint, const std::string& db_path,
                    std::string_view consequence);

// Opens an existing campaign database read-only (for status, replay and reports): nothing is
// written, not even a migration of an older schema.
Result<OpenCampaign> OpenExistingCampaign(const std::string& db_path);

}  // namespace chainlab
