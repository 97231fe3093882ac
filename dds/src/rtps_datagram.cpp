#include "dsr/dds/rtps_datagram.hpp"

#include <algorithm>
#include <cstring>
#include <optional>

namespace dsr::dds {

namespace {

// RTPS 2.3, 8.3.3 and 9.4.5: a 20-octet header ("RTPS", version, vendor, GUID prefix), then
// submessages of a 4-octet header (id, flags, octetsToNextHeader) and a body.
constexpr std::size_t kMessageHeader = 20;
constexpr std::size_t kSubmessageHeader = 4;
constexpr std::uint8_t kPad = 0x01;
constexpr std::uint8_t kInfoTimestamp = 0x09;
constexpr std::uint8_t kInfoDestination = 0x0e;
constexpr std::uint8_t kHeartbeat = 0x07;
constexpr std::uint8_t kData = 0x15;
constexpr std::uint8_t kDataFrag = 0x16;
constexpr std::uint8_t kFirstVendorSubmessage = 0x80;  // Fast DDS's statistics submessage among them
// DATA flags (9.4.5.3): E endianness, Q inline QoS, D data, K key.
constexpr std::uint8_t kFlagLittleEndian = 0x01;
constexpr std::uint8_t kFlagInlineQos = 0x02;
constexpr std::uint8_t kFlagData = 0x04;
constexpr std::uint8_t kFlagKey = 0x08;
// In DATA and DATA_FRAG: extraFlags (2), octetsToInlineQos (2), readerId (4), then writerId (4).
constexpr std::size_t kInlineQosOffsetAt = 2;
constexpr std::size_t kWriterIdAt = 8;
// In HEARTBEAT: readerId (4), then writerId (4).
constexpr std::size_t kHeartbeatWriterIdAt = 4;
constexpr std::size_t kAfterOctetsToInlineQos = 4;
// Parameter ids (9.6.2.2).
constexpr std::uint16_t kPidSentinel = 0x0001;
constexpr std::uint16_t kPidStatusInfo = 0x0071;
constexpr std::uint8_t kStatusDisposedOrUnregistered = 0x03;

struct Submessage {
  std::uint8_t id;
  std::uint8_t flags;
  std::size_t body;  // offset of the body in the datagram
  std::size_t end;   // offset just past it
};

std::uint16_t Read16(const std::uint8_t* at, bool little_endian) {
  return static_cast<std::uint16_t>(little_endian ? at[0] | (at[1] << 8) : (at[0] << 8) | at[1]);
}

// Calls `visit` with each submessage in order until it returns false; false if malformed.
template <typename Visit>
bool ForEachSubmessage(const std::uint8_t* datagram, std::size_t size, Visit visit) {
  if (size < kMessageHeader || std::memcmp(datagram, "RTPS", 4) != 0) return false;
  std::size_t at = kMessageHeader;
  while (at + kSubmessageHeader <= size) {
    const std::uint8_t id = datagram[at];
    const std::uint8_t flags = datagram[at + 1];
    const std::size_t length = Read16(datagram + at + 2, (flags & kFlagLittleEndian) != 0);
    const std::size_t body = at + kSubmessageHeader;
    // Length 0: the last submessage, up to the end of the message (but an empty PAD or INFO_TS).
    const std::size_t end = length == 0 && id != kPad && id != kInfoTimestamp ? size : body + length;
    if (end > size) return false;
    if (!visit(Submessage{id, flags, body, end})) return true;
    if (end == size) break;
    at = end;
  }
  return true;
}

EntityId WriterOf(const std::uint8_t* datagram, const Submessage& s) {
  EntityId writer{};
  const std::size_t at = s.body + (s.id == kHeartbeat ? kHeartbeatWriterIdAt : kWriterIdAt);
  if (at + writer.size() <= s.end) std::memcpy(writer.data(), datagram + at, writer.size());
  return writer;
}

// The status info's flags in a DATA's inline QoS, if it has one; nothing if malformed.
std::optional<std::uint8_t> StatusInfo(const std::uint8_t* datagram, const Submessage& s) {
  const bool little_endian = (s.flags & kFlagLittleEndian) != 0;
  if (s.body + kAfterOctetsToInlineQos > s.end) return std::nullopt;
  std::size_t at = s.body + kAfterOctetsToInlineQos + Read16(datagram + s.body + kInlineQosOffsetAt, little_endian);
  while (at + 4 <= s.end) {
    const std::uint16_t pid = Read16(datagram + at, little_endian);
    const std::size_t length = Read16(datagram + at + 2, little_endian);
    if (pid == kPidSentinel) return std::uint8_t{0};
    if (at + 4 + length > s.end) return std::nullopt;
    if (pid == kPidStatusInfo && length == 4) return datagram[at + 4 + 3];  // the flags are the last octet
    at += 4 + length;
  }
  return std::nullopt;
}

}  // namespace

bool CarriesDataOf(const std::uint8_t* datagram, std::size_t size, const std::vector<EntityId>& writers) {
  bool carries = false;
  ForEachSubmessage(datagram, size, [&](const Submessage& s) {
    if (s.id == kData || s.id == kDataFrag) {
      const EntityId writer = WriterOf(datagram, s);
      carries = s.body + kWriterIdAt + writer.size() <= s.end &&
                std::find(writers.begin(), writers.end(), writer) != writers.end();
    }
    return !carries;
  });
  return carries;
}

ParticipantNews ParticipantNewsOf(const std::uint8_t* datagram, std::size_t size) {
  bool announcement = false, other = false, goodbye = false;
  std::optional<EntityId> heartbeat;  // the announcer whose heartbeats these are
  const bool well_formed = ForEachSubmessage(datagram, size, [&](const Submessage& s) {
    if (s.id == kInfoTimestamp || s.id == kInfoDestination || s.id == kPad || s.id >= kFirstVendorSubmessage)
      return true;
    const EntityId writer = WriterOf(datagram, s);
    if (s.id == kHeartbeat && s.body + kHeartbeatWriterIdAt + 4 <= s.end &&
        (writer == kPublicationsAnnouncer || writer == kSubscriptionsAnnouncer) && (!heartbeat || *heartbeat == writer)) {
      heartbeat = writer;
      return true;
    }
    if (s.id != kData || writer != kParticipantAnnouncer) {
      other = true;
      return true;
    }
    const bool key_only = (s.flags & kFlagKey) != 0 || (s.flags & kFlagData) == 0;
    const auto status = (s.flags & kFlagInlineQos) != 0 ? StatusInfo(datagram, s) : std::uint8_t{0};
    if (key_only || (status && (*status & kStatusDisposedOrUnregistered) != 0)) goodbye = true;
    else announcement = true;
    return true;
  });
  if (!well_formed) return ParticipantNews::kNone;
  if (goodbye) return ParticipantNews::kGoodbye;
  if (other || announcement == heartbeat.has_value()) return ParticipantNews::kNone;  // both, or neither
  if (announcement) return ParticipantNews::kAnnouncement;
  return *heartbeat == kPublicationsAnnouncer ? ParticipantNews::kPublicationsHeartbeat
                                              : ParticipantNews::kSubscriptionsHeartbeat;
}

}  // namespace dsr::dds
