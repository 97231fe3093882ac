#include "dsr/dds/rtps_datagram.hpp"

#include <algorithm>
#include <cstring>

namespace dsr::dds {

namespace {

// RTPS 2.3, 8.3.3 and 9.4.5: a 20-octet header ("RTPS", version, vendor, GUID prefix), then
// submessages of a 4-octet header (id, flags, octetsToNextHeader) and a body.
constexpr std::size_t kMessageHeader = 20;
constexpr std::size_t kSubmessageHeader = 4;
constexpr std::uint8_t kPad = 0x01;
constexpr std::uint8_t kInfoTimestamp = 0x09;
constexpr std::uint8_t kData = 0x15;
constexpr std::uint8_t kDataFrag = 0x16;
// In DATA and DATA_FRAG: extraFlags (2), octetsToInlineQos (2), readerId (4), then writerId (4).
constexpr std::size_t kWriterIdAt = 8;

}  // namespace

bool CarriesDataOf(const std::uint8_t* datagram, std::size_t size, const std::vector<EntityId>& writers) {
  if (size < kMessageHeader || std::memcmp(datagram, "RTPS", 4) != 0) return false;
  std::size_t at = kMessageHeader;
  while (at + kSubmessageHeader <= size) {
    const std::uint8_t id = datagram[at];
    const bool little_endian = (datagram[at + 1] & 0x01) != 0;  // the E flag
    const std::size_t length = little_endian ? datagram[at + 2] | (datagram[at + 3] << 8)
                                             : (datagram[at + 2] << 8) | datagram[at + 3];
    const std::size_t body = at + kSubmessageHeader;
    // Length 0: the last submessage, up to the end of the message (but an empty PAD or INFO_TS).
    const std::size_t end = length == 0 && id != kPad && id != kInfoTimestamp ? size : body + length;
    if (end > size) return false;
    if ((id == kData || id == kDataFrag) && body + kWriterIdAt + 4 <= end) {
      EntityId writer;
      std::memcpy(writer.data(), datagram + body + kWriterIdAt, writer.size());
      if (std::find(writers.begin(), writers.end(), writer) != writers.end()) return true;
    }
    if (end == size) break;
    at = end;
  }
  return false;
}

}  // namespace dsr::dds
