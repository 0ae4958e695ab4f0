# tests/master: one test file per module of master/.
