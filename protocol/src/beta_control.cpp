#include "dsr/protocol/beta_control.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace dsr::protocol {

namespace {

constexpr size_t kBuckets = 34;
constexpr size_t kWordsPerRow = 10;

std::uint64_t Bits(double value) {
  std::uint64_t word = 0;
  std::memcpy(&word, &value, sizeof word);
  return word;
}

double Real(std::uint64_t word) {
  double value = 0.0;
  std::memcpy(&value, &word, sizeof value);
  return value;
}

}  // namespace

std::vector<std::uint64_t> PackSummary(const StalenessCounts& counts) {
  std::vector<std::uint64_t> words;
  words.reserve(kBuckets);
  words.push_back(static_cast<std::uint64_t>(counts.newer));
  for (size_t s = 0; s < 32; ++s) words.push_back(static_cast<std::uint64_t>(s < counts.steps.size() ? counts.steps[s] : 0));
  words.push_back(static_cast<std::uint64_t>(counts.capped));
  return words;
}

std::optional<StalenessCounts> UnpackSummary(const std::vector<std::uint64_t>& words) {
  if (words.size() != kBuckets) return std::nullopt;
  const auto limit = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max() / 64);
  for (std::uint64_t w : words)
    if (w > limit) return std::nullopt;  // no window counts that many; the sums must not overflow
  StalenessCounts counts;
  counts.newer = static_cast<std::int64_t>(words.front());
  for (size_t s = 0; s < 32; ++s) counts.steps.push_back(static_cast<std::int64_t>(words[s + 1]));
  counts.capped = static_cast<std::int64_t>(words.back());
  return counts;
}

std::vector<std::uint64_t> PackSchedule(const BetaSchedule& schedule) {
  std::vector<std::uint64_t> words;
  words.reserve(schedule.size() * kWordsPerRow);
  for (const BetaSwitch& s : schedule) {
    words.push_back(static_cast<std::uint64_t>(s.from_step));
    words.push_back(Bits(s.beta));
    words.push_back(static_cast<std::uint64_t>(s.announced_step));
    words.push_back(static_cast<std::uint64_t>(s.window));
    words.push_back(static_cast<std::uint64_t>(s.inputs));
    words.push_back(Bits(s.mean_staleness));
    words.push_back(Bits(s.mean_delay));
    words.push_back(Bits(s.loss));
    words.push_back(static_cast<std::uint64_t>(static_cast<std::int64_t>(s.tuning_delay)));
    words.push_back(Bits(s.radius));
  }
  return words;
}

std::optional<BetaSchedule> UnpackSchedule(const std::vector<std::uint64_t>& words) {
  if (words.empty() || words.size() % kWordsPerRow != 0) return std::nullopt;
  BetaSchedule schedule;
  for (size_t at = 0; at < words.size(); at += kWordsPerRow) {
    BetaSwitch s;
    s.from_step = static_cast<long long>(words[at]);
    s.beta = Real(words[at + 1]);
    s.announced_step = static_cast<long long>(words[at + 2]);
    s.window = static_cast<long long>(words[at + 3]);
    s.inputs = static_cast<long long>(words[at + 4]);
    s.mean_staleness = Real(words[at + 5]);
    s.mean_delay = Real(words[at + 6]);
    s.loss = Real(words[at + 7]);
    s.tuning_delay = static_cast<int>(static_cast<std::int64_t>(words[at + 8]));
    s.radius = Real(words[at + 9]);
    if (s.from_step < 0 || !std::isfinite(s.beta) || s.beta < 0.0) return std::nullopt;
    if (!schedule.empty() && s.from_step <= schedule.back().from_step) return std::nullopt;
    schedule.push_back(s);
  }
  return schedule;
}

void WindowStaleness::Reset() {
  counts_ = StalenessCounts{};
  counts_.steps.assign(32, 0);
}

void WindowStaleness::Count(std::int64_t k, std::int64_t used) {
  const std::int64_t stale = k - used;
  if (stale < 0) ++counts_.newer;
  else if (stale >= counts_.cap) ++counts_.capped;
  else ++counts_.steps[static_cast<size_t>(stale)];
}

std::optional<StalenessCounts> WindowStaleness::Done(std::int64_t k) {
  if ((k + 1) % window_steps_ != 0) return std::nullopt;
  StalenessCounts done = counts_;
  Reset();
  return done;
}

}  // namespace dsr::protocol
