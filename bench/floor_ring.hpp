#pragma once
// dsr-floor's lockstep over shared memory, its pure part: which slot of an agent's ring holds
// which step, and what an agent must see its neighbours publish before it reads and before it
// overwrites. floor.cpp maps it onto a POSIX shared-memory segment and futexes.
#include <cstdint>
#include <cstring>

namespace dsr::bench {

/// Every agent has a ring of `depth` slots and a sequence number, the last step it published:
/// it writes Z_i[s] into slot Slot(s), then publishes s. With `min_delay` D, the smallest delay
/// of the delivery model (0 without one), agent i reads its in-neighbours' samples in step order,
/// each once, up to NeededBefore(k) to step k -> k+1 (dsr::DelayLine::NeededThrough), and it
/// writes step s only once every listener (out-neighbour) has published ListenersBefore(s): a
/// listener that has published m has read every sample through m - 1 - D, so none of them will
/// read again the step s - depth that the slot held. depth >= D + 2 cannot deadlock (the agent
/// furthest behind can always step); DepthFor adds two steps of slack.
class FloorRing {
 public:
  FloorRing(int depth, int min_delay);
  /// The ring depth floor.cpp uses for a delivery model whose smallest delay is `min_delay`.
  static int DepthFor(int min_delay) { return min_delay + 4; }

  int depth() const { return depth_; }
  int min_delay() const { return min_delay_; }
  /// The slot of step `step` (>= 0).
  int Slot(std::int64_t step) const { return static_cast<int>(step % depth_); }
  /// The newest step of each in-neighbour that stepping k -> k+1 reads: max(k - D, 0).
  std::int64_t NeededBefore(std::int64_t k) const { return k > min_delay_ ? k - min_delay_ : 0; }
  /// The step every listener must have published before step `step` is written; <= 0 (every
  /// agent has published step 0 at the start) when the slot held no step yet.
  std::int64_t ListenersBefore(std::int64_t step) const { return step - depth_ + 1 + min_delay_; }

 private:
  int depth_;
  int min_delay_;
};

/// FNV-1a over the bits of each value added: an agent's trajectory Z_i[0..N] in one number, to
/// set against the reference simulator's bit for bit without carrying the trajectory.
class BitsHash {
 public:
  void Add(double value) {
    unsigned char bytes[sizeof value];
    std::memcpy(bytes, &value, sizeof value);
    for (unsigned char byte : bytes) hash_ = (hash_ ^ byte) * 1099511628211ull;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

}  // namespace dsr::bench
