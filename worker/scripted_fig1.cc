#include "worker/scripted_fig1.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "worker/scripted_parts.h"
#include "worker/sensors.h"

namespace chainlab {
namespace {

// The claw base's range (degrees: docs/model.md) and its output for 0 degrees.
constexpr double kClawLo = -1, kClawHi = 120;
const double kClawLevel = scripted::HoldAtZero(kClawLo, kClawHi);
// The claw counts as raised when its rotation sensor reads within this of the angle claw_up asks for.
constexpr double kRaisedTolerance = 0.02;

// The rotation sensor's reading (sensors.h) at the angle the motors drive output o to (motors.cc).
double RotationAt(double o) {
  const double angle = world_constants::kTargetMargin * (kClawLo + o * (kClawHi - kClawLo));
  return (angle - kClawLo) / (kClawHi - kClawLo);
}
constexpr double kMaxSteps = 100000;

// One probe parameter: its name, where it lives (a real or a step count) and its range: [lo, hi],
// or (lo, hi] with lo_open; hi infinite for none.
struct Field {
  const char* name;
  double Fig1Parameters::*real;
  int Fig1Parameters::*count;
  double lo, hi;
  bool lo_open;
};

constexpr double kNone = std::numeric_limits<double>::infinity();
const Field kFields[] = {
    {"gait_hz", &Fig1Parameters::gait_hz, nullptr, 0, kNone, true},
    {"gait_amplitude", &Fig1Parameters::gait_amplitude, nullptr, 0, 1, false},
    {"steer", &Fig1Parameters::steer, nullptr, 0, kNone, false},
    {"claw_up", &Fig1Parameters::claw_up, nullptr, 0, 1, false},
    {"near", &Fig1Parameters::near, nullptr, 0, 1, false},
    {"settle_steps", nullptr, &Fig1Parameters::settle_steps, 0, kMaxSteps, false},
    {"lower_steps", nullptr, &Fig1Parameters::lower_steps, 0, kMaxSteps, false},
    {"close_steps", nullptr, &Fig1Parameters::close_steps, 0, kMaxSteps, false},
};

bool InRange(const Field& f, double v) {
  return (f.lo_open ? v > f.lo : v >= f.lo) && v <= f.hi && (f.count == nullptr || v == std::floor(v));
}

std::string RangeText(const Field& f) {
  char text[64];
  if (f.count != nullptr) {
    std::snprintf(text, sizeof text, "a step count from %g to %g", f.lo, f.hi);
  } else if (f.hi < kNone) {
    std::snprintf(text, sizeof text, "%g to %g", f.lo, f.hi);
  } else {
    std::snprintf(text, sizeof text, "%s %g", f.lo_open ? ">" : ">=", f.lo);
  }
  return text;
}

}  // namespace

Status SetFig1Parameter(Fig1Parameters& p, std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos) {
    return Status::InvalidArgument("--probe '" + std::string(assignment) + "': expected NAME=VALUE");
  }
  const std::string name(assignment.substr(0, eq)), value(assignment.substr(eq + 1));
  for (const Field& f : kFields) {
    if (name != f.name) continue;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v)) {
      return Status::InvalidArgument("--probe " + name + ": '" + value + "' is not a number");
    }
    if (!InRange(f, v)) {
      return Status::InvalidArgument("--probe " + name + ": " + value + " is out of range (" + RangeText(f) + ")");
    }
    if (f.count != nullptr) p.*f.count = static_cast<int>(v);
    else p.*f.real = v;
    return Status::Ok();
  }
  std::string names;
  for (const Field& f : kFields) names += std::string(names.empty() ? "" : ", ") + f.name;
  return Status::InvalidArgument("--probe: unknown parameter '" + name + "' (the probe's are: " + names + ")");
}

std::string DescribeFig1Parameters(const Fig1Parameters& p) {
  std::string out;
  for (const Field& f : kFields) {
    if (!out.empty()) out += ",";
    char value[32];
    if (f.count != nullptr) {
      std::snprintf(value, sizeof value, "%d", p.*f.count);
    } else {
      std::snprintf(value, sizeof value, "%g", p.*f.real);
    }
    out += std::string(f.name) + "=" + value;
  }
  return out;
}

std::string_view Fig1PhaseName(Fig1Phase phase) {
  switch (phase) {
    case Fig1Phase::kWalk: return "walk";
    case Fig1Phase::kSettle: return "settle";
    case Fig1Phase::kLower: return "lower";
    case Fig1Phase::kClose: return "close";
    case Fig1Phase::kSwing: return "swing";
  }
  return "?";
}

Fig1Controller::Fig1Controller(Morphology morphology, NeuronLayout layout, Fig1Parameters parameters)
    : n_(morphology, layout),
      p_(parameters),
      raised_reading_(RotationAt(parameters.claw_up)),
      gait_(morphology, parameters.gait_hz) {}

void Fig1Controller::Act(int step, const SensorValues& s, double dt, std::span<double> o) {
  const double near = 0.5 * (s[kDistanceLeft] + s[kDistanceRight]);
  const bool raised = std::fabs(s[kClawRotation] - raised_reading_) < kRaisedTolerance;
  if (phase_ == Fig1Phase::kWalk && raised && near >= p_.near) {
    phase_ = Fig1Phase::kSettle;
    stop_step_ = step;
  }
  const int since = stop_step_ < 0 ? 0 : step - stop_step_;
  if (phase_ != Fig1Phase::kWalk) {
    if (since >= p_.settle_steps + p_.lower_steps + p_.close_steps) {
      phase_ = Fig1Phase::kSwing;
    } else if (since >= p_.settle_steps + p_.lower_steps) {
      phase_ = Fig1Phase::kClose;
    } else if (since >= p_.settle_steps) {
      phase_ = Fig1Phase::kLower;
    }
  }

  if (phase_ == Fig1Phase::kWalk) {
    const double turn = p_.steer * (s[kDistanceLeft] - s[kDistanceRight]) / 0.01;
    const double left = p_.gait_amplitude * std::clamp(1.0 - turn, 0.0, 1.0);
    const double right = p_.gait_amplitude * std::clamp(1.0 + turn, 0.0, 1.0);
    gait_.LegOutputs(step * dt, left, right, o);
  } else {
    for (int i = 0; i < n_.legs; ++i) o[i] = 0.5;  // legs straight
  }
  double claw = p_.claw_up;
  if (phase_ == Fig1Phase::kLower) {
    const double f = p_.lower_steps > 0 ? double(since - p_.settle_steps) / p_.lower_steps : 1.0;
    claw = p_.claw_up + (kClawLevel - p_.claw_up) * std::min(1.0, f);
  } else if (phase_ == Fig1Phase::kClose) {
    claw = kClawLevel;
  } else if (phase_ == Fig1Phase::kSwing) {
    claw = 1.0;
  }
  o[n_.claw_base] = claw;
  const bool open = phase_ == Fig1Phase::kWalk || phase_ == Fig1Phase::kSettle || phase_ == Fig1Phase::kLower;
  o[n_.arms] = open ? 1.0 : 0.0;
  o[n_.tips] = open ? 1.0 : 0.0;
}

}  // namespace chainlab
