# tests/proto: one test file per module of proto/ (wire.h is covered by tests/master/wire_test).
chainlab_test(curve_keys_test SOURCES curve_keys_test.cc LABELS unit)
# Real CURVE and plaintext sockets on 127.0.0.1 in one process: ~2 s.
chainlab_test(handshake_monitor_test SOURCES handshake_monitor_test.cc LABELS integration)
