#pragma once
// Every transport of a participant sits inside a wire transport: a Fast DDS chaining transport that
// changes three things of Fast DDS 2.9 and nothing else (each measured, see wire_transport.cpp):
// UDPv4 datagrams go out through one sendto on a socket of its own; a participant's goodbye
// received is dropped; a participant's announcement reaches one destination at most once per gap.
#include <fastdds/rtps/transport/TransportDescriptorInterface.h>

#include <chrono>
#include <memory>

namespace dsr::dds {

/// What a participant's transports do to its announcements, and to the heartbeats of its endpoint
/// announcers: the shortest time between two that go to one destination. Zero: none held back.
struct WireOptions {
  std::chrono::milliseconds announcement_gap{0};
  std::chrono::milliseconds heartbeat_gap{0};
};

/// `low` (UDPv4 or shared memory) inside a wire transport.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> WireDescriptor(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> low, const WireOptions& options);

/// Whether `descriptor` is a wire transport around UDPv4 (what --impair may wrap).
bool IsWireOverUdp(const std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>& descriptor);

}  // namespace dsr::dds
