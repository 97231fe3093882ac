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

}  // namespace

TransportImpairment ParseImpairment(const std::string& spec) {
  if (spec.empty()) Refuse("expected KEY=VALUE[,KEY=VALUE...] with keys " + std::string(kKeys) + ", got ''");
  TransportImpairment impairment;
  std::set<std::string> seen;
  std::stringstream items(spec);
  for (std::string item; std::getline(items, item, ',');) {
    const size_t eq = item.find('=');
    if (item.empty() || eq == std::string::npos || eq == 0)
      Refuse("expected KEY=VALUE with keys " + std::string(kKeys) + ", got '" + Printable(item) + "' in '" +
             Printable(spec) + "'");
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (!seen.insert(key).second) Refuse(Printable(key) + " given twice in '" + Printable(spec) + "'");
    if (key == "loss") {
      impairment.loss = Number(key, value);
      if (impairment.loss < 0.0 || impairment.loss > 1.0)
        Refuse("loss=" + Printable(value) + ": expected a probability in [0, 1]");
    } else if (key == "delay") {
      impairment.delay_ms = Milliseconds(key, value);
    } else if (key == "jitter") {
      impairment.jitter_ms = Milliseconds(key, value);
    } else if (key == "seed") {
      impairment.seed = Seed(value);
    } else {
      Refuse("unknown key '" + Printable(key) + "' (keys: " + kKeys + ")");
    }
  }
  if (spec.back() == ',') Refuse("expected KEY=VALUE after the last ',' in '" + Printable(spec) + "'");
  if (impairment.jitter_ms > impairment.delay_ms)
    Refuse("jitter=" + FormatShort(impairment.jitter_ms) + " exceeds delay=" + FormatShort(impairment.delay_ms) +
           " (the delay is uniform in [delay - jitter, delay + jitter])");
  return impairment;
}

std::string SpecOf(const TransportImpairment& impairment) {
  return "loss=" + FormatShort(impairment.loss) + ",delay=" + FormatShort(impairment.delay_ms) +
         ",jitter=" + FormatShort(impairment.jitter_ms) + ",seed=" + std::to_string(impairment.seed);
}

// Seed and participant mixed apart first, so seed s of participant p is no neighbour of seed s + 1.
ImpairmentDice::ImpairmentDice(const TransportImpairment& impairment, std::uint64_t participant_id)
    : impairment_(impairment), bits_(Mix(impairment.seed) ^ Mix(~participant_id)) {}

DatagramFate ImpairmentDice::Next() {
  const double loss_draw = bits_.Uniform();
  const double delay_draw = bits_.Uniform();
  DatagramFate fate;
  fate.dropped = loss_draw < impairment_.loss;  // loss = 1: every draw in [0, 1) drops
  fate.delay_ms = impairment_.delay_ms + impairment_.jitter_ms * (2.0 * delay_draw - 1.0);
  fate.delay_ms = std::max(fate.delay_ms, 0.0);  // rounding at jitter = delay
  return fate;
}

}  // namespace dsr
