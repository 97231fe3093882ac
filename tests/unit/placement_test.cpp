// The placement file of a run over several hosts: every participant gets its host's address, and
// a file that places someone twice, no one, or nowhere is refused naming its line.
#include "dsr/dds/placement.hpp"

#include "dsr/protocol/participant_ids.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>

namespace dsr::test {
namespace {

using dds::ParsePlacement;
using dds::Placement;

Placement Parse(const std::string& text, int agents) {
  std::istringstream in(text);
  return ParsePlacement(in, "hosts.txt", agents);
}

std::string RefusalOf(const std::string& text, int agents) {
  try {
    Parse(text, agents);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Placement, TheHubsFurtherParticipantsLiveWithTheirFirst) {
  Placement p = Parse("10.0.0.1 1-4\n10.0.0.2 source 5-8\n10.0.0.3 monitor 9\n", 9);
  const protocol::ParticipantLayout layout(9, 4);
  p.PlaceHubParticipants(layout);
  ASSERT_EQ(p.address_of.size(), static_cast<std::size_t>(layout.Count()));
  for (int block = 1; block < layout.blocks(); ++block) {
    EXPECT_EQ(p.address_of[static_cast<std::size_t>(layout.Source(block))], "10.0.0.2");
    EXPECT_EQ(p.address_of[static_cast<std::size_t>(layout.Monitor(false, block))], "10.0.0.3");
    EXPECT_EQ(p.address_of[static_cast<std::size_t>(layout.Monitor(true, block))], "10.0.0.3");
  }
}

TEST(Placement, EveryParticipantIdGetsTheAddressOfItsLine) {
  const Placement p = Parse("# two hosts\n10.0.0.1 source monitor 1-2\n\n10.0.0.2 3 4  # the rest\n", 4);
  ASSERT_EQ(p.address_of.size(), 7u);  // 0 .. n + 2
  EXPECT_EQ(p.address_of[0], "10.0.0.1");
  EXPECT_EQ(p.address_of[1], "10.0.0.1");
  EXPECT_EQ(p.address_of[2], "10.0.0.1");
  EXPECT_EQ(p.address_of[3], "10.0.0.2");
  EXPECT_EQ(p.address_of[4], "10.0.0.2");
  EXPECT_EQ(p.address_of[5], "10.0.0.1");  // the monitor
  EXPECT_EQ(p.address_of[6], "10.0.0.1");  // a monitor joining beside it
  EXPECT_TRUE(p.SpansHosts());
  EXPECT_EQ(p.Hosts(), (std::vector<std::string>{"10.0.0.1", "10.0.0.2"}));
}

TEST(Placement, OneAddressForEveryoneDoesNotSpanHosts) {
  const Placement p = Parse("127.0.0.1 source monitor 1-9\n", 9);
  EXPECT_FALSE(p.SpansHosts());
  EXPECT_FALSE(p.empty());
}

TEST(Placement, SomeoneLeftOutIsNamed) {
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 1-3\n", 4),
            "hosts.txt: agent 4 has no host (place every agent, the source and the monitor)");
  EXPECT_EQ(RefusalOf("10.0.0.1 1-4 monitor\n", 4),
            "hosts.txt: the source has no host (place every agent, the source and the monitor)");
  EXPECT_EQ(RefusalOf("10.0.0.1 1-4 source\n", 4),
            "hosts.txt: the monitor has no host (place every agent, the source and the monitor)");
}

TEST(Placement, SomeonePlacedTwiceNamesBothLines) {
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 1-3\n10.0.0.2 3-4\n", 4),
            "hosts.txt:2: agent 3 is already on 10.0.0.1 (line 1)");
  EXPECT_EQ(RefusalOf("10.0.0.1 source 1-4 source monitor\n", 4),
            "hosts.txt:1: the source is already on 10.0.0.1 (line 1)");
}

TEST(Placement, BadAddressesAndNamesNameTheirLine) {
  EXPECT_EQ(RefusalOf("source 1-4\n", 4), "hosts.txt:1: 'source': expected an IPv4 address, then who lives there");
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor\n10.0.0.300 1-4\n", 4),
            "hosts.txt:2: '10.0.0.300': expected an IPv4 address, then who lives there");
  EXPECT_EQ(RefusalOf("10.0.0.1\n", 4), "hosts.txt:1: 10.0.0.1: who lives there? (source, monitor, I, I-J)");
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor agents\n", 4),
            "hosts.txt:1: 'agents': expected source, monitor, an agent id I or a range I-J");
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 1-x\n", 4),
            "hosts.txt:1: '1-x': expected source, monitor, an agent id I or a range I-J");
}

TEST(Placement, AgentsOutsideTheGraphAreRefused) {
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 1-5\n", 4), "hosts.txt:1: '1-5': the agents are 1..4");
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 0-4\n", 4), "hosts.txt:1: '0-4': the agents are 1..4");
  EXPECT_EQ(RefusalOf("10.0.0.1 source monitor 4-1\n", 4), "hosts.txt:1: '4-1': the agents are 1..4");
}

TEST(Placement, AMissingFileIsNamed) {
  try {
    dds::ReadPlacement("/nonexistent/hosts.txt", 4);
    FAIL() << "read a missing file";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--placement /nonexistent/hosts.txt: cannot open it");
  }
}

TEST(Placement, WhoIsNamesEveryRole) {
  EXPECT_EQ(dds::WhoIs(0, 4), "the source");
  EXPECT_EQ(dds::WhoIs(3, 4), "agent 3");
  EXPECT_EQ(dds::WhoIs(5, 4), "the monitor");
  EXPECT_EQ(dds::WhoIs(6, 4), "the joining monitor");
}

}  // namespace
}  // namespace dsr::test
