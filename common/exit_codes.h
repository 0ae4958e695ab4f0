// The exit statuses of every `chainlab` command: a contract with whoever runs it (a shell script,
// systemd's RestartPreventExitStatus, a Slurm job's state). One table, here; docs/exit-codes.md is
// its prose, and tests/cli/exit_codes_test.cc runs the real command for each code. No other number
// leaves `chainlab` (CLI11's own codes are mapped in cli/main.cc).
#pragma once

namespace chainlab {

// The command did what it was asked: a campaign complete (run, master), a worker stopped by a
// signal or told the campaign is complete, a file written, a status printed.
inline constexpr int kExitOk = 0;
// Failed after it started: something went wrong while it ran (the store could not commit, the port
// could not be bound), or a check it was asked to make says no (`worker --check --expect`, `export
// --genomes` finding a rebuilt genome that differs). Running it again may work.
inline constexpr int kExitFailed = 1;
// Refused before anything was written: bad flags (an unknown flag, a missing or out-of-range
// value), a bad config or key file, a database that is missing (without the step that creates it),
// holds another campaign, another robot model or a newer schema. Running it again changes nothing.
inline constexpr int kExitUsage = 2;
// `chainlab worker`: the master refused this worker (its key is not on the allow-list, another
// chainlab version or numerics fingerprint, cut off). Listing the key may let it in later.
inline constexpr int kExitWorkerRefused = 3;
// `chainlab worker`: its evaluators could not start (ODE not usable, an endpoint ZeroMQ cannot use).
inline constexpr int kExitWorkerFailed = 4;
// `chainlab worker --give-up-after D`: no master answered for D.
inline constexpr int kExitWorkerGaveUp = 5;
// A damaged database (SQLite's quick_check found damage, store/integrity.h): refused by the commands
// that write (nothing was written), named by `chainlab status` (which prints what it can).
inline constexpr int kExitDamaged = 6;
// `run`, `master`: stopped by SIGINT, SIGTERM, or SIGHUP without a log file to reopen; everything is
// committed and the same command resumes. (`worker` and `status --watch` exit 0 on these.)
inline constexpr int kExitStopped = 130;

}  // namespace chainlab
