# tests/master: one test file per module of master/ (wire_test covers proto/wire.h and the
# evaluation messages of worker/wire_evaluation.h as the master uses them).
chainlab_test(campaign_config_test SOURCES campaign_config_test.cc LABELS unit)
chainlab_test(hill_climber_test SOURCES hill_climber_test.cc LABELS unit)
chainlab_test(store_test SOURCES store_test.cc LABELS unit)
chainlab_test(campaign_open_test SOURCES campaign_open_test.cc LABELS unit)
chainlab_test(wire_test SOURCES wire_test.cc LABELS unit)
chainlab_test(summary_test SOURCES summary_test.cc LABELS unit)
# Real CURVE sockets on 127.0.0.1 in one process, then crafted ZAP requests over inproc: ~8 s (each
# refusal test waits 1.5 s).
chainlab_test(zap_handler_test SOURCES zap_handler_test.cc LABELS integration)
# `chainlab keygen` run as a process.
chainlab_test(keygen_command_test SOURCES keygen_command_test.cc LABELS integration)
chainlab_test(replay_test SOURCES replay_test.cc LABELS unit)
