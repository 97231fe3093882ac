#pragma once
// --beta adaptive on the control topics: an agent's staleness summary of a window goes up
// (SUMMARY), the source's verdict on a window goes down (BETA) with the whole schedule announced
// so far, so a process that missed a verdict, or a resumed agent, has every switch from the
// latest one. Both ride in the Control sample's `instances` sequence as 64-bit words; these
// functions are the one place that packs and unpacks them.
#include <cstdint>
#include <optional>
#include <vector>

#include "dsr/core/adaptive_beta.hpp"

namespace dsr::protocol {

/// The words of a summary: the 34 buckets of StalenessHistogram ("<=-1", 0..31, ">=32").
std::vector<std::uint64_t> PackSummary(const StalenessCounts& counts);
/// None unless exactly 34 words whose counts fit an int64 (a bad summary: dropped and counted).
std::optional<StalenessCounts> UnpackSummary(const std::vector<std::uint64_t>& words);

/// The words of a schedule: ten per row (from_step, beta's bits, announced_step, window, inputs,
/// mean_staleness's, mean_delay's and loss's bits, tuning_delay, radius's bits).
std::vector<std::uint64_t> PackSchedule(const BetaSchedule& schedule);
/// None unless whole rows with increasing steps and finite betas >= 0.
std::optional<BetaSchedule> UnpackSchedule(const std::vector<std::uint64_t>& words);

/// A SUMMARY as it came up: who, which window, its words (unchecked).
struct SummaryMsg {
  std::uint32_t agent = 0;
  std::int64_t window = 0;
  std::vector<std::uint64_t> words;
};

/// The agent's side, per window of W updates: the inputs counted, and the summary when complete.
class WindowStaleness {
 public:
  explicit WindowStaleness(long long window_steps) : window_steps_(window_steps) { Reset(); }
  /// Update k used an input of step `used`.
  void Count(std::int64_t k, std::int64_t used);
  /// After update k (the state is k + 1): the window's counts when k + 1 ends it, else none. A
  /// resumed agent's first window starts late: its total is short, and the source drops it.
  std::optional<StalenessCounts> Done(std::int64_t k);

 private:
  void Reset();
  long long window_steps_;
  StalenessCounts counts_;
};

}  // namespace dsr::protocol
