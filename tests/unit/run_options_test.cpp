// The distributed-run option table (cli::RunOptions()): each row declares its option, reads it
// back typed, refuses a bad value with the message the programs print, and owns its default.
#include "dsr/cli/run_options.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/node/node_options.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "expect_text.hpp"

namespace dsr::test {
namespace {

using cli::CommandLine;
using cli::RunOptions;

// The command line of a test program given `args`; none: every option has its default.
std::unique_ptr<CommandLine> Parsed(std::vector<std::string> args) {
  auto cli = std::make_unique<CommandLine>("dsr-test", "the option table under test");
  args.insert(args.begin(), "dsr-test");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  EXPECT_TRUE(cli->Parse(static_cast<int>(argv.size()), argv.data()));
  return cli;
}

std::unique_ptr<CommandLine> FromIni(const std::string& text) {
  auto cli = std::make_unique<CommandLine>("dsr-test", "the option table under test");
  cli->ParseConfig(text, "run.ini");
  return cli;
}

template <typename E>
struct ChoiceCase {
  const cli::Choice<E>& row;
  std::vector<std::pair<std::string, E>> words;  ///< every allowed word, in the message's order
  E fallback;
  std::string bad;
  std::string message;  ///< for `bad`, exactly
};

template <typename E>
void ExpectChoice(const ChoiceCase<E>& c) {
  const std::string option = std::string("--") + c.row.name;
  ASSERT_EQ(c.row.words.size(), c.words.size()) << option;
  for (const auto& [word, value] : c.words) {
    EXPECT_EQ(c.row.Parse(word), value) << option << " " << word;
    EXPECT_EQ(c.row.WordOf(value), word) << option;
    EXPECT_EQ(c.row.From(*Parsed({option, word})), value) << option << " " << word;
    EXPECT_EQ(c.row.From(*FromIni(std::string(c.row.name) + " = " + word + "\n")), value)
        << option << " " << word;
  }
  EXPECT_EQ(c.row.fallback, c.fallback) << option;
  EXPECT_EQ(c.row.From(*Parsed({})), c.fallback) << option;
  EXPECT_TRUE(Parsed({})->defaulted(c.row.name)) << option;
  EXPECT_EQ(InvalidArgumentMessage([&] { c.row.Parse(c.bad); }), c.message);
  EXPECT_EQ(InvalidArgumentMessage([&] { c.row.From(*Parsed({option, c.bad})); }), c.message);
}

TEST(RunOptions, Transport) {
  using dds::Transport;
  ExpectChoice<Transport>(
      {RunOptions().transport,
       {{"auto", Transport::kAuto},
        {"shm+udp", Transport::kShmUdp},
        {"shm", Transport::kShm},
        {"udp", Transport::kUdp}},
       Transport::kAuto,
       "tcp",
       "--transport: expected auto, shm+udp, shm or udp, got 'tcp'"});
}

TEST(RunOptions, Discovery) {
  using dds::Discovery;
  ExpectChoice<Discovery>({RunOptions().discovery,
                           {{"server", Discovery::kServer},
                            {"simple", Discovery::kSimple},
                            {"graph", Discovery::kGraph}},
                           Discovery::kGraph,
                           "multicast",
                           "--discovery: expected server, simple or graph, got 'multicast'"});
  EXPECT_EQ(RunOptions().discovery.fallback, dds::DdsOptions().discovery);
}

TEST(RunOptions, Topics) {
  using node::Topics;
  ExpectChoice<Topics>(
      {RunOptions().topics,
       {{"auto", Topics::kAuto}, {"per-receiver", Topics::kPerReceiver}, {"per-sender", Topics::kPerSender}},
       Topics::kAuto,
       "shared",
       "--topics: expected auto, per-receiver or per-sender, got 'shared'"});
}

TEST(RunOptions, Delivery) {
  using node::Delivery;
  ExpectChoice<Delivery>({RunOptions().delivery,
                          {{"data-sharing", Delivery::kDataSharing}, {"transport", Delivery::kTransport}},
                          Delivery::kDataSharing,
                          "zero-copy",
                          "--delivery: expected data-sharing or transport, got 'zero-copy'"});
  EXPECT_TRUE(dds::StreamQos().data_sharing);  // the DDS layer's own default, which the row takes
}

TEST(RunOptions, OnFault) {
  using node::OnFault;
  ExpectChoice<OnFault>({RunOptions().on_fault,
                         {{"stop", OnFault::kStop}, {"wait", OnFault::kWait}},
                         OnFault::kStop,
                         "retry",
                         "--on-fault: expected stop or wait, got 'retry'"});
}

TEST(RunOptions, Mode) {
  using node::Mode;
  ExpectChoice<Mode>({RunOptions().mode,
                      {{"lockstep", Mode::kLockstep}, {"realtime", Mode::kRealtime}},
                      Mode::kLockstep,
                      "async",
                      "--mode: expected lockstep or realtime, got 'async'"});
}

TEST(RunOptions, Scheduling) {
  using node::Scheduling;
  ExpectChoice<Scheduling>({RunOptions().scheduling,
                            {{"batch", Scheduling::kBatch}, {"normal", Scheduling::kNormal}},
                            Scheduling::kBatch,
                            "fifo",
                            "--scheduling: expected batch or normal, got 'fifo'"});
}

TEST(RunOptions, RtWrite) {
  using node::RtWrite;
  ExpectChoice<RtWrite>({RunOptions().rt_write,
                         {{"thread", RtWrite::kThread}, {"clock", RtWrite::kClock}},
                         RtWrite::kClock,
                         "later",
                         "--rt-write: expected thread or clock, got 'later'"});
}

TEST(RunOptions, AWordIsMatchedWhole) {  // no prefixes, no case folding, no spaces
  for (const char* word : {"", "Shm", "shm ", "sh", "shm+udp+"})
    EXPECT_EQ(InvalidArgumentMessage([&] { RunOptions().transport.Parse(word); }),
              "--transport: expected auto, shm+udp, shm or udp, got '" + std::string(word) + "'");
}

TEST(RunOptions, CpuAffinity) {
  using Kind = node::CpuAffinity::Kind;
  const cli::CpuList& row = RunOptions().cpu_affinity;
  EXPECT_EQ(row.From(*Parsed({}), 2).kind, Kind::kAuto);
  EXPECT_EQ(row.Parse("none", 2).kind, Kind::kNone);
  EXPECT_EQ(row.Parse("auto", 2).kind, Kind::kAuto);
  const node::CpuAffinity list = row.From(*Parsed({"--cpu-affinity", "1,0"}), 2);
  EXPECT_EQ(list.kind, Kind::kList);
  EXPECT_EQ(list.cpus, (std::vector<int>{1, 0}));
  EXPECT_EQ(list.text, "1,0");
  for (const char* bad : {"2", "-1", "0,,1", "a", "1x", "Auto"})
    EXPECT_EQ(InvalidArgumentMessage([&] { row.Parse(bad, 2); }),
              "--cpu-affinity: expected none, auto or CPUs in 0..1, got '" + std::string(bad) + "'");
  EXPECT_EQ(row.Parse("3", 4).cpus, std::vector<int>{3});
}

TEST(RunOptions, Numbers) {
  const cli::RunOptionTable& t = RunOptions();
  const auto defaults = Parsed({});
  EXPECT_EQ(t.rt_priority.From(*defaults), 20);
  EXPECT_EQ(t.discovery_port.From(*defaults), dds::DdsOptions().discovery_port);
  EXPECT_EQ(t.domain.From(*defaults), dds::DdsOptions().domain);
  EXPECT_EQ(t.rt_priority.From(*Parsed({"--rt-priority", "0"})), 0);
  EXPECT_EQ(t.rt_priority.From(*Parsed({"--rt-priority", "99"})), 99);
  EXPECT_EQ(InvalidArgumentMessage([&] {
              t.rt_priority.From(*Parsed({"--rt-priority", "100"}));
            }),
            "--rt-priority: expected 0..99, got 100");
  EXPECT_EQ(InvalidArgumentMessage([&] {
              t.rt_priority.From(*Parsed({"--rt-priority", "-1"}));
            }),
            "--rt-priority: expected 0..99, got -1");
  EXPECT_EQ(t.discovery_port.From(*Parsed({"--discovery-port", "65535"})), 65535);
  EXPECT_EQ(InvalidArgumentMessage([&] {
              t.discovery_port.From(*Parsed({"--discovery-port", "65536"}));
            }),
            "--discovery-port: expected 0..65535");
}

TEST(RunOptions, Seconds) {
  const cli::RunOptionTable& t = RunOptions();
  const auto defaults = Parsed({});
  EXPECT_EQ(t.timeout.From(*defaults), std::chrono::milliseconds(5000));
  EXPECT_EQ(t.ready_timeout.From(*defaults), std::chrono::milliseconds(30000));
  EXPECT_EQ(t.wait_timeout.From(*defaults), std::chrono::milliseconds(120000));
  EXPECT_EQ(t.liveliness.fallback, dds::StreamQos().liveliness_s);
  EXPECT_EQ(t.liveliness.From(*defaults), std::chrono::milliseconds(800));
  EXPECT_EQ(t.timeout.From(*Parsed({"--timeout", "86400"})), std::chrono::milliseconds(86400000));
  for (const char* bad : {"0", "-1", "86400.5", "nan"})
    EXPECT_EQ(InvalidArgumentMessage([&] {
                t.timeout.From(*Parsed({"--timeout", bad}));
              }),
              "--timeout: must be in (0, 86400] seconds")
        << bad;
}

TEST(RunOptions, TextAndFlags) {
  const cli::RunOptionTable& t = RunOptions();
  const auto defaults = Parsed({});
  EXPECT_EQ(t.run_id.From(*defaults), dds::DdsOptions().run_id);
  EXPECT_EQ(t.dds_profile.From(*defaults), "");
  EXPECT_EQ(t.secure.From(*defaults), "");
  EXPECT_FALSE(t.reliable.From(*defaults));
  EXPECT_FALSE(t.no_monitor.From(*defaults));
  EXPECT_FALSE(t.require_monitor.From(*defaults));
  const auto given = Parsed({"--run-id", "r1", "--dds-profile", "p.xml", "--reliable", "--no-monitor"});
  EXPECT_EQ(t.run_id.From(*given), "r1");
  EXPECT_EQ(t.dds_profile.From(*given), "p.xml");
  EXPECT_TRUE(t.reliable.From(*given));
  EXPECT_TRUE(t.no_monitor.From(*given));
  EXPECT_FALSE(t.interop.From(*defaults));
  EXPECT_FALSE(t.ros2_names.From(*defaults));
  const auto foreign = Parsed({"--interop", "--ros2-names"});
  EXPECT_TRUE(t.interop.From(*foreign));
  EXPECT_TRUE(t.ros2_names.From(*foreign));
  EXPECT_TRUE(t.interop.From(*FromIni("interop = true\n")));
}

// Per receiver, every state on one inbox topic: an agent's inbox is its partition, the source's
// "source"; messages name a topic with its partitions.
TEST(TopicNames, TheInboxPartitions) {
  EXPECT_EQ(dds::InboxPartition(12), "agent-12");
  EXPECT_EQ(dds::InboxPartition(0), "source");
  EXPECT_EQ(dds::Described("inbox", {"agent-2", "agent-4"}), "inbox in agent-2, agent-4");
  EXPECT_EQ(dds::Described("state/5", {}), "state/5");
}

// The topic names of a run (dds/names.hpp): ours, what every DDS accepts, and ROS 2's.
TEST(TopicNames, OursPortableAndRos2) {
  using dds::Naming;
  using dds::TopicName;
  EXPECT_EQ(TopicName("run-1.a", "state/5", Naming::kFastDds), "dsr/run-1.a/state/5");
  EXPECT_EQ(TopicName("run-1.a", "state/5", Naming::kPortable), "dsr/run_1_a/state/5");
  EXPECT_EQ(TopicName("run-1.a", "state/5", Naming::kRos2), "rt/dsr/run_1_a/state/agent_5");
  EXPECT_EQ(TopicName("dsr", "state/12/x", Naming::kRos2), "rt/dsr/dsr/state/agent_12/x");
  EXPECT_EQ(TopicName("dsr", dds::kInboxTopic, Naming::kRos2), "rt/dsr/dsr/inbox");
  EXPECT_EQ(TopicName("dsr", "control/up", Naming::kRos2), "rt/dsr/dsr/control/up");
  EXPECT_EQ(TopicName("dsr", "source", Naming::kRos2), "rt/dsr/dsr/source");
  EXPECT_EQ(dds::Ros2TypeName("dsr_msgs::AgentState"), "dsr_msgs::msg::dds_::AgentState_");
  EXPECT_EQ(dds::Ros2RunToken("run_2026-12-17"), "run_2026_12_17");
  EXPECT_EQ(InvalidArgumentMessage([] { dds::Ros2RunToken("2026-12-17"); }),
            "--run-id 2026-12-17: with --ros2-names its ROS 2 name '2026_12_17' starts with a digit, which ROS 2 "
            "names may not; start it with a letter and use single '-', '.' or '_'");
  EXPECT_EQ(InvalidArgumentMessage([] { dds::Ros2RunToken("a-_b"); }),
            "--run-id a-_b: with --ros2-names its ROS 2 name 'a__b' has two underscores in a row, which ROS 2 "
            "names may not; start it with a letter and use single '-', '.' or '_'");
  dds::DdsOptions options;
  EXPECT_EQ(dds::NamingOf(options), Naming::kFastDds);
  options.portable_names = true;
  EXPECT_EQ(dds::NamingOf(options), Naming::kPortable);
  options.ros2_names = true;
  EXPECT_EQ(dds::NamingOf(options), Naming::kRos2);
}

TEST(RunOptions, Impair) {
  const cli::ImpairSpec& row = RunOptions().impair;
  EXPECT_FALSE(row.From(*Parsed({})).has_value());
  const auto given = row.From(*Parsed({"--impair", "loss=0.2,delay=6,jitter=1,seed=3"}));
  ASSERT_TRUE(given.has_value());
  EXPECT_EQ(given->loss, 0.2);
  EXPECT_EQ(given->delay_ms, 6.0);
  EXPECT_EQ(given->jitter_ms, 1.0);
  EXPECT_EQ(given->seed, 3u);
  EXPECT_EQ(row.From(*FromIni("impair = delay=6\n"))->delay_ms, 6.0);
  EXPECT_EQ(InvalidArgumentMessage([&] { row.From(*Parsed({"--impair", "loss=2"})); }),
            "--impair: loss=2: expected a probability in [0, 1]");
  EXPECT_EQ(InvalidArgumentMessage([&] { row.From(*Parsed({"--impair", "drop=1"})); }),
            "--impair: unknown key 'drop' (keys: loss, delay, jitter, seed)");
}

// --help shows each choice's default as the table spells it.
TEST(RunOptions, HelpShowsTheTablesDefaults) {
  ::testing::internal::CaptureStdout();
  CommandLine cli("dsr-test", "the option table under test");
  std::string help_flag = "--help";
  std::string program = "dsr-test";
  char* argv[] = {program.data(), help_flag.data()};
  EXPECT_FALSE(cli.Parse(2, argv));
  const std::string help = ::testing::internal::GetCapturedStdout();
  for (const char* shown :
       {"--transport arg (=auto)", "--discovery arg (=graph)", "--topics arg (=auto)",
        "--on-fault arg (=stop)", "--delivery arg (=data-sharing)", "--mode arg (=lockstep)",
        "--rt-write arg (=clock)", "--scheduling arg (=batch)", "--cpu-affinity arg (=auto)",
        "--rt-priority arg (=20)", "--timeout arg (=5)", "--run-id arg (=dsr)"})
    EXPECT_TRUE(Contains(help, shown));
}

}  // namespace
}  // namespace dsr::test
