#include "store/campaign.h"

#include <sys/stat.h>

#include "common/version.h"

namespace chainlab {
namespace {

Result<OpenCampaign> Resume(std::unique_ptr<Store> store, const std::string& db_path) {
  auto record = store->ReadCampaign();
  if (!record.ok()) return record.status();
  auto config = ParseCampaignConfig(record.value().config_toml, db_path + " (stored config)");
  if (!config.ok()) return config.status();
  auto runs = store->LoadRuns(config.value());
  if (!runs.ok()) return runs.status();
  OpenCampaign open;
  open.config = std::move(config).value();
  open.store = std::move(store);
  open.runs = std::move(runs).value();
  open.resumed = true;
  auto variants = open.store->RecordedVariantFingerprints();
  if (!variants.ok()) return variants.status();
  open.fingerprints = {record.value().model_fingerprint, record.value().numerics_fingerprint, variants.value()};
  if (static_cast<int>(open.fingerprints.variants.size()) != open.config.variant_count()) {
    return Status::InvalidArgument("database '" + db_path + "' records " +
                                   std::to_string(open.fingerprints.variants.size()) +
                                   " variant(s), its config has " + std::to_string(open.config.variant_count()));
  }
  return open;
}

}  // namespace

Status CheckResumable(const CampaignRecord& record, const std::vector<std::string>& recorded_variants,
                      std::string_view model, const ModelFingerprinter& fingerprint_of, const std::string& db_path) {
  if (record.model_fingerprint != model) {
    return Status::FailedPrecondition("database '" + db_path + "' was made with robot model " +
                                      record.model_fingerprint + "; this chainlab simulates " + std::string(model) +
                                      ": resuming would mix two models");
  }
  if (!fingerprint_of) return Status::Ok();
  auto config = ParseCampaignConfig(record.config_toml, db_path + " (stored config)");
  if (!config.ok()) return config.status();
  const CampaignConfig& c = config.value();
  // (a count that differs from the config's is Resume's error to name)
  for (int v = 0; v < c.variant_count() && v < static_cast<int>(recorded_variants.size()); ++v) {
    const std::string now = fingerprint_of(VariantConfig(c, v).model);
    const std::string& then = recorded_variants[static_cast<std::size_t>(v)];
    if (now != then) {
      return Status::FailedPrecondition("database '" + db_path + "': variant '" + VariantName(c, v) +
                                        "' was made with robot model " + then + "; this chainlab simulates it as " +
                                        now + ": resuming would mix two models");
    }
  }
  return Status::Ok();
}

Status RequireModel(const OpenCampaign& campaign, std::string_view fingerprint, const std::string& db_path,
                    std::string_view consequence) {
  if (campaign.fingerprints.model == fingerprint) return Status::Ok();
  return Status::FailedPrecondition("database '" + db_path + "' was made with robot model " +
                                    campaign.fingerprints.model + ", this chainlab simulates model " +
                                    std::string(fingerprint) + ": " + std::string(consequence));
}

Result<OpenCampaign> OpenExistingCampaign(const std::string& db_path) {
  struct stat info;
  if (stat(db_path.c_str(), &info) != 0) return Status::NotFound("no database at '" + db_path + "'");
  auto store = Store::Open(db_path, Store::Access::kReadOnly);
  if (!store.ok()) return store.status();
  if (!store.value()->HasCampaign()) return Status::NotFound("database '" + db_path + "' holds no campaign");
  return Resume(std::move(store).value(), db_path);
}

Result<OpenCampaign> OpenOrCreateCampaign(const std::string& db_path, const std::optional<std::string>& config_arg,
                                          const CampaignFingerprints& fingerprints,
                                          const ModelFingerprinter& fingerprint_of) {
  std::optional<CampaignConfig> requested;
  if (config_arg) {
    auto config = LoadCampaignConfig(*config_arg);
    if (!config.ok()) return config.status();
    requested = std::move(config).value();
  }
  struct stat info;
  if (!requested && stat(db_path.c_str(), &info) != 0) {
    return Status::InvalidArgument("no database at '" + db_path + "' yet: give --config demo|trials|variants|paper|FILE to create one");
  }
  auto opened = Store::Open(db_path);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<Store> store = std::move(opened).value();

  if (store->HasCampaign()) {
    auto record = store->ReadCampaign();
    if (!record.ok()) return record.status();
    auto recorded = store->RecordedVariantFingerprints();
    if (!recorded.ok()) return recorded.status();
    if (Status s = CheckResumable(record.value(), recorded.value(), fingerprints.model, fingerprint_of, db_path);
        !s.ok()) {
      return s;
    }
    auto stored = ParseCampaignConfig(record.value().config_toml, db_path + " (stored config)");
    if (!stored.ok()) return stored.status();
    if (requested && !SameCampaign(*requested, stored.value())) {
      return Status::FailedPrecondition("database '" + db_path + "' holds campaign '" + record.value().name +
                                        "' with another config than " + *config_arg +
                                        ": resume it without --config, or with a --config that describes it (its stored config: "
                                        "sqlite3 " + db_path + " 'SELECT config_toml FROM campaign'), or use another --db");
    }
    return Resume(std::move(store), db_path);
  }
  if (!requested) {
    return Status::InvalidArgument("database '" + db_path + "' holds no campaign yet: give --config demo|trials|variants|paper|FILE");
  }
  std::vector<RunState> runs;
  for (int id = 0; id < requested->total_runs(); ++id) runs.push_back(InitialRunState(*requested, id));
  CampaignFingerprints created = fingerprints;
  auto variants = VariantFingerprints(*requested, fingerprints.model, fingerprint_of);
  if (!variants.ok()) return variants.status();
  created.variants = variants.value();
  if (Status s = store->CreateCampaign(*requested, created, kChainlabVersion, kProtocolVersion, runs); !s.ok()) {
    return s;
  }
  OpenCampaign open;
  open.config = std::move(*requested);
  open.store = std::move(store);
  open.runs = std::move(runs);
  open.fingerprints = created;
  return open;
}

}  // namespace chainlab
