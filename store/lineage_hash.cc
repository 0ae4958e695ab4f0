#include "store/lineage_hash.h"

#include <optional>

#include "common/fnv_hash.h"
#include "store/store.h"

namespace chainlab {
namespace {

using Kind = HashedTable::Kind;

// Left out of the hash: CPU seconds (they differ between machines and runs) and the evaluation
// ordinals of lineage entries and successes (a replay's ODE seed; the decisions do not depend on
// them, and schema-1 rows have none).
const std::vector<HashedTable> kTables = {
    {"lineage",
     "run_id, ordinal",
     1,
     {{"run_id", Kind::kInt},
      {"ordinal", Kind::kInt},
      {"generation", Kind::kInt},
      {"evaluation_steps", Kind::kInt},
      {"replaced_tau", Kind::kInt},
      {"replaced_w", Kind::kInt},
      {"replaced_theta", Kind::kInt},
      {"replaced_n", Kind::kInt},
      {"steps_spent", Kind::kInt},
      {"fitness", Kind::kReal},
      {"target_distance", Kind::kReal},
      {"genome", Kind::kBlob}},
     {"cpu_seconds_spent", "evaluation_ordinal"}},
    {"scaffold_events",
     "run_id, seq",
     1,
     {{"run_id", Kind::kInt},
      {"seq", Kind::kInt},
      {"generation", Kind::kInt},
      {"steps_before", Kind::kInt},
      {"steps_after", Kind::kInt},
      {"steps_spent", Kind::kInt},
      {"kind", Kind::kText},
      {"distance_before", Kind::kReal},
      {"distance_after", Kind::kReal},
      {"parent_fitness", Kind::kReal}},
     {"cpu_seconds_spent"}},
    {"successes",
     "run_id, seq",
     1,
     {{"run_id", Kind::kInt},
      {"seq", Kind::kInt},
      {"generation", Kind::kInt},
      {"evaluation_steps", Kind::kInt},
      {"first_success_step", Kind::kInt},
      {"steps_spent", Kind::kInt},
      {"target_distance", Kind::kReal},
      {"fitness", Kind::kReal},
      {"genome", Kind::kBlob}},
     {"cpu_seconds_spent", "evaluation_ordinal"}},
    {"reevaluations",
     "run_id, ordinal",
     2,
     {{"run_id", Kind::kInt},
      {"ordinal", Kind::kInt},
      {"generation", Kind::kInt},
      {"evaluation_steps", Kind::kInt},
      {"success", Kind::kInt},
      {"steps_spent", Kind::kInt},
      {"target_distance", Kind::kReal},
      {"fitness", Kind::kReal}},
     {"cpu_seconds_spent"}},
};

class Hasher {
 public:
  void Add(std::int64_t v) { hash_.Add(&v, sizeof v); }
  void Add(double v) { hash_.Add(&v, sizeof v); }
  void Add(const std::string& s) {
    hash_.Add(s);
    Add(static_cast<std::int64_t>(s.size()));
  }
  void Add(const std::vector<std::uint8_t>& b) {
    hash_.Add(b.data(), b.size());
    Add(static_cast<std::int64_t>(b.size()));
  }
  std::string Hex() const { return hash_.Hex(); }

 private:
  Fnv1a64 hash_;
};

}  // namespace

const std::vector<HashedTable>& LineageHashTables() { return kTables; }

Result<std::string> Store::LineageHash() { return HashLineage(std::nullopt); }

Result<std::string> Store::RunLineageHash(int run_id) { return HashLineage(run_id); }

Result<std::string> Store::HashLineage(std::optional<int> run_id) {
  Hasher h;
  for (const HashedTable& table : kTables) {
    if (schema_version_ < table.min_schema) continue;  // e.g. a schema-1 file opened read-only
    std::string columns;
    int first = 0;  // one run's rows: without their run id
    for (const HashedTable::Column& c : table.columns) columns += (columns.empty() ? "" : ", ") + std::string(c.name);
    if (run_id) first = 1;  // (run_id is every table's first hashed column)
    Statement rows = db_.Prepare("SELECT " + columns + " FROM " + std::string(table.table) +
                                 (run_id ? " WHERE run_id = :run_id" : "") + " ORDER BY " +
                                 std::string(table.order_by));
    if (!rows.ok()) return rows.error();
    if (run_id) rows.Bind(":run_id", *run_id);
    while (rows.Step()) {
      for (int i = first; i < static_cast<int>(table.columns.size()); ++i) {
        switch (table.columns[i].kind) {
          case Kind::kInt: h.Add(rows.Int(i)); break;
          case Kind::kReal: h.Add(rows.Real(i)); break;
          case Kind::kText: h.Add(rows.Text(i)); break;
          case Kind::kBlob: h.Add(rows.Blob(i)); break;
        }
      }
    }
    if (!rows.error().ok()) return rows.error();
  }
  return h.Hex();
}

}  // namespace chainlab
