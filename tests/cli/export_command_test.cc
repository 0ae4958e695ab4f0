// `chainlab export` of a finished small campaign, checked against SQL: one CSV per table and view
// with the tables' row counts, values that read back bit for bit (reals, quoted text with newlines,
// BLOBs in hex), and with --genomes each run's parent rebuilt from its lineage equal to runs.parent_genome.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "common/genome.h"
#include "tests/integration/process_harness.h"

namespace chainlab::itest {
namespace {

using Table = std::vector<std::vector<std::string>>;  // records of fields, the header first

// An RFC 4180 reader, for the test only.
Table ParseCsv(const std::string& text) {
  Table out;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      record.push_back(field), field.clear();
    } else if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      record.push_back(field), field.clear();
      out.push_back(record), record.clear();
      ++i;
    } else {
      field += c;
    }
  }
  EXPECT_TRUE(field.empty() && record.empty()) << "the last record does not end in CRLF";
  (void)any;
  return out;
}

int Column(const Table& t, const std::string& name) {
  for (std::size_t i = 0; i < t[0].size(); ++i) {
    if (t[0][i] == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

std::string Hex(const std::vector<double>& genes) {
  std::string out;
  const auto* bytes = reinterpret_cast<const unsigned char*>(genes.data());
  char two[3];
  for (std::size_t i = 0; i < genes.size() * sizeof(double); ++i) {
    std::snprintf(two, sizeof two, "%02x", bytes[i]);
    out += two;
  }
  return out;
}

// The first column of the first row of `sql` as SQLite's double, bit for bit (its printf is not).
double QueryReal(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  double value = -1;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &q, nullptr) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW) {
      value = sqlite3_column_double(q, 0);
    }
    sqlite3_finalize(q);
  }
  sqlite3_close(db);
  return value;
}

TEST(ExportCommand, EveryTableAndViewAsCsvAndTheGenomesRebuiltFromTheLineage) {
  ProcessGuard guard;  // first: destroyed last
  ASSERT_TRUE(guard.subreaper());
  TempDir dir;
  WriteFile(dir.File("small.toml"), SmallConfig());
  const std::string db = dir.File("campaign.db"), out = dir.File("export");
  RunResult run = RunChainlab({"run", "--db", db, "--config", dir.File("small.toml"), "-j", "2", "-q"}, 180s);
  ASSERT_EQ(run.code(), 0) << run.Describe();
  RunResult exported = RunChainlab({"export", "--db", db, "--out", out, "--genomes"}, 60s);
  ASSERT_EQ(exported.code(), 0) << exported.Describe();

  // One file per table and view, each table's rows all there.
  const long long tables = QueryInt(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table'").value();
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(out)) files += entry.path().extension() == ".csv";
  const long long views = QueryInt(db, "SELECT count(*) FROM sqlite_master WHERE type = 'view'").value();
  EXPECT_GE(files, tables + views + 6) << exported.out;  // + Fig. 4's six TEMP views
  for (const char* name : {"campaign", "runs", "lineage", "scaffold_events", "successes", "workers",
                           "master_progress", "variants", "run_state", "run_performance_by_share", "fig4_cells"}) {
    const std::string path = out + "/" + name + ".csv";
    ASSERT_TRUE(FileExists(path)) << path << "\n" << exported.out;
    const Table t = ParseCsv(ReadFile(path));
    ASSERT_FALSE(t.empty()) << path;
    if (std::strncmp(name, "fig4", 4) == 0) {  // a TEMP view: the file's own rows; 4 cells x its points
      EXPECT_GT(t.size(), 4u) << name;
      continue;
    }
    EXPECT_EQ(static_cast<long long>(t.size()) - 1, QueryInt(db, std::string("SELECT count(*) FROM ") + name).value())
        << name;
  }
  // Values: the stored config (text with newlines and quotes) and every run's target distance and
  // parent genome, exactly.
  const Table campaign = ParseCsv(ReadFile(out + "/campaign.csv"));
  ASSERT_EQ(campaign.size(), 2u);
  EXPECT_EQ(campaign[1][Column(campaign, "config_toml")], QueryText(db, "SELECT config_toml FROM campaign").value());
  const Table runs = ParseCsv(ReadFile(out + "/runs.csv"));
  ASSERT_EQ(runs.size(), 9u);
  const Table state = ParseCsv(ReadFile(out + "/run_state.csv"));
  ASSERT_EQ(state.size(), 9u);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const std::string id = runs[r][Column(runs, "run_id")];
    EXPECT_EQ(std::strtod(runs[r][Column(runs, "target_distance")].c_str(), nullptr),
              QueryReal(db, "SELECT target_distance FROM runs WHERE run_id = " + id));
    EXPECT_EQ(runs[r][Column(runs, "parent_genome")],
              QueryText(db, "SELECT lower(hex(parent_genome)) FROM runs WHERE run_id = " + id).value());
    EXPECT_EQ(state[r][Column(state, "target_cm")],
              std::to_string(QueryInt(db, "SELECT target_cm FROM run_state WHERE run_id = " + id).value()));
  }

  // The genomes: one file per run, rebuilt from the lineage, equal to the stored parent.
  const Table index = ParseCsv(ReadFile(out + "/genomes/index.csv"));
  ASSERT_EQ(index.size(), 9u) << exported.out;
  for (std::size_t r = 1; r < index.size(); ++r) {
    EXPECT_EQ(index[r][Column(index, "matches_runs_parent")], "1");
    const std::string id = index[r][Column(index, "run_id")];
    const bool hexapod = QueryText(db, "SELECT morphology FROM runs WHERE run_id = " + id).value() == "hexapod";
    auto genome = ParseGenome(ReadFile(out + "/genomes/" + index[r][Column(index, "file")]),
                              GenomeShape::For(hexapod ? Morphology::kHexapod : Morphology::kQuadruped,
                                               NeuronLayout::kStandard));
    ASSERT_TRUE(genome.ok()) << genome.status().message();
    EXPECT_EQ(Hex(genome.value().genes()),
              QueryText(db, "SELECT lower(hex(parent_genome)) FROM runs WHERE run_id = " + id).value());
  }
  // A missing database: exit 2, nothing made.
  EXPECT_EQ(RunChainlab({"export", "--db", dir.File("missing.db"), "--out", dir.File("x")}, 30s).code(), 2);
  EXPECT_FALSE(FileExists(dir.File("x")));
}

}  // namespace
}  // namespace chainlab::itest
