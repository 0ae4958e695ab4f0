# store/: the campaign database (docs/schema.md): the SQLite wrapper, the schema and its migrations,
# the writes the master makes, and every read query of the product (status, replay targets, the
# lineage hash, the dashboard's rows): no SQL statement of chainlab's C++ lives outside this folder.
add_library(chainlab_store STATIC
  campaign.cc
  lineage_hash.cc
  replay.cc
  schema.cc
  sqlite_util.cc
  store.cc
  store_queries.cc
  store_workers.cc
)
target_link_libraries(chainlab_store PUBLIC chainlab_campaign SQLite::SQLite3)

chainlab_forbid_simulator(chainlab_store)
chainlab_forbid_network(chainlab_store)
