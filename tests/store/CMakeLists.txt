# tests/store: one test file per module of store/ (the campaign database), on real SQLite files in a
# scratch folder. They link the store's library alone (protocol and chainlab versions come from common/version.h).
chainlab_test(store_test SOURCES store_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(schema_test SOURCES schema_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(campaign_open_test SOURCES campaign_open_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(replay_test SOURCES replay_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(lineage_hash_test SOURCES lineage_hash_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(fig4_test SOURCES fig4_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(campaign_reader_test SOURCES campaign_reader_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(backup_test SOURCES backup_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(sqlite_util_test SOURCES sqlite_util_test.cc LIBS chainlab_store LABELS unit)
chainlab_test(integrity_test SOURCES integrity_test.cc LIBS chainlab_store LABELS unit)
