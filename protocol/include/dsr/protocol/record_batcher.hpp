#pragma once
// One column of the monitor's record, gathered into batches of kRecordBatch values.
#include <cstdint>

#include "dsr/protocol/messages.hpp"

namespace dsr::protocol {

class RecordBatcher {
 public:
  /// Column `column` (0: the source, I: agent I) of a run of `last_step` steps. The first batch
  /// holds `first_batch` values (1..kRecordBatch), the others kRecordBatch. `component`: which
  /// component of a vector run's column (0 x, 1 y, 2 z).
  RecordBatcher(std::uint64_t run, std::uint32_t column, std::int64_t last_step,
                size_t first_batch = kRecordBatch, std::uint32_t component = 0);
  /// Adds the value of step k; true when the batch is due (full, or k is the last step).
  bool Add(std::int64_t k, double value);
  bool empty() const { return batch_.values.empty(); }
  /// The batch so far, to write; the next one starts empty.
  RecordMsg Take();
  /// A record of this column with no values (for Leaving, or a resume's re-sent steps).
  RecordMsg Blank() const;

 private:
  RecordMsg batch_;
  std::int64_t last_step_;
  size_t size_;
};

/// The size of agent `id`'s first record batch in a network of `n`: shorter by the agent's share
/// of the batch, so the agents' record writes are spread over the steps instead of all falling
/// on every 64th one. Real time, grid:5x5, dt = 0.75 ms: that step had 83 late updates, the
/// others 20 on average.
size_t StaggeredFirstBatch(int id, int n);

}  // namespace dsr::protocol
