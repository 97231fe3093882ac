#include "dsr/protocol/control.hpp"

#include <algorithm>

namespace dsr::protocol {

PauseFollower::Changes PauseFollower::Follow(const std::vector<Pause>& announced, Time now) {
  Changes changes;
  changes.since = since_;
  for (auto followed = followed_.begin(); followed != followed_.end();) {
    const bool still = std::any_of(announced.begin(), announced.end(),
                                   [&](const Pause& p) { return p.agent == followed->first; });
    if (still) {
      ++followed;
      continue;
    }
    changes.ended.push_back(followed->second);
    followed = followed_.erase(followed);
  }
  for (const auto& pause : announced) {
    const auto followed = followed_.find(pause.agent);
    if (followed != followed_.end() && followed->second.number == pause.number) continue;
    if (followed_.empty()) since_ = now;
    followed_[pause.agent] = pause;
    changes.begun.push_back(pause);
  }
  return changes;
}

}  // namespace dsr::protocol
