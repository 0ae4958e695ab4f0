#include "cli/fail.h"

#include <iostream>

namespace chainlab {

int Fail(std::string_view command, std::string_view message) {
  std::cerr << "chainlab " << command << ": error: " << message << "\n";
  return kExitUsage;
}

}  // namespace chainlab
