#include "dsr/core/inbox.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace dsr {

StepInbox::StepInbox(std::vector<int> senders, std::int64_t first_step, std::int64_t max_ahead)
    : senders_(std::move(senders)),
      lanes_(senders_.size(), Lane{{}, {}, first_step - 1}),
      next_step_(first_step),
      max_ahead_(max_ahead) {}

std::optional<size_t> StepInbox::LaneOf(int sender) const {
  // Few senders (the in-degree): a linear scan beats anything cleverer.
  for (size_t i = 0; i < senders_.size(); ++i)
    if (senders_[i] == sender) return i;
  return std::nullopt;
}

StepInbox::Offer StepInbox::Store(Lane& lane, std::int64_t step, double value) {
  if (!std::isfinite(value)) return Offer::kNotFinite;
  if (step < next_step_) return Offer::kStale;
  if (step - next_step_ >= max_ahead_) return Offer::kTooFarAhead;
  const auto index = static_cast<size_t>(step - next_step_);
  if (lane.values.size() <= index) {
    lane.values.resize(index + 1, 0.0);
    lane.present.resize(index + 1, false);
  }
  if (lane.present[index]) {
    const bool same = std::memcmp(&lane.values[index], &value, sizeof value) == 0;
    return same ? Offer::kDuplicate : Offer::kConflict;
  }
  lane.values[index] = value;
  lane.present[index] = true;
  lane.latest = std::max(lane.latest, step);
  return Offer::kStored;
}

StepInbox::Offer StepInbox::Put(int sender, std::int64_t step, double value,
                                std::optional<double> previous) {
  const auto lane = LaneOf(sender);
  if (!lane) return Offer::kUnknownSender;
  if (previous && step - 1 >= next_step_) {
    const Offer earlier = Store(lanes_[*lane], step - 1, *previous);
    if (earlier == Offer::kNotFinite || earlier == Offer::kConflict) return earlier;
  }
  return Store(lanes_[*lane], step, value);
}

bool StepInbox::Complete() const {
  return std::all_of(lanes_.begin(), lanes_.end(),
                     [](const Lane& lane) { return !lane.present.empty() && lane.present.front(); });
}

void StepInbox::Take(double* out) {
  for (size_t i = 0; i < lanes_.size(); ++i) {
    out[i] = lanes_[i].values.front();
    lanes_[i].values.pop_front();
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

}  // namespace dsr
