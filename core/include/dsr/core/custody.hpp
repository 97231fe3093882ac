#pragma once
// What the network holds of an agent, so that agent can be restarted where it died
// (--on-fault wait, dsr-agent --resume). Every process that listens to agent I keeps I's latest
// state (Z_I[k], Z_I[k-1], v_I[k-1], k) and its last values Z_I[m]; a resumed agent takes the
// newest state its listeners agree on, and the values give the monitor back the steps of its
// record that died with the process. Free of DDS, so it is tested on its own.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/dsr_law.hpp"

namespace dsr {

/// What one process holds of one agent's state stream.
struct HeldState {
  int holder = 0;            ///< who holds it: an agent id, 0 for the source
  bool any = false;          ///< false: no state of this agent reached the holder
  DsrState state;            ///< the newest state received
  std::int64_t first = 0;    ///< values[m] is Z[first + m], the last ones received, contiguous
  std::vector<double> values;
};

/// Keeps the newest state of one sender and its last `capacity` values of Z, step by step.
/// Fed with every sample that passed the wire checks; samples may repeat or come out of order.
class StateCustody {
 public:
  explicit StateCustody(int holder, size_t capacity = 256);
  /// A sample Z[step] (with Z[step-1] = z_prev and v[step-1] = v_prev). One with a negative step
  /// or a value that is not finite is not held: nobody could resume from it.
  void Hold(std::int64_t step, double z, double z_prev, double v_prev);
  /// The state and the values held, oldest first.
  HeldState Held() const;

 private:
  int holder_;
  size_t capacity_;
  bool any_ = false;
  DsrState newest_;
  std::vector<double> ring_;  // Z[m] at ring_[m % capacity_] for m in [first_, newest_.k]
  std::int64_t first_ = 0;
};

/// The state a resumed agent continues from, with the values of Z that precede it.
struct ResumePoint {
  DsrState state;            ///< k = -1: nobody held anything (the agent starts at step 0)
  std::int64_t first = 0;    ///< values[m] is Z[first + m], values.back() is Z[state.k]
  std::vector<double> values;
  int from_holder = 0;       ///< whose newest state it is
};

/// Picks the newest state among `held` (one per listener of the agent) and checks that the
/// holders agree wherever they overlap: the same value of Z for a step, the same state for
/// the same k. Fills `error` with one line naming the disagreeing holders, and returns nothing,
/// if they do not.
std::optional<ResumePoint> ChooseResumePoint(const std::vector<HeldState>& held, std::string& error);

}  // namespace dsr
