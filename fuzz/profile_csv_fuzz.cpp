// libFuzzer target: SourceProfile::ParseCsv on arbitrary text. A rejection must be one line naming
// file and line; an accepted table must give finite values, held at its last one.
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsr/core/number_format.hpp"
#include "dsr/core/profile.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using dsr::fuzz::Require;
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.csv";
  try {
    const dsr::SourceProfile p = dsr::SourceProfile::ParseCsv(text, file);
    Require(p.kind() == dsr::SourceProfile::Kind::kTable, "a CSV gives a table");
    Require(std::isfinite(p.Final()), "finite final value");
    for (const double dt : {1e-3, 0.1, 1.0, 1e3})
      for (long long k = 0; k <= 64; ++k) {
        const double value = p.At(k, dt);
        Require(std::isfinite(value), "finite interpolated value",
                "k = " + std::to_string(k) + ", dt = " + dsr::FormatExact(dt));
      }
    Require(p.At(1LL << 60, 1e300) == p.Final(), "held at the last value after the table");
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
