#pragma once
// What an agent has received of its in-neighbours' states, by step: the lockstep's bookkeeping,
// kept free of DDS so it is tested on its own.
#include <cstdint>
#include <deque>
#include <optional>
#include <limits>
#include <vector>

namespace dsr {

class Graph;

class StepInbox {
 public:
  enum class Offer {
    kStored,
    kDuplicate,     ///< the same value again (a republished sample): ignored
    kConflict,      ///< a different value for a step already held: ignored, worth reporting
    kStale,         ///< a step already consumed
    kTooFarAhead,   ///< beyond the window or the last step: no sender of the run can be there
    kNotFinite,     ///< NaN or infinity
    kUnknownSender  ///< not one of the expected senders
  };

  static constexpr std::int64_t kUnbounded = std::numeric_limits<std::int64_t>::max();

  /// `senders` in the order Gather writes them (ascending agent id for neighbours).
  /// `first_step` is the first step this inbox waits for. A step at or beyond
  /// next_step() + `max_ahead`, or after `last_step`, is refused.
  /// `width`: the values of one sample, a vector state's D components (1: a scalar run).
  StepInbox(std::vector<int> senders, std::int64_t first_step, std::int64_t max_ahead = 1 << 20,
            std::int64_t last_step = kUnbounded, int width = 1);

  /// Offers Z_sender[step]. Also offers `previous` as Z_sender[step - 1] when given, so a lost
  /// sample is recovered from the next one. A sample is taken whole or not at all: nothing of a
  /// refused one is stored.
  Offer Put(int sender, std::int64_t step, double value,
            std::optional<double> previous = std::nullopt);
  /// The same for a sample of width() values: `value` and `previous` (null: none) point to
  /// width() each, judged and stored whole, so the components of a vector state never part.
  Offer Put(int sender, std::int64_t step, const double* value, const double* previous);
  /// True when every sender's value for the next step is held.
  bool Complete() const;
  /// Writes the next step's values in sender order (width() per sender), and moves on to the
  /// step after.
  void Take(double* out);
  std::int64_t next_step() const { return next_step_; }
  /// The first sender whose value for the next step is missing.
  std::optional<int> FirstMissing() const;
  /// The highest step seen from `sender` (next_step() - 1 if none yet).
  std::int64_t Latest(int sender) const;
  const std::vector<int>& senders() const { return senders_; }
  int width() const { return static_cast<int>(width_); }

 private:
  struct Lane {
    std::deque<double> values;  // values[i * width_ + c] is component c of step next_step_ + i
    std::deque<bool> present;
    std::int64_t latest;
  };
  std::optional<size_t> LaneOf(int sender) const;
  Offer Store(Lane& lane, std::int64_t step, const double* value);
  bool SameAsHeld(const Lane& lane, size_t index, const double* value) const;

  std::vector<int> senders_;
  std::vector<Lane> lanes_;
  std::int64_t next_step_;
  std::int64_t max_ahead_;
  std::int64_t last_step_;
  size_t width_;
};

/// The `max_ahead` of agent `id`'s neighbour inbox in lockstep: an in-neighbour j publishes
/// Z_j[m] only once it holds Z_i[m - d] for d the length of the shortest path i -> ... -> j along
/// "is listened to by" links, so it is never more than d steps past the step agent i waits for.
/// Returns max d + 1 over i's in-neighbours, or StepInbox::kUnbounded if one of them does not
/// depend on i at all (a directed graph).
/// With the neighbours' states `min_delay` = D steps late (DeliveryModel::MinDelay), an agent
/// computes Z[k+1] from its in-neighbours' Z[k-D]: each link lets a neighbour run D + 1 steps
/// further ahead, and the agent itself publishes up to D steps past the step it waits for, so the
/// window is (max d + 1) (D + 1).
std::int64_t LockstepWindow(const Graph& graph, int id, int min_delay = 0);

}  // namespace dsr
