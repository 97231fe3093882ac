#include "dsr/core/transport_impairment.hpp"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {

const char* const kKeys = "loss, delay, jitter, seed";

[[noreturn]] void Refuse(const std::string& why) { throw std::invalid_argument(why); }

double Number(const std::string& key, const std::string& value) {
  try {
    return ParseDouble(value, key);
  } catch (const std::invalid_argument&) {
    Refuse(key + "=" + Printable(value) + ": expected a number");
  }
}

std::uint64_t Seed(const std::string& value) {
  const bool digits = !value.empty() && value.size() <= 20 &&
                      std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c); });
  std::uint64_t seed = 0;
  bool fits = digits;
  for (char c : value) {
    if (!fits) break;
    const auto digit = static_cast<std::uint64_t>(c - '0');
    fits = seed <= (UINT64_MAX - digit) / 10;
    seed = seed * 10 + digit;
  }
  if (!fits) Refuse("seed=" + Printable(value) + ": expected an unsigned 64-bit integer");
  return seed;
}

double Milliseconds(const std::string& key, const std::string& value) {
  const double ms = Number(key, value);
  if (ms < 0.0 || ms > kMaxImpairDelayMs)
    Refuse(key + "=" + Printable(value) + ": expected milliseconds in [0, " + FormatShort(kMaxImpairDelayMs) + "]");
  return ms;
}

// SplitMix64's output function: a bijection that spreads every input bit over the output.
std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// The keys of one phase of a spec; `first`: the spec's first phase (seed, no at), else a later one
// (at, no seed). A key not given is 0.
struct Phase {
  ImpairmentChange link;  // at_s 0 for the first phase
  std::uint64_t seed = 0;
};

Phase ParsePhase(const std::string& part, const std::string& spec, bool first) {
  const std::string keys = first ? kKeys : "at, loss, delay, jitter";
  if (part.empty()) Refuse("expected KEY=VALUE[,KEY=VALUE...] with keys " + keys + ", got '" + Printable(part) + "'" +
                           (part == spec ? "" : " in '" + Printable(spec) + "'"));
  Phase phase;
  std::set<std::string> seen;
  std::stringstream items(part);
  for (std::string item; std::getline(items, item, ',');) {
    const size_t eq = item.find('=');
    if (item.empty() || eq == std::string::npos || eq == 0)
      Refuse("expected KEY=VALUE with keys " + keys + ", got '" + Printable(item) + "' in '" + Printable(spec) + "'");
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (!seen.insert(key).second) Refuse(Printable(key) + " given twice in '" + Printable(part) + "'");
    if (key == "loss") {
      phase.link.loss = Number(key, value);
      if (phase.link.loss < 0.0 || phase.link.loss > 1.0) Refuse("loss=" + Printable(value) + ": expected a probability in [0, 1]");
    } else if (key == "delay") {
      phase.link.delay_ms = Milliseconds(key, value);
    } else if (key == "jitter") {
      phase.link.jitter_ms = Milliseconds(key, value);
    } else if (key == "seed" && first) {
      phase.seed = Seed(value);
    } else if (key == "at" && !first) {
      phase.link.at_s = Number(key, value);
      if (!(phase.link.at_s > 0.0) || phase.link.at_s > kMaxImpairAtS)
        Refuse("at=" + Printable(value) + ": expected seconds in (0, " + FormatShort(kMaxImpairAtS) + "]");
    } else if (key == "seed" || key == "at") {
      Refuse(key + "=" + Printable(value) + ": " +
             (key == "seed" ? "the first phase's only (one seed for the run)" : "a later phase's only (after ';')"));
    } else {
      Refuse("unknown key '" + Printable(key) + "' (keys: " + keys + ")");
    }
  }
  if (part.back() == ',') Refuse("expected KEY=VALUE after the last ',' in '" + Printable(part) + "'");
  if (!first && !seen.count("at")) Refuse("'" + Printable(part) + "': a later phase needs at=SECONDS");
  if (phase.link.jitter_ms > phase.link.delay_ms)
    Refuse("jitter=" + FormatShort(phase.link.jitter_ms) + " exceeds delay=" + FormatShort(phase.link.delay_ms) +
           " (the delay is uniform in [delay - jitter, delay + jitter])");
  return phase;
}

std::string PhaseSpec(double loss, double delay_ms, double jitter_ms) {
  return "loss=" + FormatShort(loss) + ",delay=" + FormatShort(delay_ms) + ",jitter=" + FormatShort(jitter_ms);
}

}  // namespace

TransportImpairment ParseImpairment(const std::string& spec) {
  if (spec.empty()) Refuse("expected KEY=VALUE[,KEY=VALUE...] with keys " + std::string(kKeys) + ", got ''");
  if (spec.back() == ';') Refuse("expected a phase after the last ';' in '" + Printable(spec) + "'");
  TransportImpairment impairment;
  std::stringstream parts(spec);
  std::string part;
  std::getline(parts, part, ';');
  const Phase first = ParsePhase(part, spec, true);
  impairment.loss = first.link.loss;
  impairment.delay_ms = first.link.delay_ms;
  impairment.jitter_ms = first.link.jitter_ms;
  impairment.seed = first.seed;
  while (std::getline(parts, part, ';')) {
    const ImpairmentChange later = ParsePhase(part, spec, false).link;
    if (!impairment.later.empty() && later.at_s <= impairment.later.back().at_s)
      Refuse("at=" + FormatShort(later.at_s) + ": the phases' times must increase (after at=" +
             FormatShort(impairment.later.back().at_s) + ")");
    impairment.later.push_back(later);
  }
  return impairment;
}

std::string SpecOf(const TransportImpairment& impairment) {
  std::string spec = PhaseSpec(impairment.loss, impairment.delay_ms, impairment.jitter_ms) +
                     ",seed=" + std::to_string(impairment.seed);
  for (const ImpairmentChange& c : impairment.later)
    spec += ";at=" + FormatExact(c.at_s) + "," + PhaseSpec(c.loss, c.delay_ms, c.jitter_ms);  // exact: the order kept
  return spec;
}

// Seed and participant mixed apart first, so seed s of participant p is no neighbour of seed s + 1.
ImpairmentDice::ImpairmentDice(const TransportImpairment& impairment, std::uint64_t participant_id)
    : impairment_(impairment), bits_(Mix(impairment.seed) ^ Mix(~participant_id)) {}

DatagramFate ImpairmentDice::Next(double seconds) {
  const double loss_draw = bits_.Uniform();
  const double delay_draw = bits_.Uniform();
  double loss = impairment_.loss, delay_ms = impairment_.delay_ms, jitter_ms = impairment_.jitter_ms;
  for (const ImpairmentChange& c : impairment_.later) {
    if (c.at_s > seconds) break;
    loss = c.loss;
    delay_ms = c.delay_ms;
    jitter_ms = c.jitter_ms;
  }
  DatagramFate fate;
  fate.dropped = loss_draw < loss;  // loss = 1: every draw in [0, 1) drops
  fate.delay_ms = delay_ms + jitter_ms * (2.0 * delay_draw - 1.0);
  fate.delay_ms = std::max(fate.delay_ms, 0.0);  // rounding at jitter = delay
  return fate;
}

}  // namespace dsr
