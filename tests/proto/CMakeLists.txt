# tests/proto: one test file per module of proto/.
chainlab_test(curve_keys_test SOURCES curve_keys_test.cc LIBS chainlab_proto chainlab_curve LABELS unit)
# Real CURVE and plaintext sockets on 127.0.0.1 in one process: ~2 s.
chainlab_test(handshake_monitor_test SOURCES handshake_monitor_test.cc LIBS chainlab_proto chainlab_curve LABELS integration)
chainlab_test(wire_test SOURCES wire_test.cc LIBS chainlab_proto LABELS unit)
chainlab_test(evaluation_wire_test SOURCES evaluation_wire_test.cc LIBS chainlab_proto LABELS unit)
