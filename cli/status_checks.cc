#include "cli/status_checks.h"

#include "store/backup.h"
#include "store/schema.h"

namespace chainlab {

using nlohmann::json;

std::string FormatIntegrityLine(const StatusChecks& checks) {
  if (!checks.integrity || checks.integrity->intact) return "";
  return "DAMAGED: " + DamagedDatabase(checks.path, *checks.integrity).message() + "\n";
}

std::string FormatResumeLines(const StatusChecks& c) {
  if (!c.resume) return "";
  const std::string self = "this chainlab (" + c.chainlab_version + ", model " + c.model + ")";
  if (!c.resume->ok()) {
    return "resume: " + self + " cannot resume it: made by chainlab " + c.made_by_version + " with robot model " +
           c.made_with_model + " (" + c.resume->message() + "); resume it with the chainlab build that made it\n";
  }
  std::string out = "resume: " + self + " can resume it";
  if (c.schema_version > 0 && c.schema_version < kSchemaVersion) {
    out += " (it migrates it from schema " + std::to_string(c.schema_version) + " to " +
           std::to_string(kSchemaVersion) + " first, after a backup beside it: " +
           MigrationBackupPath(c.path, c.schema_version) + ")";
  }
  out += "\n";
  if (!c.numerics.empty() && !c.campaign_numerics.empty() && c.numerics != c.campaign_numerics) {
    out += "  this machine computes numerics " + c.numerics + ", the campaign's is " + c.campaign_numerics +
           ": `chainlab run` here is refused (its workers would be); `chainlab master` here with workers that compute " +
           c.campaign_numerics + " (chainlab worker --check)\n";
  }
  return out;
}

json StatusChecksJson(const StatusChecks& c) {
  json out;
  if (c.integrity) {
    out["integrity"] = {{"checked", true}, {"intact", c.integrity->intact}, {"quick_check", c.integrity->lines}};
  } else {
    out["integrity"] = {{"checked", false}, {"intact", nullptr}, {"quick_check", json::array()}};
  }
  if (!c.resume) {
    out["resume"] = nullptr;
    return out;
  }
  auto text_or_null = [](const std::string& s) { return s.empty() ? json(nullptr) : json(s); };
  out["resume"] = {
      {"possible", c.resume->ok()},
      {"reason", c.resume->ok() ? json(nullptr) : json(c.resume->message())},
      {"made_by", {{"chainlab_version", c.made_by_version}, {"model", c.made_with_model}}},
      {"this", {{"chainlab_version", c.chainlab_version}, {"model", c.model}}},
      {"migrates_from_schema",
       c.schema_version > 0 && c.schema_version < kSchemaVersion ? json(c.schema_version) : json(nullptr)},
      {"numerics",
       {{"this_machine", text_or_null(c.numerics)},
        {"campaign", text_or_null(c.campaign_numerics)},
        {"same", c.numerics.empty() || c.campaign_numerics.empty() ? json(nullptr)
                                                                   : json(c.numerics == c.campaign_numerics)}}}};
  return out;
}

}  // namespace chainlab
