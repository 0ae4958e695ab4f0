// The determinism hash (`chainlab status --lineage-hash`): FNV-1a over the rows of the tables that
// record a run's decisions, in key order, every column but those that measure time or name an
// evaluation's place in the queue. Two campaigns that made the same decisions hash equal, whatever
// their workers, CPU times or interruptions. The tables and columns are data, below.
#pragma once

#include <string_view>
#include <vector>

namespace chainlab {

struct HashedTable {
  enum class Kind { kInt, kReal, kText, kBlob };
  struct Column {
    std::string_view name;
    Kind kind;
  };
  std::string_view table;
  std::string_view order_by;
  int min_schema;                          // hashed only in databases of this schema or newer
  std::vector<Column> columns;             // in the order their values are hashed
  std::vector<std::string_view> excluded;  // every other column of the table, and why it is left out
};

// The hashed tables, in hashing order. Each row contributes its columns' values: integers and reals
// as their 8 bytes, text and blobs as their bytes followed by their length. Every column of a table
// is either hashed or excluded (tests/store/lineage_hash_test.cc checks it against the schema).
const std::vector<HashedTable>& LineageHashTables();

}  // namespace chainlab
