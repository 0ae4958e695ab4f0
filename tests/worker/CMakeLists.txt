# tests/worker: one test file per module of worker/.
