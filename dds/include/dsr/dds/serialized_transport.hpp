#pragma once
// Fast DDS 2.9's UDP transport keeps per-destination statistics in a list it does not lock: a
// thread opening a channel to a new destination appends to it while another thread sending looks
// a destination up in it, and the lookup's assertion (OutputTrafficManager.hpp:87) aborts the
// process. A discovery server opening channels to a burst of new clients while it sends died so.
// This chaining transport around UDPv4 opens and sends under one mutex; nothing else changes.
#include <fastdds/rtps/transport/TransportDescriptorInterface.h>

#include <memory>

namespace dsr::dds {

/// A transport descriptor whose transport is `udp`'s, its channel opening and sending serialized.
std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> SerializedDescriptor(
    std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> udp);

}  // namespace dsr::dds
