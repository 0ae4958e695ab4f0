// Process-wide set-up of the Open Dynamics Engine, done once before the first world is built:
// dInitODE2, a check that the library is double precision, and handlers for ODE's error, debug and
// message callbacks so that ODE neither aborts the process nor prints unasked.
//
// ODE's dError and dDebug end the process when their handler returns, so our handlers throw an
// OdeFatalError instead; Simulate() catches it and ends the evaluation as exploded. Messages
// (dMessage: e.g. "LCP internal error, s <= 0") are counted into the OdeMessageLog of the
// evaluation running on the calling thread, if any, and otherwise dropped.
#pragma once

#include <stdexcept>
#include <string>

#include "common/status.h"

namespace chainlab {

// Thrown by the installed dError / dDebug handlers; never crosses the worker's module boundary.
class OdeFatalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Initialises ODE once for the process (later calls return the first call's status) and once for
// each calling thread (ODE's per-thread collision data). Call it on every thread that simulates;
// Evaluate() does. Fails if the library is not built with double precision: results would differ
// from every other worker's.
Status InitOde();

// Where ODE's messages go while an evaluation runs on this thread.
struct OdeMessageLog {
  int count = 0;
  std::string first;  // the first message, for diagnostics
};

// Routes ODE messages on this thread into `log` for the scope's lifetime (nesting restores).
class ScopedOdeMessageLog {
 public:
  explicit ScopedOdeMessageLog(OdeMessageLog* log);
  ~ScopedOdeMessageLog();
  ScopedOdeMessageLog(const ScopedOdeMessageLog&) = delete;
  ScopedOdeMessageLog& operator=(const ScopedOdeMessageLog&) = delete;

 private:
  OdeMessageLog* previous_;
};

}  // namespace chainlab
