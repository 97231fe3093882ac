#pragma once
// --impair on the real transport: a Fast DDS chaining transport wrapped around UDPv4 that drops
// and delays the datagrams carrying this participant's agent-state and source DATA (loss, delay,
// jitter, seeded), as netem would on a link, and lets everything else through untouched. See
// docs/impairments.md.
#include <fastdds/rtps/transport/TransportDescriptorInterface.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dsr/core/transport_impairment.hpp"
#include "dsr/dds/rtps_datagram.hpp"
#include "dsr/sync/mutex.hpp"

namespace dsr::dds {

/// The writers whose DATA one participant's impaired transports impair, and what they did to it.
/// Shared by the participant, which names its stream writers as it creates them, and its transports.
class ImpairedTraffic {
 public:
  void Impair(const EntityId& writer);
  /// Whether any writer is impaired (the monitor writes no state, so none of its own).
  bool Any() const;
  /// Whether this datagram carries the DATA of an impaired writer.
  bool Carries(const std::uint8_t* datagram, std::size_t size) const;
  void Count(const DatagramFate& fate);
  /// "N datagrams to a destination: D dropped (P%), the others sent after M ms on average".
  std::string Account() const;

 private:
  mutable sync::Mutex mutex_;
  std::vector<EntityId> writers_ GUARDED_BY(mutex_);
  // Counters alone, read together only for the account at the end: atomics, no lock.
  std::atomic<std::uint64_t> fates_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> delay_us_{0};  // summed over the datagrams sent
};

/// A transport descriptor whose transport is `udp`'s, impaired by `impairment` with dice seeded
/// from its seed and `participant_id`, impairing what `traffic` names.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> ImpairedDescriptor(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> udp, const TransportImpairment& impairment,
    std::uint64_t participant_id, std::shared_ptr<ImpairedTraffic> traffic);

}  // namespace dsr::dds
