# proto/: the versioned wire protocol between master and workers (issue 3). Nothing is built yet.
