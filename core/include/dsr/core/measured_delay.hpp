#pragma once
// A real-time run's measured input staleness turned into the model's deliveries, so that a
// run's monitor JSON can be given to --delay-dist (docs/delay.md, "From a real-time run").
//
// The two conventions. Real time counts, per input of every update, the staleness s = k minus
// the step of the input used, k being the step whose state the update reads (it computes
// k + 1): s = 0 is exactly what lockstep uses, Z_j[k]. The model at delay D uses
// Z_j[max(k - D, 0)] for the same update, so s = D: the staleness of a run with every input D
// steps late is D, and lockstep's is 0.
//
// What they measure differs, though: the staleness is the age of the newest input held, the
// model's delay that of one delivery; a newer sample that arrives sooner hides an older late one.
// With deliveries independent of each other the model's age A has
//   P(A >= a + 1) = P(A >= a) (1 - F(a)),   F(a) = P(a delivery arrives within a steps),
// so the measured histogram gives F(a) = 1 - S(a + 1) / S(a), S(a) the measured share of inputs
// at least a steps old. A fixed delay D (every input D old) gives F = 0 below D, 1 from D: the
// delay D itself, and lockstep the delay 0. Rules for what the model cannot express:
//   - "<=-1" (a neighbour's clock ticked first, newer than Z_j[k]) counts as staleness 0: the
//     model cannot be fresher than delay 0;
//   - F is made non-decreasing (each F(a) at least F(a - 1)): a histogram no independent delays
//     give (a bump of old inputs, e.g. the ticks after GO before the first sample arrives) is
//     read as its closest delays that do;
//   - F(a) is estimated only while at least kResolvedShare = 1% of the inputs are a or more
//     steps old (a ratio of a few inputs is noise), and at most up to a = cap - 1 = 31: what has
//     not arrived by then (including the ">=32" bucket) is lost, the model's loss, which
//     carries the older ages as a geometric tail. A real-time run with --impair loss=P
//     therefore maps to delay 0 with a loss near P, the model of --loss P.
#include <cstdint>
#include <string>
#include <vector>

namespace dsr {

/// The inputs per staleness as the monitor writes "staleness_histogram_steps".
struct StalenessCounts {
  std::int64_t newer = 0;           ///< "<=-1"
  std::vector<std::int64_t> steps;  ///< steps[s]: "s", for s in 0..cap - 1
  std::int64_t capped = 0;          ///< ">=cap"
  int cap = 32;
  std::int64_t Total() const;
};

/// The delivery delays and loss whose model staleness matches a measured one (see above).
struct MeasuredDelivery {
  std::vector<double> delay_pmf;  ///< of the deliveries that arrive, sums to 1
  double loss = 0.0;              ///< of every delivery
  double mean_staleness = 0.0;    ///< of the histogram, "<=-1" as 0 and ">=cap" as cap
};

/// The share of the inputs below which an age's arrival ratio is not estimated.
inline constexpr double kResolvedShare = 0.01;

/// Whether a --delay-dist file is a JSON object (a monitor's metrics) rather than a list.
bool LooksLikeJson(const std::string& text);
/// The "staleness_histogram_steps" object of a monitor JSON. Throws std::invalid_argument
/// naming `file_name` when it is missing, malformed or counts nothing.
StalenessCounts ParseStalenessHistogram(const std::string& json, const std::string& file_name);
/// The mapping above. Throws (naming `file_name`) when every input is cap steps or older.
MeasuredDelivery DeliveryFromStaleness(const StalenessCounts& counts, const std::string& file_name);

}  // namespace dsr
