#include "dsr/protocol/record_batcher.hpp"

#include <utility>

namespace dsr::protocol {

RecordBatcher::RecordBatcher(std::uint64_t run, std::uint32_t column, std::int64_t last_step, size_t first_batch,
                             std::uint32_t component)
    : last_step_(last_step), size_(first_batch) {
  batch_.run = run;
  batch_.agent = column;
  batch_.component = component;
  batch_.values.reserve(kRecordBatch);
}

bool RecordBatcher::Add(std::int64_t k, double value) {
  if (batch_.values.empty()) batch_.first_step = k;
  batch_.values.push_back(value);
  return batch_.values.size() >= size_ || k == last_step_;
}

RecordMsg RecordBatcher::Take() {
  RecordMsg out = batch_;
  batch_.values.clear();
  size_ = kRecordBatch;
  return out;
}

RecordMsg RecordBatcher::Blank() const {
  RecordMsg blank;
  blank.run = batch_.run;
  blank.agent = batch_.agent;
  blank.component = batch_.component;
  return blank;
}

size_t StaggeredFirstBatch(int id, int n) {
  return kRecordBatch - static_cast<size_t>(id - 1) * kRecordBatch / static_cast<size_t>(n);
}

}  // namespace dsr::protocol
