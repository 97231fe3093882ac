#include "dsr/core/custody.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace dsr {

namespace {

// Bit for bit: a resumed run must be the same run, and 0.0 == -0.0 would hide a difference.
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool SameState(const DsrState& a, const DsrState& b) {
  return a.k == b.k && SameBits(a.z, b.z) && SameBits(a.z_prev, b.z_prev) && SameBits(a.v_prev, b.v_prev);
}

std::string HolderName(int holder) { return holder == 0 ? "the source" : "agent " + std::to_string(holder); }

// Z[step] as `held` has it, if it has it.
std::optional<double> ValueAt(const HeldState& held, std::int64_t step) {
  if (step < held.first || step >= held.first + static_cast<std::int64_t>(held.values.size())) return std::nullopt;
  return held.values[static_cast<size_t>(step - held.first)];
}

}  // namespace

StateCustody::StateCustody(int holder, size_t capacity) : holder_(holder), capacity_(capacity), ring_(capacity) {
  if (capacity < 2) throw std::invalid_argument("StateCustody: capacity must be at least 2");
}

void StateCustody::Hold(std::int64_t step, double z, double z_prev, double v_prev) {
  if (step < 0 || !std::isfinite(z) || !std::isfinite(z_prev) || !std::isfinite(v_prev)) return;
  auto put = [&](std::int64_t m, double value) { ring_[static_cast<size_t>(m) % capacity_] = value; };
  if (any_ && step <= newest_.k) return;  // a repeat, or older than what is held
  // Z[step - 1] comes with the sample: one lost sample leaves no hole. A longer gap starts
  // the values afresh, so that they are always contiguous.
  if (!any_ || step > newest_.k + 2) first_ = std::max<std::int64_t>(step - 1, 0);
  if (step >= 1) put(step - 1, z_prev);
  put(step, z);
  any_ = true;
  newest_ = DsrState{step, z, z_prev, v_prev};
  first_ = std::max<std::int64_t>(first_, step - static_cast<std::int64_t>(capacity_) + 1);
}

HeldState StateCustody::Held() const {
  HeldState held;
  held.holder = holder_;
  held.any = any_;
  if (!any_) return held;
  held.state = newest_;
  held.first = first_;
  for (std::int64_t m = first_; m <= newest_.k; ++m) held.values.push_back(ring_[static_cast<size_t>(m) % capacity_]);
  return held;
}

std::optional<ResumePoint> ChooseResumePoint(const std::vector<HeldState>& held, std::string& error) {
  const HeldState* newest = nullptr;
  for (const HeldState& h : held)
    if (h.any && (!newest || h.state.k > newest->state.k)) newest = &h;
  if (!newest) {
    ResumePoint start;
    start.state.k = -1;
    return start;
  }
  for (size_t a = 0; a < held.size(); ++a) {
    if (!held[a].any) continue;
    for (size_t b = a + 1; b < held.size(); ++b) {
      if (!held[b].any) continue;
      if (held[a].state.k == held[b].state.k && !SameState(held[a].state, held[b].state)) {
        error = HolderName(held[a].holder) + " and " + HolderName(held[b].holder) + " hold different states for step " +
                std::to_string(held[a].state.k);
        return std::nullopt;
      }
      for (std::int64_t m = held[a].first; m <= held[a].state.k; ++m) {
        const auto other = ValueAt(held[b], m);
        if (other && !SameBits(*other, *ValueAt(held[a], m))) {
          error = HolderName(held[a].holder) + " and " + HolderName(held[b].holder) + " hold different values of Z[" +
                  std::to_string(m) + "]";
          return std::nullopt;
        }
      }
    }
  }
  ResumePoint point;
  point.state = newest->state;
  point.first = newest->first;
  point.values = newest->values;
  point.from_holder = newest->holder;
  return point;
}

}  // namespace dsr
