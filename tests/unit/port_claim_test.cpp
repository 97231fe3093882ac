// Participant-id blocks of the runs on one host: a run's processes share one, two runs never
// overlap, a claim ends with its last process, a port held by another program is skipped.
#include "dsr/dds/port_claim.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "temp_dir.hpp"

namespace dsr::test {
namespace {

using dds::PortClaim;

// Domains whose ports nothing else on the machine uses (62410 and up).
constexpr int kDomain = 220;

std::string MessageOf(const std::function<void()>& claim) {
  try {
    claim();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PortClaim, TheProcessesOfARunShareOneBlockAndAnotherRunGetsTheNext) {
  TempDir registry;
  PortClaim first(kDomain, "run-a", 28, -1, registry.path());
  PortClaim second(kDomain, "run-a", 28, -1, registry.path());  // another process of run-a
  EXPECT_EQ(first.first_id(), 0);
  EXPECT_EQ(second.first_id(), 0);
  EXPECT_EQ(second.file(), first.file());
  PortClaim other(kDomain, "run-b", 11, -1, registry.path());
  EXPECT_EQ(other.first_id(), 28);
  PortClaim third(kDomain, "run-c", 5, -1, registry.path());
  EXPECT_EQ(third.first_id(), 39);
}

TEST(PortClaim, RunsInNeighbouringDomainsDoNotOverlapEither) {
  TempDir registry;
  // 403 ids of domain 219 reach into the ports of domain 220's ids 0..277.
  PortClaim large(kDomain - 1, "large", 403, -1, registry.path());
  PortClaim small(kDomain, "small", 28, -1, registry.path());
  EXPECT_EQ(large.first_id(), 0);
  EXPECT_GE(PortClaim::PortOf(kDomain, small.first_id()), PortClaim::PortOf(kDomain - 1, 403));
}

TEST(PortClaim, AClaimEndsWithItsLastProcess) {
  TempDir registry;
  auto a1 = std::make_unique<PortClaim>(kDomain, "run-a", 28, -1, registry.path());
  auto a2 = std::make_unique<PortClaim>(kDomain, "run-a", 28, -1, registry.path());
  a1.reset();
  EXPECT_EQ(PortClaim(kDomain, "run-b", 28, -1, registry.path()).first_id(), 28) << "run-a still lives in a2";
  a2.reset();
  EXPECT_EQ(PortClaim(kDomain, "run-b", 28, -1, registry.path()).first_id(), 0);
  EXPECT_EQ(PortClaim(kDomain, "run-a", 11, -1, registry.path()).first_id(), 0) << "a new run-a, any size";
}

TEST(PortClaim, APortAnotherProgramHoldsIsSkipped) {
  TempDir registry;
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = htons(static_cast<std::uint16_t>(PortClaim::PortOf(kDomain, 3) + 1));  // id 3's user port
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  EXPECT_EQ(PortClaim(kDomain, "run-a", 10, -1, registry.path()).first_id(), 4);
  close(fd);
}

// The probe binds the participants' own address: a port held on another address of the host is
// no clash, since the run's sockets would not clash with it either.
TEST(PortClaim, OnlyPortsHeldOnTheRunsOwnAddressAreSkipped) {
  TempDir registry;
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  ASSERT_EQ(inet_pton(AF_INET, "127.0.0.2", &address.sin_addr), 1);
  address.sin_port = htons(static_cast<std::uint16_t>(PortClaim::PortOf(kDomain, 2)));  // id 2's metatraffic port
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  EXPECT_EQ(PortClaim(kDomain, "run-a", 10, -1, registry.path()).first_id(), 0) << "held on 127.0.0.2 only";
  EXPECT_EQ(PortClaim(kDomain, "run-b", 10, -1, registry.path(), "127.0.0.2").first_id(), 3);
  close(fd);
}

TEST(PortClaim, AnAddressThatIsNotIPv4IsRefusedNamingIt) {
  TempDir registry;
  EXPECT_EQ(MessageOf([&] { PortClaim(kDomain, "run-a", 10, -1, registry.path(), "localhost"); }),
            "port claim in " + registry.path() + ": not an IPv4 address to bind: localhost");
}

TEST(PortClaim, AFixedBlockOnAnotherRunsPortsIsRefusedNamingIt) {
  TempDir registry;
  PortClaim a(kDomain, "run-a", 28, -1, registry.path());
  EXPECT_EQ(MessageOf([&] { PortClaim(kDomain, "run-b", 28, 10, registry.path()); }),
            "UDP ports 62430..62485 are held by run run-a in domain 220 (UDP ports 62410..62465): give this run "
            "another --domain");
  EXPECT_EQ(PortClaim(kDomain, "run-b", 28, 28, registry.path()).first_id(), 28) << "just past run-a's";
}

TEST(PortClaim, AProcessOfTheRunWithAnotherSizeIsRefused) {
  TempDir registry;
  PortClaim a(kDomain, "run-a", 28, -1, registry.path());
  EXPECT_EQ(MessageOf([&] { PortClaim(kDomain, "run-a", 11, -1, registry.path()); }),
            "another process of run run-a in domain 220 holds participant ids 0..27: it runs a different scenario "
            "or placement");
}

TEST(PortClaim, NoPortsLeftIsOneClearError) {
  TempDir registry;
  EXPECT_EQ(MessageOf([&] { PortClaim(232, "huge", 2000, -1, registry.path()); }),
            "no UDP ports left for 2000 participants in domain 232: give this run a lower --domain, or end other "
            "runs");
}

}  // namespace
}  // namespace dsr::test
