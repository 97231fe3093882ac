#include "dsr/core/measured_delay.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {

constexpr const char* kKey = "\"staleness_histogram_steps\"";
constexpr int kMaxCap = 64;  // the monitor's is 32; the model's delays go to DeliveryModel::kMaxDelay

// A reader of the one object we need, "label": count pairs; errors name the file and the key.
class HistogramReader {
 public:
  HistogramReader(const std::string& text, size_t at, const std::string& file_name)
      : text_(text), at_(at), where_(file_name + ": staleness_histogram_steps") {}

  StalenessCounts Read() {
    Expect(':');
    Expect('{');
    std::vector<std::pair<std::string, std::int64_t>> entries;
    SkipBlanks();
    if (Peek() == '}') Fail("an empty histogram");
    while (true) {
      const std::string label = Label();
      Expect(':');
      entries.emplace_back(label, Count(label));
      SkipBlanks();
      if (Peek() == ',') {
        ++at_;
        continue;
      }
      Expect('}');
      break;
    }
    return FromEntries(entries);
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw std::invalid_argument(where_ + ": " + what); }
  void SkipBlanks() {
    while (at_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[at_]))) ++at_;
  }
  char Peek() const { return at_ < text_.size() ? text_[at_] : '\0'; }
  void Expect(char c) {
    SkipBlanks();
    if (Peek() != c) Fail(std::string("expected '") + c + "'" + (at_ < text_.size() ? "" : " before the end"));
    ++at_;
  }
  std::string Label() {
    Expect('"');
    const size_t end = text_.find('"', at_);
    if (end == std::string::npos) Fail("a label without its closing '\"'");
    std::string label = text_.substr(at_, end - at_);
    at_ = end + 1;
    return label;
  }
  std::int64_t Count(const std::string& label) {
    SkipBlanks();
    const size_t begin = at_;
    while (at_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[at_]))) ++at_;
    if (at_ == begin || at_ - begin > 15) Fail(Quoted(label) + ": expected a count (a whole number >= 0, below 1e15)");
    return std::stoll(text_.substr(begin, at_ - begin));
  }
  static std::string Quoted(const std::string& label) { return "\"" + Printable(label) + "\""; }
  static bool Digits(const std::string& s) {
    return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  }
  StalenessCounts FromEntries(const std::vector<std::pair<std::string, std::int64_t>>& entries) const {
    StalenessCounts counts;
    counts.cap = -1;
    bool newer_seen = false;
    for (const auto& [label, count] : entries)
      if (label.rfind(">=", 0) == 0) {
        if (!Digits(label.substr(2)) || counts.cap >= 0 || std::stoi(label.substr(2)) < 1 ||
            std::stoi(label.substr(2)) > kMaxCap)
          Fail(Quoted(label) + ": expected one \">=N\" bucket, N in 1.." + std::to_string(kMaxCap));
        counts.cap = std::stoi(label.substr(2));
        counts.capped = count;
      }
    if (counts.cap < 1) Fail("no \">=N\" bucket (the monitor writes \"<=-1\", \"0\", ..., \">=32\")");
    counts.steps.assign(static_cast<size_t>(counts.cap), 0);
    std::vector<bool> seen(static_cast<size_t>(counts.cap), false);
    for (const auto& [label, count] : entries) {
      if (label.rfind(">=", 0) == 0) continue;
      if (label == "<=-1") {
        if (newer_seen) Fail("\"<=-1\" given twice");
        newer_seen = true;
        counts.newer = count;
        continue;
      }
      if (!Digits(label)) Fail("unknown bucket " + Quoted(label) + " (expected \"<=-1\", \"0\", ..., \">=N\")");
      const int s = std::stoi(label);
      if (s >= counts.cap) Fail("bucket " + Quoted(label) + " not below \">=" + std::to_string(counts.cap) + "\"");
      if (seen[static_cast<size_t>(s)]) Fail("bucket " + Quoted(label) + " given twice");
      seen[static_cast<size_t>(s)] = true;
      counts.steps[static_cast<size_t>(s)] = count;
    }
    if (counts.Total() == 0) Fail("counts no input at all");
    return counts;
  }

  const std::string& text_;
  size_t at_;
  std::string where_;
};

}  // namespace

std::int64_t StalenessCounts::Total() const {
  std::int64_t total = newer + capped;
  for (std::int64_t c : steps) total += c;
  return total;
}

bool LooksLikeJson(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n");
  return first != std::string::npos && text[first] == '{';
}

StalenessCounts ParseStalenessHistogram(const std::string& json, const std::string& file_name) {
  const size_t at = json.find(kKey);
  if (at == std::string::npos)
    throw std::invalid_argument(file_name +
                                ": no \"staleness_histogram_steps\" in this JSON (only a real-time run's "
                                "monitor, --mode realtime, counts the input staleness)");
  return HistogramReader(json, at + std::char_traits<char>::length(kKey), file_name).Read();
}

MeasuredDelivery DeliveryFromStaleness(const StalenessCounts& counts, const std::string& file_name) {
  const int cap = counts.cap;
  // By age a = 0..cap, "<=-1" folded into 0 and ">=cap" at cap.
  std::vector<double> at_age(static_cast<size_t>(cap) + 1, 0.0);
  for (int s = 0; s < cap; ++s) at_age[static_cast<size_t>(s)] = static_cast<double>(counts.steps[static_cast<size_t>(s)]);
  at_age[0] += static_cast<double>(counts.newer);
  at_age[static_cast<size_t>(cap)] = static_cast<double>(counts.capped);
  const double total = static_cast<double>(counts.Total());
  MeasuredDelivery out;
  for (int a = 0; a <= cap; ++a) out.mean_staleness += a * at_age[static_cast<size_t>(a)] / total;
  // at_least[a]: inputs at least a steps old (S(a) times the total), exact in integers' doubles.
  std::vector<double> at_least(static_cast<size_t>(cap) + 2, 0.0);
  for (int a = cap; a >= 0; --a) at_least[static_cast<size_t>(a)] = at_least[static_cast<size_t>(a) + 1] + at_age[static_cast<size_t>(a)];
  // F(a), non-decreasing, while the inputs at least a old are resolved; constant after: lost.
  std::vector<double> arrived;
  double previous = 0.0;
  for (int a = 0; a < cap && at_least[static_cast<size_t>(a)] >= kResolvedShare * total; ++a) {
    previous = std::max(previous, 1.0 - at_least[static_cast<size_t>(a) + 1] / at_least[static_cast<size_t>(a)]);
    arrived.push_back(previous);
  }
  const double within = arrived.back();
  if (!(within > 0.0))
    throw std::invalid_argument(file_name + ": every input is " + std::to_string(cap) +
                                " or more steps old: beyond what the histogram resolves");
  out.loss = 1.0 - within;
  double below = 0.0;
  for (double f : arrived) {
    out.delay_pmf.push_back((f - below) / within);
    below = f;
  }
  while (out.delay_pmf.size() > 1 && out.delay_pmf.back() == 0.0) out.delay_pmf.pop_back();
  return out;
}

}  // namespace dsr
