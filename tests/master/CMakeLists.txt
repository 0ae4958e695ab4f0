# tests/master: one test file per module of master/. They link the master's library alone: no
# simulator (a test that needed one would not link).
chainlab_test(campaign_config_test SOURCES campaign_config_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(hill_climber_test SOURCES hill_climber_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(hill_climber_budget_test SOURCES hill_climber_budget_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(store_test SOURCES store_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(campaign_open_test SOURCES campaign_open_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(summary_test SOURCES summary_test.cc LIBS chainlab_master LABELS unit)
# Real CURVE sockets on 127.0.0.1 in one process, then crafted ZAP requests over inproc: ~8 s (each
# refusal test waits 1.5 s).
chainlab_test(zap_handler_test SOURCES zap_handler_test.cc LIBS chainlab_master LABELS integration)
chainlab_test(replay_test SOURCES replay_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(lineage_hash_test SOURCES lineage_hash_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(run_pipeline_test SOURCES run_pipeline_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(run_queue_test SOURCES run_queue_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(verification_test SOURCES verification_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(progress_test SOURCES progress_test.cc LIBS chainlab_master LABELS unit)
add_subdirectory(dashboard)
chainlab_test(schema_test SOURCES schema_test.cc LIBS chainlab_master LABELS unit)
