#include "dsr/protocol/monitor_record.hpp"

#include <algorithm>
#include <cstring>

namespace dsr::protocol {

RecordBook::RecordBook(int agents, std::int64_t steps, double dt) : steps_(steps) {
  const auto rows = static_cast<size_t>(steps + 1);
  const auto n = static_cast<size_t>(agents);
  trajectory_.dt = dt;
  trajectory_.zs.assign(rows, 0.0);
  trajectory_.z.assign(rows, std::vector<double>(n, 0.0));
  next_step_.assign(n + 1, 0);
  first_step_.assign(n + 1, -1);
}

double& RecordBook::Value(size_t column, std::int64_t k) {
  return column == 0 ? trajectory_.zs[static_cast<size_t>(k)] : trajectory_.z[static_cast<size_t>(k)][column - 1];
}

std::int64_t RecordBook::FirstDifferent(size_t column, std::int64_t first, const std::vector<double>& values) const {
  for (std::int64_t k = first; k < next_step_[column]; ++k) {
    const double again = values[static_cast<size_t>(k - first)];
    const double held =
        column == 0 ? trajectory_.zs[static_cast<size_t>(k)] : trajectory_.z[static_cast<size_t>(k)][column - 1];
    if (std::memcmp(&again, &held, sizeof again) != 0) return k;
  }
  return -1;
}

RecordBook::Added RecordBook::Add(const RecordMsg& r) {
  using Kind = Added::Kind;
  const auto column = static_cast<size_t>(r.agent);
  if (column >= next_step_.size()) return {Kind::kRefused, "monitor: record from unknown agent " + std::to_string(column)};
  const std::string who = PeerLabel(static_cast<int>(column));
  if (r.first_step < 0)  // a process leaving after a fault says so before it goes
    return {Kind::kLeaving,
            "monitor: " + who + " left the run (record complete through step " + std::to_string(CompleteThrough()) + ")"};
  std::int64_t& next = next_step_[column];
  if (first_step_[column] < 0) {
    // A monitor joining mid-run gets each column from the first batch written after its reader
    // matched: the record is complete from the latest of these first steps on.
    first_step_[column] = r.first_step;
    next = r.first_step;
  }
  const std::int64_t last = r.first_step + static_cast<std::int64_t>(r.values.size()) - 1;
  if (last < next) {
    ++duplicates_;
    return {Kind::kDuplicate, ""};
  }
  if (r.first_step > next || last > steps_)
    return {Kind::kRefused, "monitor: lost the record of " + who + " for steps " + std::to_string(next) + ".." +
                                std::to_string(r.first_step - 1)};
  // A resumed agent sends again the steps before the ones that died with its predecessor: the
  // ones held already must be the same bits, or the resumed run is not the same run.
  const std::int64_t different = FirstDifferent(column, r.first_step, r.values);
  if (different >= 0)
    return {Kind::kRefused,
            "monitor: " + who + " sent a different value for step " + std::to_string(different) + " than before"};
  for (std::int64_t k = next; k <= last; ++k) Value(column, k) = r.values[static_cast<size_t>(k - r.first_step)];
  next = last + 1;
  return {Kind::kStored, ""};
}

std::int64_t RecordBook::CompleteThrough() const {
  return *std::min_element(next_step_.begin(), next_step_.end()) - 1;
}

std::int64_t RecordBook::CompleteFrom() const {
  if (std::any_of(first_step_.begin(), first_step_.end(), [](std::int64_t k) { return k < 0; })) return -1;
  return *std::max_element(first_step_.begin(), first_step_.end());
}

std::string RecordBook::Laggard() const {
  const auto slowest = std::min_element(next_step_.begin(), next_step_.end());
  return PeerLabel(static_cast<int>(slowest - next_step_.begin())) + " after step " + std::to_string(*slowest - 1);
}

Trajectory RecordBook::Rows(std::int64_t from, std::int64_t through) const {
  Trajectory part;
  part.dt = trajectory_.dt;
  for (std::int64_t k = std::max<std::int64_t>(from, 0); k <= through; ++k) {
    part.zs.push_back(trajectory_.zs[static_cast<size_t>(k)]);
    part.z.push_back(trajectory_.z[static_cast<size_t>(k)]);
  }
  return part;
}

}  // namespace dsr::protocol
