# tests/common: one test file per module of common/.
chainlab_test(genome_test SOURCES genome_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(genome_format_test SOURCES genome_format_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(ctrnn_test SOURCES ctrnn_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(mutation_test SOURCES mutation_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(rng_test SOURCES rng_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(morphology_test SOURCES morphology_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(subprocess_test SOURCES subprocess_test.cc LIBS chainlab_common LABELS unit)
chainlab_test(result_rules_test SOURCES result_rules_test.cc LIBS chainlab_common LABELS unit)
