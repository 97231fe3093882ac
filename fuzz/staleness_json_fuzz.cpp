// libFuzzer target: a monitor JSON as --delay-dist (ParseStalenessHistogram, then
// DeliveryFromStaleness). A rejection must be one line naming the file; an accepted histogram
// must give a delay distribution summing to 1 and a loss in [0, 1).
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsr/core/measured_delay.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using dsr::fuzz::Require;
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.json";
  try {
    const dsr::StalenessCounts counts = dsr::ParseStalenessHistogram(text, file);
    Require(counts.Total() > 0 && counts.cap >= 1 && counts.steps.size() == static_cast<size_t>(counts.cap),
            "a histogram that counts something, one bucket per staleness below the cap");
    const dsr::MeasuredDelivery d = dsr::DeliveryFromStaleness(counts, file);
    double sum = 0.0;
    for (double p : d.delay_pmf) {
      Require(p >= 0.0 && p <= 1.0, "probabilities in [0, 1]");
      sum += p;
    }
    Require(std::fabs(sum - 1.0) < 1e-9, "the delays sum to 1");
    Require(d.loss >= 0.0 && d.loss < 1.0, "a loss in [0, 1)");
    Require(d.delay_pmf.size() <= static_cast<size_t>(counts.cap), "delays below the cap");
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
