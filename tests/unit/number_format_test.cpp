// FormatExact and FormatShort print with std::to_chars; the CSV files, the JSON and every message
// must stay what printf's %.17g and %g printed, character for character.
#include "dsr/core/number_format.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace dsr {
namespace {

std::string Printf(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::vector<double> Specials() {
  const double inf = std::numeric_limits<double>::infinity();
  return {0.0, -0.0, 0.1, 1.0 / 3.0, 0.02, 1e16, 1e17, 9.999999999999999e16, 1e21, 1e-7, 1e-5, 123456.5,
          999999.5, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
          std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(), inf, -inf,
          std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN()};
}

// Every bit pattern is a double (NaNs with payloads and signs included); states near the
// consensus value are small numbers of either sign.
std::vector<double> SeededDoubles(int count) {
  std::mt19937_64 random(20261224);
  std::uniform_real_distribution<double> state(-1.0, 1.0);
  std::vector<double> values;
  for (int i = 0; i < count; ++i) {
    const std::uint64_t bits = random();
    double any;
    std::memcpy(&any, &bits, sizeof any);
    values.push_back(any);
    values.push_back(state(random));
    values.push_back(state(random) * 1e-12);
  }
  return values;
}

TEST(NumberFormat, ExactIsPrintfsSeventeenDigits) {
  for (const double v : Specials()) EXPECT_EQ(FormatExact(v), Printf("%.17g", v)) << Printf("%a", v);
  int mismatches = 0;
  for (const double v : SeededDoubles(200000)) mismatches += FormatExact(v) != Printf("%.17g", v);
  EXPECT_EQ(mismatches, 0);
}

TEST(NumberFormat, ShortIsPrintfsG) {
  for (const double v : Specials()) EXPECT_EQ(FormatShort(v), Printf("%g", v)) << Printf("%a", v);
  int mismatches = 0;
  for (const double v : SeededDoubles(200000)) mismatches += FormatShort(v) != Printf("%g", v);
  EXPECT_EQ(mismatches, 0);
}

TEST(NumberFormat, AppendExactAddsToWhatIsThere) {
  std::string row = "7,";
  AppendExact(row, 0.1);
  row += ',';
  AppendExact(row, -std::numeric_limits<double>::max());
  EXPECT_EQ(row, "7,0.10000000000000001,-1.7976931348623157e+308");
}

TEST(NumberFormat, ExactTextParsesBackToTheSameDouble) {
  for (const double v : SeededDoubles(20000)) {
    if (!std::isfinite(v)) continue;
    const double back = ParseDouble(FormatExact(v), "test");
    EXPECT_EQ(std::memcmp(&back, &v, sizeof v), 0) << FormatExact(v);
  }
}

}  // namespace
}  // namespace dsr
