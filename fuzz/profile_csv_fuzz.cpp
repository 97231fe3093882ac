// libFuzzer target: SourceProfile::ParseCsv and ParseCsvColumns on arbitrary text. A rejection must be one line naming
// file and line; an accepted table must give finite values, held at its last one.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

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
  // The same text as a vector run's profile (time,x,y[,z]): one table per component, or one line.
  for (const int dim : {2, 3}) {
    try {
      const std::vector<dsr::SourceProfile> components = dsr::SourceProfile::ParseCsvColumns(text, file, dim);
      Require(components.size() == static_cast<size_t>(dim), "one table per component");
      for (const dsr::SourceProfile& c : components) {
        Require(std::isfinite(c.Final()), "finite final value of a component");
        Require(c.At(1LL << 60, 1e300) == c.Final(), "a component held at its last value");
      }
    } catch (const std::invalid_argument& e) {
      dsr::fuzz::RequireFileMessage(e.what(), file, text);
    }
  }
  return 0;
}
