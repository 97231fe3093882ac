#include "dsr/core/number_format.hpp"

#include <charconv>
#include <cmath>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace dsr {

namespace {

// std::to_chars with a precision prints what printf prints in the "C" locale (the standard says
// so; number_format_test checks it against snprintf), about three times faster than %.17g: the
// monitor formats every agent's state of every step while the run goes on.
void AppendGeneral(std::string& out, double value, int precision) {
  char buffer[32];  // "-1.2345678901234567e-308" is 24
  const char* end = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, precision).ptr;
  out.append(buffer, static_cast<std::size_t>(end - buffer));
}

}  // namespace

void AppendExact(std::string& out, double value) { AppendGeneral(out, value, 17); }

std::string FormatExact(double value) {
  std::string text;
  AppendExact(text, value);
  return text;
}

std::string FormatShort(double value) {
  std::string text;
  AppendGeneral(text, value, 6);
  return text;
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
