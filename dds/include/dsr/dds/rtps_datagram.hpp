#pragma once
// An RTPS datagram read just far enough to tell what it carries: whose user data (the impaired
// transport), or a participant's announcement or goodbye (the wire transport). No Fast DDS header:
// the transports ask it of every datagram, and unit tests build it alone.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace dsr::dds {

/// The entity id of an RTPS endpoint: the last 4 octets of its GUID.
using EntityId = std::array<std::uint8_t, 4>;

/// The builtin writer of participant announcements (SPDP), RTPS 2.3 9.3.1.4.
constexpr EntityId kParticipantAnnouncer{0x00, 0x01, 0x00, 0xc2};

/// True when `datagram` is an RTPS message (header "RTPS") holding a DATA or DATA_FRAG submessage
/// whose writer is one of `writers`. Heartbeats, ACKNACKs, GAPs, discovery and the DATA of other
/// writers are not; a malformed message is not either.
bool CarriesDataOf(const std::uint8_t* datagram, std::size_t size, const std::vector<EntityId>& writers);

/// The builtin writers of endpoint announcements (SEDP), RTPS 2.3 9.3.1.4.
constexpr EntityId kPublicationsAnnouncer{0x00, 0x00, 0x03, 0xc2};
constexpr EntityId kSubscriptionsAnnouncer{0x00, 0x00, 0x04, 0xc2};

/// What a datagram is, for the wire transport.
enum class ParticipantNews {
  kNone,          ///< anything else, or a malformed message
  kAnnouncement,  ///< only the participant's announcement (SPDP DATA, alive), besides timestamps and padding
  kGoodbye,       ///< an SPDP DATA disposing or unregistering the participant: it is leaving
  /// Only heartbeats of one endpoint announcer (SEDP), besides timestamps, destinations and padding.
  kPublicationsHeartbeat,
  kSubscriptionsHeartbeat,
};

/// Reads `datagram` as ParticipantNews says. A goodbye is a DATA of kParticipantAnnouncer that
/// carries a key instead of data (the K flag, or no D flag), or whose inline QoS has a status
/// info (PID_STATUS_INFO) with the disposed or unregistered bit.
ParticipantNews ParticipantNewsOf(const std::uint8_t* datagram, std::size_t size);

}  // namespace dsr::dds
