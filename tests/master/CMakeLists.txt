# tests/master: one test file per module of master/ (the process that runs a campaign). They link
# the master's library alone: no simulator (a test that needed one would not link).
# Real CURVE sockets on 127.0.0.1 in one process, then crafted ZAP requests over inproc: ~8 s (each
# refusal test waits 1.5 s).
chainlab_test(zap_handler_test SOURCES zap_handler_test.cc LIBS chainlab_master LABELS integration)
chainlab_test(admission_test SOURCES admission_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(run_pipeline_test SOURCES run_pipeline_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(run_queue_test SOURCES run_queue_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(verification_test SOURCES verification_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(progress_test SOURCES progress_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(cpu_bound_test SOURCES cpu_bound_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(worker_pool_test SOURCES worker_pool_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(worker_counts_test SOURCES worker_counts_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(lease_book_test SOURCES lease_book_test.cc LIBS chainlab_master LABELS unit)
chainlab_test(identities_test SOURCES identities_test.cc LIBS chainlab_master LABELS unit)
# The metrics text format, /healthz verdict and rate (master/metrics_text.h).
chainlab_test(metrics_text_test SOURCES metrics_text_test.cc LIBS chainlab_master LABELS unit)
