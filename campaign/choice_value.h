// One value a config gives an open choice (campaign/open_choices.h), as TOML wrote it: a number, an
// integer, a string or a boolean. Its text form is TOML's, so that a variant's settings are stored,
// compared and shown as the config wrote them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "common/status.h"

namespace chainlab {

using ChoiceValue = std::variant<double, std::int64_t, std::string, bool>;

// The value as TOML writes it: 1.2, 50, "eqn3", true (doubles with every digit they need, and a
// decimal point: 1.0, not 1).
std::string ChoiceValueText(const ChoiceValue& value);

// A value written as TOML writes one (`--set NAME=VALUE`): an integer, a number, true or false, a
// quoted string, or a bare word taken as a string (--set model.fitness_form=eqn3). An error names
// the text.
Result<ChoiceValue> ParseChoiceValue(std::string_view text);

// The value as a number: a double or an integer; nullopt otherwise.
inline std::optional<double> AsNumber(const ChoiceValue& v) {
  if (const double* d = std::get_if<double>(&v)) return *d;
  if (const std::int64_t* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  return std::nullopt;
}

}  // namespace chainlab
