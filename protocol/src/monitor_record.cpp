#include "dsr/protocol/monitor_record.hpp"

#include <algorithm>
#include <cstring>

#include "dsr/core/vector_scenario.hpp"

namespace dsr::protocol {

RecordBook::RecordBook(int agents, std::int64_t steps, int dim)
    : steps_(steps),
      dim_(static_cast<size_t>(std::max(dim, 1))),
      columns_((static_cast<size_t>(agents) + 1) * dim_),
      latest_(static_cast<size_t>(agents) * dim_, 0.0) {
  next_step_.assign(columns_, 0);
  first_step_.assign(columns_, -1);
}

const std::vector<double>* RecordBook::Held(std::int64_t k) const {
  if (k > drained_through_) {
    if (k < pending_first_ || k >= pending_first_ + static_cast<std::int64_t>(pending_.size())) return nullptr;
    return &pending_[static_cast<size_t>(k - pending_first_)];
  }
  const std::int64_t kept_first = drained_through_ - static_cast<std::int64_t>(kept_.size()) + 1;
  if (k < kept_first) return nullptr;
  return &kept_[static_cast<size_t>(k - kept_first)];
}

std::vector<double>& RecordBook::Pending(std::int64_t k) {
  if (pending_.empty()) pending_first_ = k;
  for (; k < pending_first_; --pending_first_) pending_.emplace_front(columns_, 0.0);
  while (k >= pending_first_ + static_cast<std::int64_t>(pending_.size())) pending_.emplace_back(columns_, 0.0);
  return pending_[static_cast<size_t>(k - pending_first_)];
}

std::int64_t RecordBook::FirstDifferent(size_t column, std::int64_t first, const std::vector<double>& values) const {
  for (std::int64_t k = first; k < next_step_[column]; ++k) {
    const std::vector<double>* row = Held(k);
    if (row == nullptr) continue;  // older than the book keeps: no listener re-sends it
    const double again = values[static_cast<size_t>(k - first)];
    if (std::memcmp(&again, &(*row)[column], sizeof again) != 0) return k;
  }
  return -1;
}

std::string RecordBook::ColumnLabel(size_t column) const {
  const std::string who = PeerLabel(static_cast<int>(column / dim_));
  return dim_ == 1 ? who : who + " (" + ComponentName(static_cast<int>(column % dim_)) + ")";
}

RecordBook::Added RecordBook::Add(const RecordMsg& r) {
  using Kind = Added::Kind;
  if (r.component >= dim_)
    return {Kind::kRefused, "monitor: record of component " + std::to_string(r.component) + " from " +
                                PeerLabel(static_cast<int>(r.agent)) + " in a run of " + std::to_string(dim_) +
                                (dim_ == 1 ? " component" : " components")};
  const auto column = static_cast<size_t>(r.agent) * dim_ + r.component;
  if (static_cast<size_t>(r.agent) * dim_ >= columns_)
    return {Kind::kRefused, "monitor: record from unknown agent " + std::to_string(r.agent)};
  const std::string who = ColumnLabel(column);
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
  for (std::int64_t k = next; k <= last; ++k) Pending(k)[column] = r.values[static_cast<size_t>(k - r.first_step)];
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
  return ColumnLabel(static_cast<size_t>(slowest - next_step_.begin())) + " after step " + std::to_string(*slowest - 1);
}

RecordRows RecordBook::Drain() {
  RecordRows rows;
  rows.dim = static_cast<int>(dim_);
  const std::int64_t from = CompleteFrom();
  if (from < 0) return rows;
  const std::int64_t through = CompleteThrough();
  // Steps before every column's first are never complete (a monitor that joined mid-run).
  while (!pending_.empty() && pending_first_ < from) {
    pending_.pop_front();
    ++pending_first_;
  }
  rows.first = std::max(drained_through_ + 1, from);
  for (std::int64_t k = rows.first; k <= through; ++k) {
    std::vector<double>& row = pending_.front();
    const auto agents_from = static_cast<std::ptrdiff_t>(dim_);
    rows.zs.insert(rows.zs.end(), row.begin(), row.begin() + agents_from);
    rows.z.emplace_back(row.begin() + agents_from, row.end());
    kept_.push_back(std::move(row));
    if (static_cast<std::int64_t>(kept_.size()) > kKeptBehind) kept_.pop_front();
    pending_.pop_front();
    ++pending_first_;
  }
  if (!rows.empty()) {
    drained_through_ = through;
    latest_ = rows.z.back();
  }
  return rows;
}

}  // namespace dsr::protocol
