# store/: the campaign database (docs/schema.md): the SQLite wrapper, the schema and its migrations,
# the writes the master makes, and every read query of chainlab's C++ (status, replay targets, the
# lineage hash, the dashboard's rows, Fig. 4): no SQL statement of the C++ lives outside this folder
# (the Python report reads through analysis/campaign_db.py and the same fig4.sql).
# Fig. 4's views (store/fig4.sql): compiled into the store, and installed for `chainlab report`
# (analysis/campaign_db.py reads PREFIX/share/chainlab/store/fig4.sql, beside its analysis/).
file(READ fig4.sql FIG4_SQL)
configure_file(fig4_sql.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/store/fig4_sql.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS fig4.sql)
install(FILES fig4.sql DESTINATION share/chainlab/store)

add_library(chainlab_store STATIC
  backup.cc
  campaign.cc
  campaign_lock.cc
  campaign_reader.cc
  progress_rate.cc
  export.cc
  fig4.cc
  integrity.cc
  lineage_hash.cc
  replay.cc
  schema.cc
  sqlite_util.cc
  store.cc
  store_growth.cc
  store_lifts.cc
  store_queries.cc
  store_workers.cc
)
target_include_directories(chainlab_store PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(chainlab_store PUBLIC chainlab_campaign SQLite::SQLite3)

chainlab_forbid_simulator(chainlab_store)
chainlab_forbid_network(chainlab_store)
