// dsr-security-probe (test only): a participant that tries what DDS Security must stop. It joins
// a run's domain with the certificate it is given (or none), opens the topics it is told to, and
// until SIGTERM writes forged agent states and counts what it receives. On SIGTERM it prints
// "probe: matched N, samples M" and exits 0; an endpoint the permissions refuse ends it at once
// with the programs' one-line error and status 2.
#include <algorithm>
#include <atomic>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/dds/endpoints.hpp"
#include "dsr/node/common.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace {

using dsr::dds::Participant;

// Counts the samples of one topic, whatever its type.
class Tap {
 public:
  virtual ~Tap() = default;
  virtual int matched() const = 0;
  long samples() const { return samples_.load(); }

 protected:
  std::atomic<long> samples_{0};
};

template <typename PubSubType>
class TypedTap : public Tap {
 public:
  // Best-effort and volatile: such a reader matches every writer of the topic, whatever its QoS.
  TypedTap(Participant& participant, const std::string& suffix, const dsr::dds::StreamQos& stream)
      : reader_(participant, suffix, dsr::dds::StreamReaderQos(stream),
                [this](const typename PubSubType::type&) { ++samples_; }) {}
  int matched() const override { return reader_.matched(); }

 private:
  dsr::dds::Reader<PubSubType> reader_;
};

std::unique_ptr<Tap> MakeTap(Participant& participant, const std::string& suffix,
                             const dsr::dds::StreamQos& stream) {
  if (suffix.rfind("state/", 0) == 0)
    return std::make_unique<TypedTap<dsr_msgs::AgentStatePubSubType>>(participant, suffix, stream);
  if (suffix == "source")
    return std::make_unique<TypedTap<dsr_msgs::SourceValuePubSubType>>(participant, suffix, stream);
  if (suffix == "record")
    return std::make_unique<TypedTap<dsr_msgs::RecordPubSubType>>(participant, suffix, stream);
  if (suffix == "control/up" || suffix == "control/down")
    return std::make_unique<TypedTap<dsr_msgs::ControlPubSubType>>(participant, suffix, stream);
  throw std::invalid_argument("--read " + suffix + ": expected state/J, source, record or control/up|down");
}

// The agent id a state topic belongs to: "state/5" -> 5.
std::uint32_t AgentOf(const std::string& suffix) {
  if (suffix.rfind("state/", 0) != 0) throw std::invalid_argument("--write " + suffix + ": expected state/J");
  return static_cast<std::uint32_t>(std::stoul(suffix.substr(6)));
}

int Run(int argc, char** argv) {
  namespace po = dsr::cli::po;
  dsr::cli::CommandLine cli("dsr-security-probe", "test-only intruder of a distributed run");
  // clang-format off
  cli.own().add_options()
    ("as", po::value<std::string>()->default_value(""), "identity under --secure DIR (agent-I, source, monitor)")
    ("write", po::value<std::string>(), "state/J: write forged states of agent J on it")
    ("read", po::value<std::vector<std::string>>()->multitoken(), "topics to count samples on");
  // clang-format on
  if (!cli.Parse(argc, argv)) return 0;
  dsr::node::InstallStopHandlers();
  const auto options = dsr::node::NodeOptionsFrom(cli, 16, cli.get<std::string>("as"));
  Participant participant(options.dds, "dsr-security-probe");
  std::unique_ptr<dsr::dds::Writer<dsr_msgs::AgentStatePubSubType>> writer;
  dsr_msgs::AgentState forged;
  if (cli.has("write")) {
    const std::string suffix = cli.get<std::string>("write");
    forged.agent(AgentOf(suffix));
    writer = std::make_unique<dsr::dds::Writer<dsr_msgs::AgentStatePubSubType>>(
        participant, suffix, dsr::dds::StreamWriterQos(options.stream));
  }
  std::vector<std::unique_ptr<Tap>> taps;
  if (cli.has("read"))
    for (const std::string& suffix : cli.get<std::vector<std::string>>("read"))
      taps.push_back(MakeTap(participant, suffix, options.stream));
  std::cout << "probe: ready" << std::endl;

  // Samples that look real: this run's id, a plausible step, a value far from any agent's.
  forged.run_id(participant.run_hash());
  forged.z(1.0e6);
  // The most endpoints matched at any one time: the run's own processes leave before SIGTERM.
  int most_matched = 0;
  for (std::int64_t step = 0; !dsr::node::StopRequested(); ++step) {
    if (writer) {
      forged.step(step % 1000);
      writer->Write(forged);
    }
    int matched = writer ? writer->matched() : 0;
    for (const auto& tap : taps) matched += tap->matched();
    most_matched = std::max(most_matched, matched);
    // The pace of the forgeries, not a synchronisation: SIGTERM ends the loop.
    participant.signal().WaitUntil([] { return dsr::node::StopRequested(); }, std::chrono::milliseconds(2));
  }
  long samples = 0;
  for (const auto& tap : taps) samples += tap->samples();
  std::cout << "probe: matched " << most_matched << ", samples " << samples << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-security-probe", [&] { return Run(argc, argv); });
}
