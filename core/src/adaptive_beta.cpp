#include "dsr/core/adaptive_beta.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "dsr/core/number_format.hpp"
#include "dsr/core/tuning.hpp"

namespace dsr {

double BetaAt(const BetaSchedule& schedule, long long k, double fallback) {
  double beta = fallback;
  for (const BetaSwitch& s : schedule) {
    if (s.from_step > k) break;
    beta = s.beta;
  }
  return beta;
}

std::string BetaScheduleCsvHeader() {
  return "from_step,beta,announced_step,window,inputs,mean_staleness,mean_delay,loss,tuning_delay,radius";
}

void WriteBetaScheduleCsv(const BetaSchedule& schedule, std::ostream& out) {
  out << BetaScheduleCsvHeader() << "\n";
  for (const BetaSwitch& s : schedule)
    out << s.from_step << "," << FormatExact(s.beta) << "," << s.announced_step << "," << s.window << ","
        << s.inputs << "," << FormatExact(s.mean_staleness) << "," << FormatExact(s.mean_delay) << ","
        << FormatExact(s.loss) << "," << s.tuning_delay << "," << FormatExact(s.radius) << "\n";
}

namespace {

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

std::string Trimmed(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return {};
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

// What a field says, or the error naming FILE:LINE and the column.
class FieldReader {
 public:
  explicit FieldReader(std::string where) : where_(std::move(where)) {}
  long long Integer(const std::string& text, const char* column) const {
    const std::string t = Trimmed(text);
    errno = 0;
    char* end = nullptr;
    const long long value = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || *end != '\0' || errno == ERANGE) Fail(column, "an integer", t);
    return value;
  }
  double Real(const std::string& text, const char* column) const {
    const std::string t = Trimmed(text);
    char* end = nullptr;
    const double value = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !std::isfinite(value)) Fail(column, "a finite number", t);
    return value;
  }
  [[noreturn]] void Fail(const std::string& what) const { throw std::invalid_argument(where_ + ": " + what); }

 private:
  [[noreturn]] void Fail(const char* column, const char* expected, const std::string& got) const {
    Fail(std::string(column) + ": expected " + expected + ", got '" + got + "'");
  }
  std::string where_;
};

}  // namespace

BetaSchedule ParseBetaSchedule(const std::string& text, const std::string& file_name) {
  BetaSchedule schedule;
  std::istringstream in(text);
  std::string raw;
  bool header_seen = false;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string content = Trimmed(raw);
    if (content.empty() || content.front() == '#') continue;
    const FieldReader read(file_name + ":" + std::to_string(line));
    for (char c : content)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') read.Fail("a control character in the line");
    if (!header_seen) {
      if (content.rfind("from_step,beta", 0) != 0)
        read.Fail("expected the header '" + BetaScheduleCsvHeader() + "' (at least 'from_step,beta')");
      header_seen = true;
      continue;
    }
    const std::vector<std::string> fields = SplitFields(content);
    if (fields.size() < 2 || fields.size() > 10)
      read.Fail("expected 2 to 10 comma-separated fields, got " + std::to_string(fields.size()));
    BetaSwitch s;
    s.from_step = read.Integer(fields[0], "from_step");
    if (s.from_step < 0) read.Fail("from_step: must be >= 0, got " + std::to_string(s.from_step));
    if (!schedule.empty() && s.from_step <= schedule.back().from_step)
      read.Fail("from_step " + std::to_string(s.from_step) + " is not after the previous row's " +
                std::to_string(schedule.back().from_step));
    s.beta = read.Real(fields[1], "beta");
    if (s.beta < 0.0) read.Fail("beta: must be >= 0, got " + FormatShort(s.beta));
    s.announced_step = fields.size() > 2 ? read.Integer(fields[2], "announced_step") : s.from_step;
    if (fields.size() > 3) s.window = read.Integer(fields[3], "window");
    if (fields.size() > 4) s.inputs = read.Integer(fields[4], "inputs");
    if (fields.size() > 5) s.mean_staleness = read.Real(fields[5], "mean_staleness");
    if (fields.size() > 6) s.mean_delay = read.Real(fields[6], "mean_delay");
    if (fields.size() > 7) s.loss = read.Real(fields[7], "loss");
    if (fields.size() > 8) s.tuning_delay = static_cast<int>(read.Integer(fields[8], "tuning_delay"));
    if (fields.size() > 9) s.radius = read.Real(fields[9], "radius");
    schedule.push_back(s);
  }
  if (schedule.empty())
    throw std::invalid_argument(file_name + ":" + std::to_string(std::max(line, 1)) +
                                ": no schedule row (expected the header, then from_step,beta rows)");
  return schedule;
}

BetaSchedule LoadBetaSchedule(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open beta schedule file");
  std::ostringstream text;
  text << file.rdbuf();
  return ParseBetaSchedule(text.str(), path);
}

std::string BetaScheduleJson(const BetaSchedule& schedule) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < schedule.size(); ++i) {
    const BetaSwitch& s = schedule[i];
    o << (i == 0 ? "" : ", ") << "{\"from_step\": " << s.from_step << ", \"beta\": " << FormatExact(s.beta)
      << ", \"announced_step\": " << s.announced_step << ", \"window\": " << s.window << ", \"inputs\": " << s.inputs
      << ", \"mean_staleness\": " << FormatExact(s.mean_staleness) << ", \"mean_delay\": " << FormatExact(s.mean_delay)
      << ", \"loss\": " << FormatExact(s.loss) << ", \"tuning_delay\": " << s.tuning_delay
      << ", \"radius\": " << FormatExact(s.radius) << "}";
  }
  o << "]";
  return o.str();
}

AdaptiveBetaRule::AdaptiveBetaRule(Eigen::MatrixXd k, std::vector<std::complex<double>> eigenvalues_of_k, double gamma,
                                   AdaptiveBetaSettings settings, double start_beta,
                                   std::vector<int> inputs_per_update)
    : k_(std::move(k)),
      eigenvalues_(std::move(eigenvalues_of_k)),
      gamma_(gamma),
      settings_(settings),
      inputs_per_update_(std::move(inputs_per_update)) {
  if (settings_.window_steps < 1) throw std::invalid_argument("--beta-window: must be at least 1 step");
  if (settings_.lead_steps < 1) throw std::invalid_argument("--beta-lead: must be at least 1 step");
  BetaSwitch start;
  start.beta = start_beta;
  schedule_.push_back(start);
}

std::string AdaptiveBetaRule::CheckSummary(const StalenessSummary& summary, int agent, long long window) const {
  if (summary.agent != agent)
    return "the summary of agent " + std::to_string(agent) + " names agent " + std::to_string(summary.agent);
  if (summary.window != window)
    return "agent " + std::to_string(agent) + "'s summary is of window " + std::to_string(summary.window) +
           ", not " + std::to_string(window);
  const StalenessCounts& c = summary.counts;
  if (c.cap != 32 || c.steps.size() != 32)
    return "agent " + std::to_string(agent) + "'s summary has " + std::to_string(c.steps.size()) +
           " staleness buckets, not 32";
  bool negative = c.newer < 0 || c.capped < 0;
  for (std::int64_t n : c.steps) negative = negative || n < 0;
  if (negative) return "agent " + std::to_string(agent) + "'s summary has a negative count";
  const long long per_update = inputs_per_update_.at(static_cast<size_t>(agent - 1));
  const long long expected = settings_.window_steps * per_update;
  if (delay_bound_ >= 0) {  // real time: the on-time updates of the window, a whole number of them
    if (c.Total() > expected || (per_update > 0 && c.Total() % per_update != 0))
      return "agent " + std::to_string(agent) + "'s summary counts " + std::to_string(c.Total()) +
             " inputs, not a whole number of updates of " + std::to_string(per_update) + " up to " +
             std::to_string(expected);
    return "";
  }
  if (c.Total() != expected)
    return "agent " + std::to_string(agent) + "'s summary counts " + std::to_string(c.Total()) + " inputs, not " +
           std::to_string(expected) + " (" + std::to_string(settings_.window_steps) + " updates)";
  return "";
}

double AdaptiveBetaRule::RadiusAt(int delay, double beta) const {
  return DelayedRecursion(k_, delay, eigenvalues_).SpectralRadius(gamma_, beta);
}

double AdaptiveBetaRule::TunedBeta(int delay) {
  const auto known = tuned_.find(delay);
  if (known != tuned_.end()) return known->second;
  // The tuning dsr-sim --tune prints as "best beta": the finer per-mode search without delay.
  const double beta = delay == 0 ? BestBeta(eigenvalues_, gamma_).beta
                                 : BestDelayedBeta(DelayedRecursion(k_, delay, eigenvalues_), gamma_).beta;
  tuned_.emplace(delay, beta);
  return beta;
}

double AdaptiveBetaRule::CeilingBeta(int delay) {
  const auto known = ceiling_.find(delay);
  if (known != ceiling_.end()) return known->second;
  // The betas under the ceiling at a delay are taken to be an interval from 0, as
  // LargestStableBeta takes the stable ones.
  double fits = 0.0, too_high = 1.0;
  if (!(RadiusAt(delay, 0.0) <= kAdaptiveRadiusCeiling)) {
    too_high = 0.0;
  } else {
    while (too_high - fits > 1e-6) {
      const double mid = (fits + too_high) / 2.0;
      (RadiusAt(delay, mid) <= kAdaptiveRadiusCeiling ? fits : too_high) = mid;
    }
  }
  ceiling_.emplace(delay, fits);
  return fits;
}

void AdaptiveBetaRule::Prepare(int max_delay) { Prepare(max_delay, max_delay); }

void AdaptiveBetaRule::Prepare(int max_delay, int max_ceiling_delay) {
  for (int delay = 0; delay <= max_delay; ++delay) TunedBeta(delay);
  for (int delay = 0; delay <= std::max(max_delay, max_ceiling_delay); ++delay) CeilingBeta(delay);
}

void AdaptiveBetaRule::SetRealTime(int tuned_bound, int ceiling_bound, int merged) {
  if (tuned_bound < 0 || ceiling_bound < tuned_bound || ceiling_bound > 30 || merged < 1)
    throw std::invalid_argument("adaptive beta: real-time bounds 0 <= tuned <= ceiling <= 30, merging >= 1 window");
  tuned_bound_ = tuned_bound;
  delay_bound_ = ceiling_bound;
  merged_ = static_cast<size_t>(merged);
}

double AdaptiveBetaRule::WorstRadius(const BetaSwitch&, double beta) const {
  double radius = 0.0;
  for (int d : support_) radius = std::max(radius, RadiusAt(d, beta));
  return radius;
}

BetaSwitch AdaptiveBetaRule::Choose(const MeasuredDelivery& measured) {
  BetaSwitch choice;
  support_.clear();
  for (size_t d = 0; d < measured.delay_pmf.size(); ++d) {
    choice.mean_delay += static_cast<double>(d) * measured.delay_pmf[d];
    if (measured.delay_pmf[d] > 0.0) support_.push_back(static_cast<int>(d));
  }
  choice.loss = measured.loss;
  choice.mean_staleness = measured.mean_staleness;
  choice.tuning_delay = static_cast<int>(std::lround(choice.mean_delay));
  const BetaSwitch& in_force = schedule_.back();
  if (in_force.window >= 0 && std::abs(choice.mean_delay - in_force.tuning_delay) <= kAdaptiveDelayHysteresis)
    choice.tuning_delay = in_force.tuning_delay;
  if (std::find(support_.begin(), support_.end(), choice.tuning_delay) == support_.end())
    support_.push_back(choice.tuning_delay);
  // Real time: no tuning mid-run; past the delays tuned for, the largest beta the ceiling allows.
  double beta = tuned_bound_ >= 0 && choice.tuning_delay > tuned_bound_ ? 1.0 : TunedBeta(choice.tuning_delay);
  for (int d : support_) beta = std::min(beta, CeilingBeta(d));
  choice.beta = beta;
  return choice;
}

WindowVerdict AdaptiveBetaRule::Decide(long long window, const std::vector<std::optional<StalenessSummary>>& summaries,
                                       long long earliest_step) {
  WindowVerdict verdict;
  std::string missing;
  std::string bad;
  StalenessCounts merged;
  merged.steps.assign(32, 0);
  for (size_t i = 0; i < inputs_per_update_.size(); ++i) {
    const int agent = static_cast<int>(i) + 1;
    const std::optional<StalenessSummary>* summary = i < summaries.size() ? &summaries[i] : nullptr;
    if (summary == nullptr || !summary->has_value()) {
      if (missing.empty()) missing = "no summary of window " + std::to_string(window) + " from agent " + std::to_string(agent);
      continue;
    }
    const std::string why = CheckSummary(**summary, agent, window);
    if (!why.empty()) {
      ++dropped_;
      if (bad.empty()) bad = why;
      continue;
    }
    const StalenessCounts& c = (*summary)->counts;
    merged.newer += c.newer;
    merged.capped += c.capped;
    for (size_t s = 0; s < 32; ++s) merged.steps[s] += c.steps[s];
  }
  if (!bad.empty()) {
    verdict.kind = WindowVerdict::Kind::kBad;
    verdict.why = bad + ": dropped, beta kept";
    return verdict;
  }
  if (!missing.empty()) {
    ++missing_;
    verdict.kind = WindowVerdict::Kind::kMissing;
    verdict.why = missing + ": beta kept";
    return verdict;
  }
  if (delay_bound_ >= 0 && merged.Total() > 0) {  // real time: with the windows measured before it
    recent_.push_back(merged);
    if (recent_.size() > merged_) recent_.erase(recent_.begin());
    for (size_t r = 0; r + 1 < recent_.size(); ++r) {
      merged.newer += recent_[r].newer;
      merged.capped += recent_[r].capped;
      for (size_t s = 0; s < 32; ++s) merged.steps[s] += recent_[r].steps[s];
    }
  }
  const long long inputs = merged.Total();
  if (inputs == 0) {  // real time: every update of the window late, in every agent
    ++missing_;
    verdict.kind = WindowVerdict::Kind::kMissing;
    verdict.why = "no on-time update in window " + std::to_string(window) + ": beta kept";
    return verdict;
  }
  BetaSwitch choice;
  long long beyond = 0, lost = 0;
  if (delay_bound_ >= 0) {
    // The oldest kAdaptiveTailShare of the inputs: lost, not delays.
    auto trim = static_cast<long long>(kAdaptiveTailShare * static_cast<double>(inputs));
    const auto take = [&](std::int64_t& bucket) {
      const long long taken = std::min<long long>(bucket, trim);
      bucket -= taken;
      trim -= taken;
      lost += taken;
    };
    take(merged.capped);
    for (size_t s = merged.steps.size(); s-- > 0 && trim > 0;) take(merged.steps[s]);
    beyond = merged.capped;
    for (size_t s = static_cast<size_t>(delay_bound_) + 1; s < merged.steps.size(); ++s) beyond += merged.steps[s];
  }
  if (delay_bound_ >= 0 && static_cast<double>(beyond) > kAdaptiveBeyondShare * static_cast<double>(inputs)) {
    // Older than every delay tuned for: the standard law, stable wherever any beta is.
    double sum = 0.0;
    for (size_t s = 0; s < merged.steps.size(); ++s) sum += static_cast<double>(s) * static_cast<double>(merged.steps[s]);
    sum += static_cast<double>(merged.cap) * static_cast<double>(merged.capped);
    choice.mean_staleness = sum / static_cast<double>(inputs - lost);
    choice.mean_delay = choice.mean_staleness;
    choice.tuning_delay = -1;  // none: beyond the bound
    choice.beta = 0.0;
    support_.clear();
  } else {
    if (delay_bound_ >= 0) {  // what is older than the bound is counted as lost
      merged.capped = beyond + lost;
      merged.cap = delay_bound_ + 1;
      merged.steps.resize(static_cast<size_t>(merged.cap));
    }
    MeasuredDelivery measured;
    try {
      measured = DeliveryFromStaleness(merged, "window " + std::to_string(window));
    } catch (const std::invalid_argument& e) {  // every input 32 or more steps old
      ++missing_;
      verdict.kind = WindowVerdict::Kind::kMissing;
      verdict.why = std::string(e.what()) + ": beta kept";
      return verdict;
    }
    choice = Choose(measured);
  }
  choice.window = window;
  choice.inputs = inputs;
  choice.announced_step = (window + 1) * settings_.window_steps;
  // After the switch before it, too: a real-time source deciding several windows at once gives
  // them one earliest step.
  choice.from_step = std::max({choice.announced_step + settings_.lead_steps, earliest_step, schedule_.back().from_step + 1});
  if (std::abs(choice.beta - announced_beta()) <= kAdaptiveSwitchTolerance) {
    verdict.kind = WindowVerdict::Kind::kSame;
    return verdict;
  }
  choice.radius = WorstRadius(choice, choice.beta);  // for the record: one radius per delay
  schedule_.push_back(choice);
  verdict.kind = WindowVerdict::Kind::kSwitch;
  verdict.announced = choice;
  return verdict;
}

}  // namespace dsr
