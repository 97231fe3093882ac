#pragma once
// How the neighbours' states and the source's Zs reach an agent: late by a fixed number of steps,
// late by a random number of steps drawn per delivery, or lost. The agent always uses the newest
// sample it has received; its own Z_i[k], Z_i[k-1] and v_i[k-1] are never delayed. Pure and
// seeded: dsr-sim and every agent of a lockstep run draw the same deliveries.
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace dsr {

/// The delivery of every (receiver, sender, step) sample. Step 0 (the initial states and Zs[0])
/// is known to everyone from the start: never late, never lost.
struct DeliveryModel {
  int delay_steps = 0;             ///< fixed delay D (when `delay_pmf` is empty)
  std::vector<double> delay_pmf;   ///< delay_pmf[d]: probability of a delay of d steps
  double loss = 0.0;               ///< probability that one delivery is lost
  std::uint64_t seed = 1;          ///< of the loss and delay draws
  std::string delay_source;        ///< the file the distribution came from, for messages

  /// Every sample arrives at once: the plain law, bit for bit.
  bool Immediate() const { return delay_steps == 0 && delay_pmf.empty() && loss == 0.0; }
  /// Neither loss nor random delays: every sample arrives exactly D steps late.
  bool Fixed() const { return delay_pmf.empty() && loss == 0.0; }
  int MinDelay() const;
  int MaxDelay() const;
  /// E[d] under the distribution (D when fixed).
  double MeanDelay() const;
  /// The delays of positive probability (just D when fixed).
  std::vector<int> Support() const;

  /// The delay, in steps, of the delivery of `sender`'s sample of `step` to `receiver`, or none
  /// when it is lost. The source is sender 0. A counter-based generator (SplitMix64 of seed,
  /// receiver, sender, step): the same on every platform and in every process.
  std::optional<int> DelayOf(int receiver, int sender, std::int64_t step) const;

  /// Parses a delay distribution: one probability per line, "p" (the line's rank among the
  /// numbers, from 0, is the delay) or "d p" (delay d, each at most once); '#' comments. The
  /// probabilities are non-negative and sum to 1 within 1e-9. Errors name "FILE:LINE: ...".
  static std::vector<double> ParseDelayDistribution(const std::string& text, const std::string& file_name);
  static std::vector<double> LoadDelayDistribution(const std::string& path);

  /// The largest delay a distribution may give: it sizes the agents' histories.
  static constexpr int kMaxDelay = 64;
};

/// What one receiver holds of one sender under a DeliveryModel: the sender's samples are pushed
/// in step order (0, 1, 2, ...), and At(k) is the newest one received by step k.
class DelayLine {
 public:
  DelayLine(const DeliveryModel& model, int receiver, int sender);

  /// The sender's sample of `step`, the step after the last one pushed.
  void Push(std::int64_t step, double value);
  /// The last step At(k) may need pushed: max(k - MinDelay, 0).
  std::int64_t NeededThrough(std::int64_t k) const;
  /// The value the receiver uses at step k: non-decreasing k, pushed through NeededThrough(k).
  double At(std::int64_t k);
  /// The step of the sample At() returned last (-1 before any).
  std::int64_t held_step() const { return held_step_; }
  std::int64_t pushed_through() const { return pushed_through_; }

 private:
  static constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
  struct Sample {
    std::int64_t step;
    std::int64_t arrival;  // step + delay, kNever if lost
    double value;
  };
  DeliveryModel model_;  // a copy: a line outlives no one's model
  int receiver_;
  int sender_;
  int min_delay_;
  int max_delay_;
  std::deque<Sample> pending_;  // pushed, newer than the held one, possibly still in flight
  std::int64_t pushed_through_ = -1;
  std::int64_t held_step_ = -1;
  double held_value_ = 0.0;
};

}  // namespace dsr
