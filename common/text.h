// Small text helpers shared by the parsers of files and headers.
#pragma once

#include <string_view>

namespace chainlab {

// `s` without leading and trailing spaces, tabs, carriage returns and newlines.
inline std::string_view TrimSpace(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace chainlab
