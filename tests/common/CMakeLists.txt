# tests/common: one test file per module of common/.
