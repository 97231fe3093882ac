#pragma once
// --impair: what a process does to the agent-state and source datagrams it sends (loss, delay,
// jitter), parsed once, and the seeded dice that decide each datagram's fate. Pure: the DDS layer's
// impaired transport (dds/src/impaired_transport.cpp) applies the fates.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "dsr/core/graph.hpp"  // SplitMix64: the same numbers from a seed on every platform

namespace dsr {

/// A link's state from a time on: what --impair's later phases ("...;at=S,delay=MS") set.
struct ImpairmentChange {
  double at_s = 0.0;  ///< seconds after the sender's first impaired datagram
  double loss = 0.0;
  double delay_ms = 0.0;
  double jitter_ms = 0.0;
};

/// One sender's impairment of the datagrams it sends.
struct TransportImpairment {
  double loss = 0.0;       ///< probability that a datagram to one destination is dropped, in [0, 1]
  double delay_ms = 0.0;   ///< mean delay added before it is sent [ms]
  double jitter_ms = 0.0;  ///< the delay is uniform in [delay - jitter, delay + jitter] [ms]
  std::uint64_t seed = 0;  ///< with the sender's participant id, seeds its dice
  /// The link changing mid-run: each change in force from its at_s on (increasing), the fields
  /// above before the first.
  std::vector<ImpairmentChange> later;

  bool Delays() const {
    return delay_ms > 0.0 || jitter_ms > 0.0 ||
           std::any_of(later.begin(), later.end(), [](const ImpairmentChange& c) { return c.delay_ms > 0.0 || c.jitter_ms > 0.0; });
  }
};

/// The longest time a later phase of --impair may start at [s] (a day).
constexpr double kMaxImpairAtS = 86400.0;

/// The longest delay --impair takes [ms]: beyond it a lockstep run would only time out.
constexpr double kMaxImpairDelayMs = 10000.0;

/// "loss=P,delay=MS,jitter=MS,seed=S": every key optional, none twice, at least one given; then
/// any number of later phases ";at=S,loss=P,delay=MS,jitter=MS" (at given, increasing; no seed).
/// Throws std::invalid_argument saying what follows "--impair: ", e.g. "loss=1.5: expected a
/// probability in [0, 1]".
TransportImpairment ParseImpairment(const std::string& spec);

/// Every key, as the parser reads it: "loss=0.2,delay=6,jitter=0,seed=1" (then ";at=3,loss=0,...").
std::string SpecOf(const TransportImpairment& impairment);

/// What happens to one datagram on its way to one destination.
struct DatagramFate {
  bool dropped = false;
  double delay_ms = 0.0;  ///< when not dropped
};

/// The fates of one sender's datagrams: a SplitMix64 stream seeded from the impairment's seed and
/// the sender's participant id, so the senders of one run differ.
class ImpairmentDice {
 public:
  ImpairmentDice(const TransportImpairment& impairment, std::uint64_t participant_id);

  /// The next datagram's fate, `seconds` after the sender's first impaired datagram (the phase in
  /// force then decides). Every fate draws two numbers, dropped or not, so the delays of a seed do
  /// not depend on the loss.
  DatagramFate Next(double seconds = 0.0);

 private:
  TransportImpairment impairment_;
  SplitMix64 bits_;
};

}  // namespace dsr
