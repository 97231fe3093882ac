// What the programs derive from their command line (node::NodeOptionsFrom) where a default
// depends on other options or on the network's size: the transports, the start barrier's wait,
// the silence that means lost; and the priority the source and the monitor take
// (node::HubNiceLevels).
#include "dsr/node/node_options.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/core/vector_scenario.hpp"

#include <gtest/gtest.h>

#include <sys/personality.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

using std::chrono::milliseconds;

// The process's name, as ps shows it.
std::string OwnName() {
  std::ifstream comm("/proc/self/comm");
  std::string name;
  std::getline(comm, name);
  return name;
}

// This test program run again by node::ShareCodeLayout (the tests below): before any test, it
// writes its layout, its name and whether the marker of a layout fixed by ShareCodeLayout is
// set, to the file the variable names.
[[maybe_unused]] const bool kReportedPersonality = [] {
  const char* report = std::getenv("DSR_TEST_REPORT_PERSONALITY");
  if (report == nullptr) return false;
  std::ofstream(report) << ((personality(0xffffffff) & ADDR_NO_RANDOMIZE) != 0 ? "fixed " : "random ") << OwnName()
                        << " " << (std::getenv("DSR_CODE_LAYOUT") != nullptr ? std::getenv("DSR_CODE_LAYOUT") : "unmarked");
  std::_Exit(0);
}();

std::unique_ptr<cli::CommandLine> Parsed(std::vector<std::string> args) {
  auto cli = std::make_unique<cli::CommandLine>("dsr-test", "the derived options under test");
  args.insert(args.begin(), "dsr-test");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  EXPECT_TRUE(cli->Parse(static_cast<int>(argv.size()), argv.data()));
  return cli;
}

// The files --secure DIR names for agent-1 (only their presence is checked before DDS starts).
class SecureDir {
 public:
  SecureDir() {
    for (const char* file : {"ca.cert.pem", "governance.smime", "agent-1/cert.pem", "agent-1/key.pem",
                             "agent-1/permissions.smime"}) {
      std::filesystem::create_directories(std::filesystem::path(dir_.File(file)).parent_path());
      dir_.Write(file, "");
    }
  }
  const std::string& path() const { return dir_.path(); }

 private:
  TempDir dir_;
};

TEST(NodeOptions, ASecureStartWaitsLongerForLargerNetworks) {
  SecureDir secure;
  // 15 ms x participants^2, never below the plain default of 30 s.
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({"--secure", secure.path()}), 102, "agent-1").ready_timeout,
            milliseconds(156060));
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({"--secure", secure.path()}), 27, "agent-1").ready_timeout,
            milliseconds(30000));
}

TEST(NodeOptions, AGivenReadyTimeoutIsKept) {
  SecureDir secure;
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({"--secure", secure.path(), "--ready-timeout", "20"}), 102, "agent-1")
                .ready_timeout,
            milliseconds(20000));
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({"--ready-timeout", "20"}), 402, "agent-1").ready_timeout,
            milliseconds(20000));
}

TEST(NodeOptions, LargeNetworksWaitLongerBeforeCallingAProcessLost) {
  EXPECT_DOUBLE_EQ(node::NodeOptionsFrom(*Parsed({}), 27, "agent-1").stream.liveliness_s, 0.8);
  EXPECT_DOUBLE_EQ(node::NodeOptionsFrom(*Parsed({}), 402, "agent-1").stream.liveliness_s, 4.02);
  EXPECT_DOUBLE_EQ(node::NodeOptionsFrom(*Parsed({"--liveliness", "0.5"}), 402, "agent-1").stream.liveliness_s, 0.5)
      << "a given value is kept";
}

TEST(NodeOptions, APlainStartWaitsLongerForLargeNetworksToo) {
  // 1.5 ms x participants^2, never below 30 s: grid:20x20's 402 processes wait 242 s.
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({}), 102, "agent-1").ready_timeout, milliseconds(30000));
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({}), 227, "agent-1").ready_timeout, milliseconds(77293));
  EXPECT_EQ(node::NodeOptionsFrom(*Parsed({}), 402, "agent-1").ready_timeout, milliseconds(242406));
}

TEST(NodeOptions, AdaptiveBetaRunsInLockstepAndInRealTime) {
  EXPECT_NO_THROW(node::NodeOptionsFrom(*Parsed({"--beta", "adaptive"}), 27, "agent-1"));
  EXPECT_TRUE(node::NodeOptionsFrom(*Parsed({"--beta", "adaptive", "--mode", "realtime"}), 27, "agent-1").realtime);
}

TEST(NodeOptions, TheDefaultTransportIsUdpWhateverTheDelivery) {
  using dds::Transport;
  auto transport = [](std::vector<std::string> args) {
    return node::NodeOptionsFrom(*Parsed(std::move(args)), 27, "agent-1").dds.transport;
  };
  EXPECT_EQ(transport({}), Transport::kUdp) << "data sharing carries the samples";
  EXPECT_EQ(transport({"--delivery", "transport"}), Transport::kUdp);
  EXPECT_EQ(transport({"--interop"}), Transport::kUdp) << "--interop delivers by the transport, over UDP";
  EXPECT_EQ(transport({"--impair", "loss=0.1"}), Transport::kUdp);
  EXPECT_EQ(transport({"--on-fault", "wait"}), Transport::kUdp);
  EXPECT_EQ(transport({"--transport", "shm+udp"}), Transport::kShmUdp) << "a given transport is kept";
  EXPECT_EQ(transport({"--transport", "auto", "--delivery", "transport"}), Transport::kUdp);
  SecureDir secure;
  EXPECT_EQ(transport({"--secure", secure.path()}), Transport::kUdp);
}

// The source and the monitor serve every agent: their weight grows with n, 1.25 times a level.
TEST(HubPriority, GrowsWithTheLogarithmOfTheAgentsServed) {
  EXPECT_EQ(node::HubNiceLevels(9), 0) << "a small network needs no priority";
  EXPECT_EQ(node::HubNiceLevels(25), 2);
  EXPECT_EQ(node::HubNiceLevels(100), 8);
  EXPECT_EQ(node::HubNiceLevels(400), 14);
  EXPECT_EQ(node::HubNiceLevels(100000), 20) << "nice goes no further than -20";
  for (int n = 2; n < 1000; ++n) EXPECT_LE(node::HubNiceLevels(n), node::HubNiceLevels(n + 1)) << n;
}

// A placement over several hosts: UDP and transport delivery, which reach other hosts; on one
// address the defaults of one host stay.
TEST(NodeOptions, APlacementOverSeveralHostsSendsTheSamplesByUdp) {
  TempDir dir;
  const std::string two = dir.Write("two.txt", "10.0.0.1 source monitor 1-2\n10.0.0.2 3-4\n");
  const node::NodeOptions spread = node::NodeOptionsFrom(*Parsed({"--placement", two}), 6, "agent-1");
  EXPECT_EQ(spread.dds.transport, dds::Transport::kUdp);
  EXPECT_FALSE(spread.stream.data_sharing);
  ASSERT_EQ(spread.dds.placement.address_of.size(), 7u);
  EXPECT_EQ(spread.dds.placement.address_of[3], "10.0.0.2");
  const std::string one = dir.Write("one.txt", "127.0.0.1 source monitor 1-4\n");
  const node::NodeOptions here = node::NodeOptionsFrom(*Parsed({"--placement", one}), 6, "agent-1");
  EXPECT_TRUE(here.stream.data_sharing);
  EXPECT_FALSE(here.dds.placement.SpansHosts());
}

// The start stall: ten livelinesses, at least 30 s; none with an explicit --ready-timeout.
TEST(NodeOptions, TheStartStallGrowsWithTheLivelinessUnlessTheReadyTimeoutIsGiven) {
  EXPECT_EQ(node::TimingOf(node::NodeOptionsFrom(*Parsed({}), 27, "agent-1")).start_stall, std::chrono::seconds(30));
  EXPECT_EQ(node::TimingOf(node::NodeOptionsFrom(*Parsed({}), 1002, "agent-1")).start_stall,
            std::chrono::milliseconds(100200));  // liveliness 10.02 s
  EXPECT_EQ(node::TimingOf(node::NodeOptionsFrom(*Parsed({"--ready-timeout", "60"}), 27, "agent-1")).start_stall,
            protocol::Duration::zero());
}


// A distributed vector run runs lockstep or real time, not --on-fault wait yet; its fingerprint
// holds D and every component.
TEST(VectorRunOptions, RealTimeIsAcceptedAndWaitingOnFaultsRefusedWithDimTwo) {
  EXPECT_TRUE(node::NodeOptionsFrom(*Parsed({"--dim", "2", "--zd", "0.02,0", "--mode", "realtime"}), 11, "agent-1")
                  .realtime);
  EXPECT_TRUE(node::NodeOptionsFrom(*Parsed({"--dim", "3", "--zd", "0.02,0,0.01", "--mode", "realtime"}), 11, "agent-1")
                  .realtime);
  try {
    node::NodeOptionsFrom(*Parsed({"--dim", "3", "--zd", "0.02,0,0", "--on-fault", "wait"}), 11, "agent-1");
    ADD_FAILURE() << "--dim 3 --on-fault wait accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--dim 3: --on-fault wait (custody, --resume) runs --dim 1");
  }
  EXPECT_NO_THROW(node::NodeOptionsFrom(*Parsed({"--dim", "2", "--zd", "0.02,0", "--delay-steps", "1", "--beta", "0.3"}),
                                        11, "agent-1"));
}

TEST(VectorRunOptions, TheFingerprintTellsTheComponentsApart) {
  auto vector_of = [](std::vector<std::string> args) {
    return VectorScenario::Build(Parsed(std::move(args))->scenario());
  };
  const auto options = node::NodeOptionsFrom(*Parsed({}), 11, "agent-1");
  const VectorScenario planar = vector_of({"--dim", "2", "--zd", "0.02,0.01"});
  const VectorScenario other_y = vector_of({"--dim", "2", "--zd", "0.02,-0.01"});
  const VectorScenario spatial = vector_of({"--dim", "3", "--zd", "0.02,0.01,0"});
  const Scenario& x = planar.shared();
  const std::uint64_t scalar = node::RunFingerprint(x, options);
  EXPECT_EQ(scalar, node::RunFingerprint(x, options, std::nullopt)) << "a scalar run's fingerprint changed";
  EXPECT_NE(node::RunFingerprint(x, options, planar), scalar);
  EXPECT_NE(node::RunFingerprint(x, options, planar), node::RunFingerprint(other_y.shared(), options, other_y));
  EXPECT_NE(node::RunFingerprint(x, options, planar), node::RunFingerprint(spatial.shared(), options, spatial));
}

TEST(NodeOptions, TheCodeLayoutIsSharedUnlessTheRunIsSecure) {
  SecureDir secure;
  EXPECT_TRUE(node::SharedCodeLayout(Parsed({})->run()));
  EXPECT_FALSE(node::SharedCodeLayout(Parsed({"--secure", secure.path()})->run()))
      << "a secure run keeps the hardening";
  EXPECT_TRUE(node::SharedCodeLayout(Parsed({"--secure", secure.path(), "--code-layout", "shared"})->run()));
  EXPECT_FALSE(node::SharedCodeLayout(Parsed({"--code-layout", "random"})->run()));
}

// In a child with layout `fixed` and ShareCodeLayout's marker `marker` (nullptr: none), `call`
// with the argv {"dsr-test"}: what the test program, run again, reported ("" if it was not run
// again), and the child's exit status (3: not run again).
std::pair<std::string, int> InAChild(bool fixed, const char* marker, const std::function<void(char**)>& call) {
  TempDir dir;
  const std::string report = dir.File("personality");
  const pid_t child = fork();
  if (child == 0) {
    setenv("DSR_TEST_REPORT_PERSONALITY", report.c_str(), 1);
    const auto persona = static_cast<unsigned long>(personality(0xffffffff));
    personality(fixed ? persona | ADDR_NO_RANDOMIZE : persona & ~static_cast<unsigned long>(ADDR_NO_RANDOMIZE));
    if (marker != nullptr) setenv("DSR_CODE_LAYOUT", marker, 1);
    else unsetenv("DSR_CODE_LAYOUT");
    std::string name = "dsr-test";
    char* argv[] = {name.data(), nullptr};
    call(argv);
    std::_Exit(3);
  }
  int status = 0;
  EXPECT_EQ(waitpid(child, &status, 0), child);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return {code == 0 ? ReadFile(report) : "", code};
}

// The same with ShareCodeLayout(`shared`), the marker "fixed" when `marked`.
std::pair<std::string, int> ShareInAChild(bool fixed, bool marked, bool shared) {
  return InAChild(fixed, marked ? "fixed" : nullptr,
                  [shared](char** argv) { node::ShareCodeLayout("dsr-test", shared, argv); });
}

// The program runs again, in the same process, under its own name, without address-space
// randomization, marked as fixed by ShareCodeLayout.
TEST(NodeOptions, ASharedCodeLayoutRunsTheProgramAgainWithoutRandomization) {
  EXPECT_EQ(ShareInAChild(false, false, true), std::make_pair("fixed " + OwnName() + " fixed", 0));
}

// --code-layout random (or --secure) where the early guess had fixed it: run again randomized.
TEST(NodeOptions, ALayoutItFixedIsRandomizedAgainWhenTheOptionsSayRandom) {
  EXPECT_EQ(ShareInAChild(true, true, false), std::make_pair("random " + OwnName() + " random", 0));
}

TEST(NodeOptions, ALayoutAlreadyAsAskedOrFixedByTheUserGoesOn) {
  EXPECT_EQ(ShareInAChild(false, false, false).second, 3) << "random already";
  EXPECT_EQ(ShareInAChild(true, true, true).second, 3) << "fixed already";
  EXPECT_EQ(ShareInAChild(true, false, false).second, 3) << "a user's setarch -R is kept";
}

// The options said random where the command line alone looked shared (an abbreviated
// --code-layout or --secure): run again randomized, main must not guess shared again.
TEST(NodeOptions, NoGuessAfterTheRandomizationWasGivenBack) {
  const auto early = [](char** argv) { node::ShareCodeLayoutEarly("dsr-test", argv); };
  EXPECT_EQ(InAChild(false, "random", early).second, 3) << "run again";
}

// What main can tell from the command line alone, before parsing: the common case runs once.
TEST(NodeOptions, TheCommandLineAloneAsksTheSharedLayoutUnlessItSaysOtherwise) {
  const auto asks = [](std::vector<std::string> args) {
    args.insert(args.begin(), "dsr-agent");
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    return node::ArgumentsAskSharedLayout(argv.data());
  };
  EXPECT_TRUE(asks({"--id", "3", "--graph", "grid:20x20"}));
  EXPECT_TRUE(asks({"--code-layout", "shared", "--secure", "certs"}));
  EXPECT_FALSE(asks({"--code-layout", "random"}));
  EXPECT_FALSE(asks({"--code-layout=random"}));
  EXPECT_FALSE(asks({"--secure", "certs"}));
  EXPECT_FALSE(asks({"--secure=certs"}));
  EXPECT_FALSE(asks({"--config", "run.ini"})) << "the file may say otherwise: decided after parsing";
  EXPECT_FALSE(asks({"--help"}));
}

}  // namespace
}  // namespace dsr::test
