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
  open.fingerprints = {record.value().model_fingerprint, record.value().numerics_fingerprint};
  return open;
}

}  // namespace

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
                                          const CampaignFingerprints& fingerprints) {
  std::optional<CampaignConfig> requested;
  if (config_arg) {
    auto config = LoadCampaignConfig(*config_arg);
    if (!config.ok()) return config.status();
    requested = std::move(config).value();
  }
  struct stat info;
  if (!requested && stat(db_path.c_str(), &info) != 0) {
    return Status::InvalidArgument("no database at '" + db_path + "' yet: give --config demo|paper|FILE to create one");
  }
  auto opened = Store::Open(db_path);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<Store> store = std::move(opened).value();

  if (store->HasCampaign()) {
    auto record = store->ReadCampaign();
    if (!record.ok()) return record.status();
    if (record.value().model_fingerprint != fingerprints.model) {
      return Status::FailedPrecondition("database '" + db_path + "' was made with robot model " +
                                        record.value().model_fingerprint + "; this chainlab simulates " +
                                        fingerprints.model + ": resuming would mix two models");
    }
    auto stored = ParseCampaignConfig(record.value().config_toml, db_path + " (stored config)");
    if (!stored.ok()) return stored.status();
    if (requested && !SameCampaign(*requested, stored.value())) {
      return Status::FailedPrecondition("database '" + db_path + "' holds campaign '" + record.value().name +
                                        "' with another config than " + *config_arg +
                                        ": omit --config to resume it, or use another --db");
    }
    return Resume(std::move(store), db_path);
  }
  if (!requested) {
    return Status::InvalidArgument("database '" + db_path + "' holds no campaign yet: give --config demo|paper|FILE");
  }
  std::vector<RunState> runs;
  for (int id = 0; id < requested->total_runs(); ++id) runs.push_back(InitialRunState(*requested, id));
  if (Status s = store->CreateCampaign(*requested, fingerprints, kChainlabVersion, kProtocolVersion, runs); !s.ok()) {
    return s;
  }
  OpenCampaign open;
  open.config = std::move(*requested);
  open.store = std::move(store);
  open.runs = std::move(runs);
  open.fingerprints = fingerprints;
  return open;
}

}  // namespace chainlab
