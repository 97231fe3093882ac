#pragma once
// An outgoing RTPS datagram read just far enough to tell whose user data it carries. No Fast DDS
// header: the impaired transport asks it of every datagram, and unit tests build it alone.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dsr::dds {

/// The entity id of an RTPS endpoint: the last 4 octets of its GUID.
using EntityId = std::array<std::uint8_t, 4>;

/// True when `datagram` is an RTPS message (header "RTPS") holding a DATA or DATA_FRAG submessage
/// whose writer is one of `writers`. Heartbeats, ACKNACKs, GAPs, discovery and the DATA of other
/// writers are not; a malformed message is not either.
bool CarriesDataOf(const std::uint8_t* datagram, std::size_t size, const std::vector<EntityId>& writers);

}  // namespace dsr::dds
