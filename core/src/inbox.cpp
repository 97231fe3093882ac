#include "dsr/core/inbox.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "dsr/core/graph.hpp"

namespace dsr {

StepInbox::StepInbox(std::vector<int> senders, std::int64_t first_step, std::int64_t max_ahead,
                     std::int64_t last_step, int width)
    : senders_(std::move(senders)),
      lanes_(senders_.size(), Lane{{}, {}, first_step - 1}),
      next_step_(first_step),
      max_ahead_(max_ahead),
      last_step_(last_step),
      width_(static_cast<size_t>(std::max(width, 1))) {}

std::optional<size_t> StepInbox::LaneOf(int sender) const {
  // Few senders (the in-degree): a linear scan beats anything cleverer.
  for (size_t i = 0; i < senders_.size(); ++i)
    if (senders_[i] == sender) return i;
  return std::nullopt;
}

bool StepInbox::SameAsHeld(const Lane& lane, size_t index, const double* value) const {
  return std::memcmp(&lane.values[index * width_], value, width_ * sizeof(double)) == 0;
}

StepInbox::Offer StepInbox::Store(Lane& lane, std::int64_t step, const double* value) {
  if (step < next_step_) return Offer::kStale;
  const auto index = static_cast<size_t>(step - next_step_);
  if (lane.present.size() <= index) {
    lane.values.resize((index + 1) * width_, 0.0);
    lane.present.resize(index + 1, false);
  }
  if (lane.present[index]) return SameAsHeld(lane, index, value) ? Offer::kDuplicate : Offer::kConflict;
  std::copy(value, value + width_, lane.values.begin() + static_cast<std::ptrdiff_t>(index * width_));
  lane.present[index] = true;
  lane.latest = std::max(lane.latest, step);
  return Offer::kStored;
}

StepInbox::Offer StepInbox::Put(int sender, std::int64_t step, double value,
                                std::optional<double> previous) {
  return Put(sender, step, &value, previous ? &*previous : nullptr);
}

StepInbox::Offer StepInbox::Put(int sender, std::int64_t step, const double* value, const double* previous) {
  const auto lane = LaneOf(sender);
  if (!lane) return Offer::kUnknownSender;
  // Judge the whole sample before storing any of it.
  const auto finite = [this](const double* v) { return std::all_of(v, v + width_, [](double x) { return std::isfinite(x); }); };
  if (!finite(value) || (previous && !finite(previous))) return Offer::kNotFinite;
  if (step < next_step_) return Offer::kStale;  // before the subtraction below: no overflow
  if (step > last_step_ || step - next_step_ >= max_ahead_) return Offer::kTooFarAhead;
  if (previous && step > next_step_) {
    Lane& l = lanes_[*lane];
    const auto index = static_cast<size_t>(step - 1 - next_step_);
    if (index < l.present.size() && l.present[index] && !SameAsHeld(l, index, previous))
      return Offer::kConflict;  // its Z[step-1] contradicts what we hold: keep neither
    Store(l, step - 1, previous);
  }
  return Store(lanes_[*lane], step, value);
}

bool StepInbox::Complete() const {
  return std::all_of(lanes_.begin(), lanes_.end(),
                     [](const Lane& lane) { return !lane.present.empty() && lane.present.front(); });
}

void StepInbox::Take(double* out) {
  for (size_t i = 0; i < lanes_.size(); ++i) {
    for (size_t c = 0; c < width_; ++c) {
      out[i * width_ + c] = lanes_[i].values.front();
      lanes_[i].values.pop_front();
    }
    lanes_[i].present.pop_front();
  }
  ++next_step_;
}

std::optional<int> StepInbox::FirstMissing() const {
  for (size_t i = 0; i < lanes_.size(); ++i)
    if (lanes_[i].present.empty() || !lanes_[i].present.front()) return senders_[i];
  return std::nullopt;
}

std::int64_t StepInbox::Latest(int sender) const {
  const auto lane = LaneOf(sender);
  return lane ? lanes_[*lane].latest : next_step_ - 1;
}

std::int64_t LockstepWindow(const Graph& graph, int id, int min_delay) {
  // Breadth-first from `id` along "is listened to by" links (agent x -> every y with x in in(y)).
  const int n = graph.size();
  std::vector<std::vector<int>> listeners(static_cast<size_t>(n + 1));
  for (const AgentRow& row : graph.rows())
    for (const InLink& link : row.in) listeners[static_cast<size_t>(link.from)].push_back(row.id);
  std::vector<std::int64_t> distance(static_cast<size_t>(n + 1), -1);
  std::deque<int> queue{id};
  distance[static_cast<size_t>(id)] = 0;
  while (!queue.empty()) {
    const int x = queue.front();
    queue.pop_front();
    for (int y : listeners[static_cast<size_t>(x)])
      if (distance[static_cast<size_t>(y)] < 0) {
        distance[static_cast<size_t>(y)] = distance[static_cast<size_t>(x)] + 1;
        queue.push_back(y);
      }
  }
  std::int64_t farthest = 0;
  for (const InLink& link : graph.row(id).in) {
    const std::int64_t d = distance[static_cast<size_t>(link.from)];
    if (d < 0) return StepInbox::kUnbounded;
    farthest = std::max(farthest, d);
  }
  return (farthest + 1) * (min_delay + 1);
}

}  // namespace dsr
