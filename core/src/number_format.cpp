#include "dsr/core/number_format.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dsr {

std::string FormatExact(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string FormatShort(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

double ParseDouble(const std::string& token, const std::string& what) {
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(token, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != token.size() || !std::isfinite(value))
    throw std::invalid_argument(what + ": bad number '" + token + "'");
  return value;
}

}  // namespace dsr
