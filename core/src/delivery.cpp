#include "dsr/core/delivery.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// One uniform draw in [0, 1) per (seed, receiver, sender, step, purpose): integers and shifts
// only up to the last, exact, multiplication, so every platform draws the same double.
double Uniform(std::uint64_t seed, int receiver, int sender, std::int64_t step, std::uint64_t purpose) {
  std::uint64_t x = SplitMix64(seed);
  x = SplitMix64(x ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(receiver)));
  x = SplitMix64(x ^ static_cast<std::uint64_t>(static_cast<std::uint32_t>(sender)));
  x = SplitMix64(x ^ static_cast<std::uint64_t>(step));
  x = SplitMix64(x ^ purpose);
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

constexpr std::uint64_t kLossDraw = 1, kDelayDraw = 2;

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return {};
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

}  // namespace

int DeliveryModel::MinDelay() const {
  if (delay_pmf.empty()) return delay_steps;
  for (size_t d = 0; d < delay_pmf.size(); ++d)
    if (delay_pmf[d] > 0.0) return static_cast<int>(d);
  return 0;
}

int DeliveryModel::MaxDelay() const {
  if (delay_pmf.empty()) return delay_steps;
  for (size_t d = delay_pmf.size(); d-- > 0;)
    if (delay_pmf[d] > 0.0) return static_cast<int>(d);
  return 0;
}

double DeliveryModel::MeanDelay() const {
  if (delay_pmf.empty()) return delay_steps;
  double mean = 0.0;
  for (size_t d = 0; d < delay_pmf.size(); ++d) mean += static_cast<double>(d) * delay_pmf[d];
  return mean;
}

std::vector<int> DeliveryModel::Support() const {
  if (delay_pmf.empty()) return {delay_steps};
  std::vector<int> delays;
  for (size_t d = 0; d < delay_pmf.size(); ++d)
    if (delay_pmf[d] > 0.0) delays.push_back(static_cast<int>(d));
  return delays;
}

std::optional<int> DeliveryModel::DelayOf(int receiver, int sender, std::int64_t step) const {
  if (step == 0) return 0;
  if (loss > 0.0 && Uniform(seed, receiver, sender, step, kLossDraw) < loss) return std::nullopt;
  if (delay_pmf.empty()) return delay_steps;
  // Inverse CDF; the last delay of positive probability takes what rounding leaves above the sum.
  const double u = Uniform(seed, receiver, sender, step, kDelayDraw);
  double cumulative = 0.0;
  const int last = MaxDelay();
  for (int d = 0; d < last; ++d) {
    cumulative += delay_pmf[static_cast<size_t>(d)];
    if (u < cumulative) return d;
  }
  return last;
}

std::vector<double> DeliveryModel::ParseDelayDistribution(const std::string& text, const std::string& file_name) {
  std::vector<double> pmf;
  std::vector<int> set_on_line;  // by delay: the line that set it, 0 if none
  std::istringstream in(text);
  std::string raw;
  int ranked = 0, paired = 0, last_line = 0;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string content = Trim(raw.substr(0, raw.find('#')));
    if (content.empty()) continue;
    last_line = line;
    const std::string where = file_name + ":" + std::to_string(line);
    std::istringstream fields(content);
    std::vector<std::string> tokens;
    for (std::string token; fields >> token;) tokens.push_back(token);
    if (tokens.size() > 2) throw std::invalid_argument(where + ": expected 'p' or 'delay p'");
    long long delay = ranked;
    if (tokens.size() == 2) {
      const double d = ParseDouble(tokens[0], where + ": delay");
      if (d != std::floor(d) || d < 0 || d > kMaxDelay)
        throw std::invalid_argument(where + ": delay must be a whole number of steps in 0.." +
                                    std::to_string(kMaxDelay) + ", got " + Printable(tokens[0]));
      delay = static_cast<long long>(d);
      ++paired;
    } else {
      if (ranked > kMaxDelay)
        throw std::invalid_argument(where + ": more than " + std::to_string(kMaxDelay + 1) +
                                    " delays (0.." + std::to_string(kMaxDelay) + ")");
      ++ranked;
    }
    if (paired > 0 && ranked > 0)
      throw std::invalid_argument(where + ": mixes 'p' lines and 'delay p' lines");
    const double p = ParseDouble(tokens.back(), where + ": probability");
    if (p < 0.0) throw std::invalid_argument(where + ": probability must be >= 0, got " + Printable(tokens.back()));
    const auto index = static_cast<size_t>(delay);
    if (pmf.size() <= index) {
      pmf.resize(index + 1, 0.0);
      set_on_line.resize(index + 1, 0);
    }
    if (set_on_line[index] != 0)
      throw std::invalid_argument(where + ": delay " + std::to_string(delay) + " already given on line " +
                                  std::to_string(set_on_line[index]));
    set_on_line[index] = line;
    pmf[index] = p;
  }
  if (pmf.empty()) throw std::invalid_argument(file_name + ": no probabilities (expected one per line: p0, p1, ...)");
  double sum = 0.0;
  for (double p : pmf) sum += p;
  if (std::fabs(sum - 1.0) > 1e-9)
    throw std::invalid_argument(file_name + ":" + std::to_string(last_line) + ": the probabilities sum to " +
                                FormatExact(sum) + ", not 1 (within 1e-9)");
  while (pmf.back() == 0.0) pmf.pop_back();
  return pmf;
}

std::vector<double> DeliveryModel::LoadDelayDistribution(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open delay distribution file");
  std::ostringstream text;
  text << file.rdbuf();
  return ParseDelayDistribution(text.str(), path);
}

DelayLine::DelayLine(const DeliveryModel& model, int receiver, int sender)
    : model_(model),
      receiver_(receiver),
      sender_(sender),
      min_delay_(model.MinDelay()),
      max_delay_(model.MaxDelay()) {}

void DelayLine::Push(std::int64_t step, double value) {
  const std::optional<int> delay = model_.DelayOf(receiver_, sender_, step);
  pending_.push_back(Sample{step, delay ? step + *delay : kNever, value});
  pushed_through_ = step;
}

std::int64_t DelayLine::NeededThrough(std::int64_t k) const { return std::max<std::int64_t>(k - min_delay_, 0); }

double DelayLine::At(std::int64_t k) {
  // The newest sample that has arrived by k; every pending one is newer than the held one.
  for (auto it = pending_.rbegin(); it != pending_.rend(); ++it) {
    if (it->arrival > k) continue;
    held_step_ = it->step;
    held_value_ = it->value;
    pending_.erase(pending_.begin(), it.base());
    break;
  }
  // A sample of step m has arrived by m + max_delay or never: older ones cannot become newest.
  while (!pending_.empty() && pending_.front().step + max_delay_ <= k) pending_.pop_front();
  return held_value_;
}

}  // namespace dsr
