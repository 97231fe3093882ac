// Telling the datagrams that carry a writer's DATA from the rest, as the impaired transport does, and
// a participant's announcements and goodbyes from the rest, as the wire transport does.
#include "dsr/dds/rtps_datagram.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <vector>

namespace dsr::test {
namespace {

using dds::CarriesDataOf;
using dds::EntityId;
using dds::ParticipantNews;
using dds::ParticipantNewsOf;
using Bytes = std::vector<std::uint8_t>;

const EntityId kState{0x00, 0x00, 0x12, 0x03};   // a user writer with key (kind 0x03)
const EntityId kRecord{0x00, 0x00, 0x13, 0x03};
const EntityId kDiscovery{0x00, 0x01, 0x00, 0xc2};  // the builtin participant writer

Bytes Header() {
  Bytes b{'R', 'T', 'P', 'S', 2, 3, 0x01, 0x0f};
  for (int i = 0; i < 12; ++i) b.push_back(static_cast<std::uint8_t>(i));  // GUID prefix
  return b;
}

// A submessage: id, flags (E set: little endian unless `big`), length, body.
void Add(Bytes& m, std::uint8_t id, const Bytes& body, bool big = false, bool zero_length = false) {
  const auto length = zero_length ? 0 : static_cast<std::uint16_t>(body.size());
  m.push_back(id);
  m.push_back(big ? 0x04 : 0x05);
  m.push_back(static_cast<std::uint8_t>(big ? length >> 8 : length & 0xff));
  m.push_back(static_cast<std::uint8_t>(big ? length & 0xff : length >> 8));
  m.insert(m.end(), body.begin(), body.end());
}

// A DATA (or DATA_FRAG) body: extraFlags, octetsToInlineQos, readerId, writerId, SN, payload.
Bytes DataBody(const EntityId& writer) {
  Bytes b{0, 0, 16, 0, 0, 0, 0, 0};
  b.insert(b.end(), writer.begin(), writer.end());
  for (int i = 0; i < 8 + 40; ++i) b.push_back(0xab);
  return b;
}

Bytes InfoTs() { return Bytes(8, 0x11); }

TEST(RtpsDatagram, TheDataOfANamedWriter) {
  Bytes m = Header();
  Add(m, 0x09, InfoTs());
  Add(m, 0x15, DataBody(kState));
  EXPECT_TRUE(CarriesDataOf(m.data(), m.size(), {kState}));
  EXPECT_TRUE(CarriesDataOf(m.data(), m.size(), {kRecord, kState}));
  EXPECT_FALSE(CarriesDataOf(m.data(), m.size(), {kRecord}));
  EXPECT_FALSE(CarriesDataOf(m.data(), m.size(), {}));
}

TEST(RtpsDatagram, DataFragAndBigEndianAndTheLastSubmessageToTheEnd) {
  Bytes frag = Header();
  Add(frag, 0x16, DataBody(kState), true);
  EXPECT_TRUE(CarriesDataOf(frag.data(), frag.size(), {kState}));
  Bytes last = Header();
  Add(last, 0x09, InfoTs());
  Add(last, 0x15, DataBody(kState), false, true);  // octetsToNextHeader 0: up to the end
  EXPECT_TRUE(CarriesDataOf(last.data(), last.size(), {kState}));
}

TEST(RtpsDatagram, AfterOtherSubmessagesAndOtherWriters) {
  Bytes m = Header();
  Add(m, 0x0e, Bytes(12, 0x22));  // INFO_DST
  Add(m, 0x15, DataBody(kRecord));
  Add(m, 0x07, Bytes(28, 0x00));  // HEARTBEAT
  Add(m, 0x15, DataBody(kState));
  EXPECT_TRUE(CarriesDataOf(m.data(), m.size(), {kState}));
  EXPECT_TRUE(CarriesDataOf(m.data(), m.size(), {kRecord}));
}

TEST(RtpsDatagram, HeartbeatsAcknacksAndDiscoveryAreNot) {
  // A HEARTBEAT and an ACKNACK name the writer too, at the same offset: only DATA counts.
  Bytes hb = Header();
  Bytes hb_body{0, 0, 0, 0};
  hb_body.insert(hb_body.end(), kState.begin(), kState.end());
  for (int i = 0; i < 20; ++i) hb_body.push_back(0);
  Add(hb, 0x07, hb_body);
  EXPECT_FALSE(CarriesDataOf(hb.data(), hb.size(), {kState}));
  Bytes ack = Header();
  Add(ack, 0x06, DataBody(kState));
  EXPECT_FALSE(CarriesDataOf(ack.data(), ack.size(), {kState}));
  Bytes spdp = Header();
  Add(spdp, 0x09, InfoTs());
  Add(spdp, 0x15, DataBody(kDiscovery));
  EXPECT_FALSE(CarriesDataOf(spdp.data(), spdp.size(), {kState}));
}

TEST(RtpsDatagram, MalformedIsNot) {
  Bytes m = Header();
  Add(m, 0x15, DataBody(kState));
  EXPECT_FALSE(CarriesDataOf(m.data(), 19, {kState}));       // shorter than the header
  Bytes cut(m.begin(), m.begin() + 30);                      // the DATA cut before its writer
  EXPECT_FALSE(CarriesDataOf(cut.data(), cut.size(), {kState}));
  Bytes liar = m;
  liar[22] = 0xff;  // a length past the end
  liar[23] = 0x7f;
  EXPECT_FALSE(CarriesDataOf(liar.data(), liar.size(), {kState}));
  Bytes other = m;
  other[3] = 'X';  // not RTPS
  EXPECT_FALSE(CarriesDataOf(other.data(), other.size(), {kState}));
  Bytes empty_pad = Header();
  Add(empty_pad, 0x01, {}, false, true);  // a PAD of length 0 is empty, not the rest
  Add(empty_pad, 0x15, DataBody(kState));
  EXPECT_TRUE(CarriesDataOf(empty_pad.data(), empty_pad.size(), {kState}));
}

// A DATA of the participant announcer with `flags` (E always set) and, if `status` is given, an
// inline QoS holding PID_STATUS_INFO with those flags.
Bytes Announcer(std::uint8_t flags, std::optional<std::uint8_t> status = std::nullopt) {
  Bytes body{0, 0, 16, 0, 0, 0, 0, 0};
  body.insert(body.end(), kDiscovery.begin(), kDiscovery.end());
  for (int i = 0; i < 8; ++i) body.push_back(0);  // writerSN
  if (status) {
    const Bytes qos{0x70, 0x00, 16, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,  // PID_KEY_HASH
                    0x71, 0x00, 4, 0, 0, 0, 0, *status,                                   // PID_STATUS_INFO
                    0x01, 0x00, 0, 0};                                                    // PID_SENTINEL
    body.insert(body.end(), qos.begin(), qos.end());
  }
  for (int i = 0; i < 40; ++i) body.push_back(0xab);
  Bytes m = Header();
  Add(m, 0x09, InfoTs());
  m.push_back(0x15);
  m.push_back(static_cast<std::uint8_t>(flags | 0x01));
  m.push_back(static_cast<std::uint8_t>(body.size() & 0xff));
  m.push_back(static_cast<std::uint8_t>(body.size() >> 8));
  m.insert(m.end(), body.begin(), body.end());
  return m;
}

TEST(ParticipantNews, AnAnnouncementIsTheAnnouncersDataAlone) {
  const Bytes plain = Announcer(0x04);
  EXPECT_EQ(ParticipantNewsOf(plain.data(), plain.size()), ParticipantNews::kAnnouncement);
  const Bytes alive = Announcer(0x06, 0x00);  // inline QoS, status info without a flag
  EXPECT_EQ(ParticipantNewsOf(alive.data(), alive.size()), ParticipantNews::kAnnouncement);
  Bytes statistics = plain;
  Add(statistics, 0x80, Bytes(52, 0x33));  // Fast DDS's statistics submessage rides along
  EXPECT_EQ(ParticipantNewsOf(statistics.data(), statistics.size()), ParticipantNews::kAnnouncement);
}

TEST(ParticipantNews, AGoodbyeCarriesAKeyOrADisposedStatus) {
  const Bytes key = Announcer(0x08);
  EXPECT_EQ(ParticipantNewsOf(key.data(), key.size()), ParticipantNews::kGoodbye);
  const Bytes disposed = Announcer(0x06, 0x01);
  EXPECT_EQ(ParticipantNewsOf(disposed.data(), disposed.size()), ParticipantNews::kGoodbye);
  const Bytes unregistered = Announcer(0x0a, 0x02);
  EXPECT_EQ(ParticipantNewsOf(unregistered.data(), unregistered.size()), ParticipantNews::kGoodbye);
  Bytes with_others = disposed;  // other submessages do not hide it
  Add(with_others, 0x07, Bytes(28, 0x00));
  EXPECT_EQ(ParticipantNewsOf(with_others.data(), with_others.size()), ParticipantNews::kGoodbye);
}

// A HEARTBEAT body: readerId, writerId, first and last SN, count.
Bytes HeartbeatBody(const EntityId& writer) {
  Bytes b{0, 0, 0, 0};
  b.insert(b.end(), writer.begin(), writer.end());
  for (int i = 0; i < 20; ++i) b.push_back(0);
  return b;
}

TEST(ParticipantNews, HeartbeatsOfOneEndpointAnnouncerAlone) {
  const EntityId publications{0x00, 0x00, 0x03, 0xc2}, subscriptions{0x00, 0x00, 0x04, 0xc2};
  Bytes pub = Header();
  Add(pub, 0x0e, Bytes(12, 0x22));  // INFO_DST
  Add(pub, 0x07, HeartbeatBody(publications));
  EXPECT_EQ(ParticipantNewsOf(pub.data(), pub.size()), ParticipantNews::kPublicationsHeartbeat);
  Bytes sub = Header();
  Add(sub, 0x07, HeartbeatBody(subscriptions));
  Add(sub, 0x07, HeartbeatBody(subscriptions));
  EXPECT_EQ(ParticipantNewsOf(sub.data(), sub.size()), ParticipantNews::kSubscriptionsHeartbeat);
  Bytes both = pub;  // two announcers in one datagram: neither alone
  Add(both, 0x07, HeartbeatBody(subscriptions));
  EXPECT_EQ(ParticipantNewsOf(both.data(), both.size()), ParticipantNews::kNone);
  Bytes with_data = pub;  // a heartbeat riding with the announcements it covers
  Add(with_data, 0x15, DataBody(publications));
  EXPECT_EQ(ParticipantNewsOf(with_data.data(), with_data.size()), ParticipantNews::kNone);
  Bytes user = Header();
  Add(user, 0x07, HeartbeatBody(kState));
  EXPECT_EQ(ParticipantNewsOf(user.data(), user.size()), ParticipantNews::kNone);
}

TEST(ParticipantNews, AnythingElseIsNone) {
  Bytes user = Header();
  Add(user, 0x15, DataBody(kState));
  EXPECT_EQ(ParticipantNewsOf(user.data(), user.size()), ParticipantNews::kNone);
  Bytes mixed = Announcer(0x04);  // an announcement beside other DATA is not only an announcement
  Add(mixed, 0x15, DataBody(kState));
  EXPECT_EQ(ParticipantNewsOf(mixed.data(), mixed.size()), ParticipantNews::kNone);
  Bytes heartbeat = Header();
  Add(heartbeat, 0x07, Bytes(28, 0x00));
  EXPECT_EQ(ParticipantNewsOf(heartbeat.data(), heartbeat.size()), ParticipantNews::kNone);
  const Bytes cut = Announcer(0x08);
  EXPECT_EQ(ParticipantNewsOf(cut.data(), 30), ParticipantNews::kNone);  // the DATA cut short
  Bytes liar = Announcer(0x06, 0x01);  // a parameter past the end of its submessage
  liar[20 + 12 + 4 + 20 + 2] = 0xff;
  EXPECT_EQ(ParticipantNewsOf(liar.data(), liar.size()), ParticipantNews::kAnnouncement);
}

}  // namespace
}  // namespace dsr::test
