#pragma once
// The monitor's record of a run: every column's values by step (column 0 the source's Zs,
// column I agent I's Z), filled as the record batches come, with what the batches themselves
// reveal: duplicates, gaps, a leaving process, a resumed agent's re-sent steps.
#include <cstdint>
#include <string>
#include <vector>

#include "dsr/core/trajectory.hpp"
#include "dsr/protocol/messages.hpp"

namespace dsr::protocol {

class RecordBook {
 public:
  /// A run of `agents` agents and `steps` steps, sampled every `dt` seconds.
  RecordBook(int agents, std::int64_t steps, double dt);

  /// What one batch did to the record. `problem` (kLeaving, kRefused) is the line the run fails with.
  struct Added {
    enum class Kind {
      kStored,     ///< new steps recorded (a resumed agent's re-sent ones matched bit for bit)
      kDuplicate,  ///< every step held already: counted, ignored
      kLeaving,    ///< its process is leaving the run after a fault
      kRefused,    ///< unknown column, a gap, past the horizon, or different bits for a held step
    };
    Kind kind = Kind::kStored;
    std::string problem;
  };
  Added Add(const RecordMsg& r);

  /// Every column is recorded for k <= this (-1: not step 0 yet).
  std::int64_t CompleteThrough() const;
  /// The first step recorded for every column (0 unless joined mid-run); -1 until each has one.
  std::int64_t CompleteFrom() const;
  /// The column furthest behind: "agent 3 after step 41".
  std::string Laggard() const;
  /// Every agent's Z at step k (zeros where nothing came).
  const std::vector<double>& Z(std::int64_t k) const { return trajectory_.z[static_cast<size_t>(k)]; }
  /// Rows from..through (through < from: none), as a trajectory whose row 0 is step `from`.
  Trajectory Rows(std::int64_t from, std::int64_t through) const;
  /// The whole record, steps 0..steps; the book is empty afterwards.
  Trajectory TakeAll() { return std::move(trajectory_); }
  long long duplicates() const { return duplicates_; }
  std::int64_t steps() const { return steps_; }

 private:
  double& Value(size_t column, std::int64_t k);
  /// The first step of `values` that differs from what is held for steps first..next-1, or -1.
  std::int64_t FirstDifferent(size_t column, std::int64_t first, const std::vector<double>& values) const;

  const std::int64_t steps_;
  Trajectory trajectory_;
  std::vector<std::int64_t> next_step_;   // per column: next expected k
  std::vector<std::int64_t> first_step_;  // per column: first k received, -1 before any
  long long duplicates_ = 0;
};

}  // namespace dsr::protocol
