#pragma once
// What an agent has received of its in-neighbours' states, by step: the lockstep's bookkeeping,
// kept free of DDS so it is tested on its own.
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

namespace dsr {

class StepInbox {
 public:
  enum class Offer {
    kStored,
    kDuplicate,     ///< the same value again (a republished sample): ignored
    kConflict,      ///< a different value for a step already held: ignored, worth reporting
    kStale,         ///< a step already consumed
    kTooFarAhead,   ///< beyond the window: the sender ran away
    kNotFinite,     ///< NaN or infinity
    kUnknownSender  ///< not one of the expected senders
  };

  /// `senders` in the order Gather writes them (ascending agent id for neighbours).
  /// `first_step` is the first step this inbox waits for.
  StepInbox(std::vector<int> senders, std::int64_t first_step, std::int64_t max_ahead = 1 << 20);

  /// Offers Z_sender[step]. Also offers `previous` as Z_sender[step - 1] when given, so a lost
  /// sample is recovered from the next one.
  Offer Put(int sender, std::int64_t step, double value,
            std::optional<double> previous = std::nullopt);
  /// True when every sender's value for the next step is held.
  bool Complete() const;
  /// Writes the next step's values in sender order, and moves on to the step after.
  void Take(double* out);
  std::int64_t next_step() const { return next_step_; }
  /// The first sender whose value for the next step is missing.
  std::optional<int> FirstMissing() const;
  /// The highest step seen from `sender` (next_step() - 1 if none yet).
  std::int64_t Latest(int sender) const;
  const std::vector<int>& senders() const { return senders_; }

 private:
  struct Lane {
    std::deque<double> values;  // values[i] is step next_step_ + i
    std::deque<bool> present;
    std::int64_t latest;
  };
  std::optional<size_t> LaneOf(int sender) const;
  Offer Store(Lane& lane, std::int64_t step, double value);

  std::vector<int> senders_;
  std::vector<Lane> lanes_;
  std::int64_t next_step_;
  std::int64_t max_ahead_;
};

}  // namespace dsr
