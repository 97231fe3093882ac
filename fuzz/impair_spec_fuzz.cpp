// libFuzzer target: ParseImpairment on --impair specs. An accepted spec keeps its bounds and
// reads back the same from its written form; a rejected one is one line.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "dsr/core/transport_impairment.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using dsr::fuzz::Require;
  std::string spec = dsr::fuzz::Text(data, size);
  spec.erase(std::min(spec.find('\0'), spec.size()));  // as an argv string ends
  try {
    const dsr::TransportImpairment i = dsr::ParseImpairment(spec);
    Require(i.loss >= 0.0 && i.loss <= 1.0, "loss outside [0, 1]", spec);
    Require(i.delay_ms >= 0.0 && i.delay_ms <= dsr::kMaxImpairDelayMs, "delay outside its range", spec);
    Require(i.jitter_ms >= 0.0 && i.jitter_ms <= i.delay_ms, "jitter outside [0, delay]", spec);
    double at = 0.0;
    for (const dsr::ImpairmentChange& c : i.later) {
      Require(c.at_s > at && c.at_s <= dsr::kMaxImpairAtS, "a later phase's time out of order or range", spec);
      Require(c.loss >= 0.0 && c.loss <= 1.0 && c.delay_ms >= 0.0 && c.delay_ms <= dsr::kMaxImpairDelayMs &&
                  c.jitter_ms >= 0.0 && c.jitter_ms <= c.delay_ms,
              "a later phase outside its bounds", spec);
      at = c.at_s;
    }
    // Written back (6 significant digits, a phase's time exact), it parses, and writes back the same.
    const std::string written = dsr::SpecOf(i);
    std::string read_back;
    try {
      read_back = dsr::SpecOf(dsr::ParseImpairment(written));
    } catch (const std::invalid_argument& e) {
      Require(false, "SpecOf wrote what the parser refuses", written + ": " + e.what());
    }
    Require(read_back == written, "SpecOf does not read back", written);
    dsr::ImpairmentDice dice(i, size);
    for (int k = 0; k < 4; ++k) {
      const dsr::DatagramFate fate = dice.Next();
      Require(fate.delay_ms >= 0.0 && fate.delay_ms <= i.delay_ms + i.jitter_ms, "a delay outside its range", spec);
    }
    for (const dsr::ImpairmentChange& c : i.later) {  // each phase's fate from its time on
      const dsr::DatagramFate fate = dice.Next(c.at_s);
      Require(fate.delay_ms >= 0.0 && fate.delay_ms <= c.delay_ms + c.jitter_ms, "a phase's delay outside its range",
              spec);
    }
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    Require(!message.empty() && message.find_first_of("\n\r") == std::string::npos, "message spans lines",
            message);
  }
  return 0;
}
