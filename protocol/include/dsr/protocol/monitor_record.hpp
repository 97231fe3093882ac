#pragma once
// The monitor's record of a run: every column's values by step (column 0 the source's Zs,
// column I agent I's Z), filled as the record batches come, with what the batches themselves
// reveal: duplicates, gaps, a leaving process, a resumed agent's re-sent steps. The book holds
// only the steps not yet complete and the last kKeptBehind complete ones: complete steps are
// drained, in order, to whoever writes them, so its memory does not grow with the horizon.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "dsr/protocol/messages.hpp"

namespace dsr::protocol {

/// Complete steps drained from the book: row m is step first + m. A vector run of D components:
/// zs[m D + c] is Zs's component c, z[m] the agents' n x D values, agent-major (z[m][(i - 1) D + c]),
/// as VectorCsvRow takes them.
struct RecordRows {
  std::int64_t first = 0;
  int dim = 1;
  std::vector<double> zs;
  std::vector<std::vector<double>> z;
  bool empty() const { return zs.empty(); }
  std::int64_t rows() const { return static_cast<std::int64_t>(z.size()); }
  std::int64_t last() const { return first + rows() - 1; }
};

class RecordBook {
 public:
  /// Complete steps kept after they are drained, to check a resumed agent's re-sent steps: its
  /// listeners hold at most 256 (dsr::StateCustody), so it re-sends no older ones.
  static constexpr std::int64_t kKeptBehind = 1024;

  /// A run of `agents` agents and `steps` steps, each value of `dim` components: a column per
  /// (agent, component), column agent D + c, so a row is Zs's D values then the agents' n x D.
  RecordBook(int agents, std::int64_t steps, int dim = 1);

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
  /// The complete steps not drained yet, from CompleteFrom() on (none before every column has
  /// a first step); the book keeps only the last kKeptBehind of them afterwards.
  RecordRows Drain();
  /// Every agent's Z at the newest drained step (zeros before any; n x D agent-major).
  const std::vector<double>& Latest() const { return latest_; }
  /// Steps the book holds (pending and kept): bounded by the spread of the columns plus
  /// kKeptBehind, whatever the horizon.
  size_t HeldSteps() const { return pending_.size() + kept_.size(); }
  long long duplicates() const { return duplicates_; }
  std::int64_t steps() const { return steps_; }

 private:
  /// Row of step k (column 0 Zs), held: k not yet drained, or among the kept ones; else null.
  const std::vector<double>* Held(std::int64_t k) const;
  std::vector<double>& Pending(std::int64_t k);  // grows the pending window to hold k
  /// The first step of `values` that differs from what is held for steps first..next-1, or -1.
  std::int64_t FirstDifferent(size_t column, std::int64_t first, const std::vector<double>& values) const;

  /// "agent 3", or "agent 3 (y)" in a vector run: who a column is, for messages.
  std::string ColumnLabel(size_t column) const;

  const std::int64_t steps_;
  const size_t dim_;
  const size_t columns_;
  std::deque<std::vector<double>> pending_;  // pending_[m] is step pending_first_ + m
  std::int64_t pending_first_ = 0;
  std::deque<std::vector<double>> kept_;     // the last drained steps, kept_.back() the newest
  std::int64_t drained_through_ = -1;
  std::vector<double> latest_;
  std::vector<std::int64_t> next_step_;   // per column: next expected k
  std::vector<std::int64_t> first_step_;  // per column: first k received, -1 before any
  long long duplicates_ = 0;
};

}  // namespace dsr::protocol
