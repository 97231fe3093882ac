#pragma once
#include <string>

namespace dsr {

/// 17 significant digits: parsing the text gives back the same double bit for bit.
std::string FormatExact(double value);
/// FormatExact(value) appended to `out`, without a string of its own.
void AppendExact(std::string& out, double value);
/// Up to 6 significant digits, for labels and messages.
std::string FormatShort(double value);
/// FormatExact, or null for NaN and infinities (JSON has no such numbers).
std::string JsonNumber(double value);
/// `text` with control characters escaped (\r, \t, \x01, ...): a message quoting it stays one line.
std::string Printable(const std::string& text);
/// Parses a whole token as a finite double; throws std::invalid_argument naming `what`.
double ParseDouble(const std::string& token, const std::string& what);

}  // namespace dsr
