# tests/integration: real master and worker processes over real sockets.
