# tests/proto: one test file per module of proto/ (wire.h is covered by tests/master/wire_test).
chainlab_test(curve_keys_test SOURCES curve_keys_test.cc LABELS unit)
