#include "dsr/core/number_format.hpp"

#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstdlib>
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

std::string Printable(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    switch (c) {
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (byte >= 0x20 && byte != 0x7f) {
          out += c;
        } else {
          char escaped[8];
          std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
          out += escaped;
        }
    }
  }
  return out;
}

double ParseDouble(const std::string& token, const std::string& what) {
  // strtod, not stod: stod throws on subnormals, which WriteCsv can print.
  const char* begin = token.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (token.empty() || std::isspace(static_cast<unsigned char>(token[0])) ||
      end != begin + token.size() || !std::isfinite(value))
    throw std::invalid_argument(what + ": bad number '" + Printable(token) + "'");
  return value;
}

std::string JsonNumber(double value) { return std::isfinite(value) ? FormatExact(value) : "null"; }

}  // namespace dsr
