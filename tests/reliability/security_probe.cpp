// dsr-security-probe (test only): a participant that tries what DDS Security must stop, and a
// generic wire probe. It joins a run's domain with the certificate it is given (or none), opens
// the topics it is told to, and until SIGTERM writes forged agent states and counts what it
// receives. With --inject state/J it reads agent J's real states and writes, one every 2 ms,
// samples every agent must recognise as bad and drop: non-finite values, past and negative
// steps, steps far ahead or past any run's end, exact repeats, another run's id, and another
// agent's id on J's topic. On SIGTERM it prints "probe: matched N, samples M, injected I" and
// exits 0; an endpoint the permissions refuse ends it at once with the programs' one-line error
// and status 2.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "dsr/cli/option_table.hpp"
#include "dsr/cli/options.hpp"
#include "dsr/dds/endpoints.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr/node/watchdog.hpp"
#include "dsr_messagesPubSubTypes.h"
#include "dsr/dds/qos.hpp"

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
std::uint32_t AgentOf(const std::string& suffix, const std::string& option = "--write") {
  if (suffix.rfind("state/", 0) != 0) throw std::invalid_argument(option + " " + suffix + ": expected state/J");
  return static_cast<std::uint32_t>(std::stoul(suffix.substr(6)));
}

// Whose real states an --inject topic carries: agent J's on state/J, any in-neighbour's (0) on
// agent J's inbox, inbox/J (--topics per-receiver).
std::uint32_t FollowedOn(const std::string& suffix) {
  if (suffix.rfind("inbox/", 0) == 0 && suffix.size() > 6 && std::isdigit(static_cast<unsigned char>(suffix[6])))
    return 0;
  return AgentOf(suffix, "--inject");
}

// The DDS topic and partitions of an --inject topic: inbox/J is agent J's partition of the one
// inbox topic (dds::InboxPartition), state/J a topic of its own.
std::string TopicOf(const std::string& suffix) { return FollowedOn(suffix) == 0 ? dsr::dds::kInboxTopic : suffix; }
std::vector<std::string> PartitionsOf(const std::string& suffix) {
  if (FollowedOn(suffix) != 0) return {};
  return {dsr::dds::InboxPartition(std::stoi(suffix.substr(6)))};
}

constexpr double kForged = 1.0e6;  // far from any agent's value: marks what the probe wrote

// Follows agent J's real states on state/J and writes bad variants of the latest one.
class Injector {
 public:
  Injector(Participant& participant, const std::string& suffix, std::uint32_t claimed_sender,
           const dsr::dds::StreamQos& stream)
      : agent_(FollowedOn(suffix)),
        claimed_sender_(claimed_sender),
        run_hash_(participant.run_hash()),
        writer_(participant, TopicOf(suffix), dsr::dds::StreamWriterQos(stream), PartitionsOf(suffix)),
        reader_(participant, TopicOf(suffix), dsr::dds::StreamReaderQos(stream),
                [this](const dsr_msgs::AgentState& s) { OnState(s); }, {}, PartitionsOf(suffix)) {}

  /// Writes the next bad sample, if a real state has been seen yet.
  void InjectOne() {
    dsr_msgs::AgentState s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!latest_) return;
      s = *latest_;
    }
    const std::int64_t k = s.step();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const long round = count_ / 8;
    switch (count_ % 8) {
      case 0:  // NaN for the very step the listeners may be waiting for
        s.z(nan);
        s.z_prev(nan);
        break;
      case 1:  // infinities for the next step
        s.step(k + 1);
        s.z(round % 2 ? inf : -inf);
        s.z_prev(inf);
        break;
      case 2:  // a step every listener has consumed (J's step k needs their step k - 1)
        if (k < 3) return;
        s.step(k - 2 - round % 2);
        s.z(kForged);
        s.z_prev(kForged);
        break;
      case 3:  // negative steps (never -1: that one says "I am leaving")
        s.step(round % 2 ? -7 : std::numeric_limits<std::int64_t>::min());
        s.z(kForged);
        break;
      case 4:  // far ahead, or past the end of any run
        s.step(round % 2 ? k + 1000 : std::numeric_limits<std::int64_t>::max());
        s.z(kForged);
        s.z_prev(kForged);
        break;
      case 5:  // the real sample again
        break;
      case 6:  // another run's id on this run's topic
        s.run_id(run_hash_ ^ 1);
        s.step(k + 1);
        s.z(kForged);
        s.z_prev(kForged);
        break;
      case 7:  // another agent's id: on J's topic, or (inbox) an agent that is no in-neighbour
        s.agent(claimed_sender_);
        s.step(k + 1);
        s.z(kForged);
        s.z_prev(kForged);
        break;
    }
    ++count_;
    writer_.Write(s);
    ++injected_;
  }
  int matched() const { return writer_.matched() + reader_.matched(); }
  long injected() const { return injected_; }

 private:
  void OnState(const dsr_msgs::AgentState& s) {
    // Our own writes come back through this participant: keep only J's real states.
    if (s.run_id() != run_hash_ || (agent_ != 0 && s.agent() != agent_) || s.step() < 0 || !std::isfinite(s.z()) ||
        s.z() == kForged)
      return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!latest_ || s.step() > latest_->step()) latest_ = s;
  }

  std::uint32_t agent_, claimed_sender_;
  std::uint64_t run_hash_;
  dsr::dds::Writer<dsr_msgs::AgentStatePubSubType> writer_;
  dsr::dds::Reader<dsr_msgs::AgentStatePubSubType> reader_;
  std::mutex mutex_;
  std::optional<dsr_msgs::AgentState> latest_;
  long count_ = 0, injected_ = 0;
};

int Run(int argc, char** argv) {
  // The probe's own options, one row each.
  static const dsr::cli::Text as_row{"as", std::string(""), "identity under --secure DIR (agent-I, source, monitor)"};
  static const dsr::cli::Maybe<std::string> write_row{"write", "state/J: write forged states of agent J on it"};
  static const dsr::cli::Words read_rows{"read", true, "topics to count samples on"};
  static const dsr::cli::Words inject{
      "inject", true,
      "state/J or inbox/J...: write bad variants of the real states on the topic (agent J's, or any in-neighbour's on J's inbox)"};
  static const dsr::cli::Number<std::uint32_t> claim{"claim", 0, "the agent id the wrong-sender variant names (0: J + 1)", {}};
  static const dsr::cli::Number<int> participant_id{
      "participant-id", -1, "its RTPS participant id (-1: Fast DDS picks the first free one, which may be a run's)", {}};
  dsr::cli::CommandLine cli("dsr-security-probe", "test-only intruder of a distributed run");
  as_row.Declare(cli.own());
  write_row.Declare(cli.own());
  read_rows.Declare(cli.own());
  inject.Declare(cli.own());
  claim.Declare(cli.own());
  participant_id.Declare(cli.own());
  if (!cli.Parse(argc, argv)) return 0;
  dsr::node::InstallStopHandlers();
  // 120 processes: it announces itself to every participant id of a run up to grid:10x10.
  const auto options = dsr::node::NodeOptionsFrom(cli, 120, as_row.From(cli));
  Participant participant(dsr::dds::WithParticipantId(options.dds, participant_id.From(cli)),
                          "dsr-security-probe");
  std::unique_ptr<dsr::dds::Writer<dsr_msgs::AgentStatePubSubType>> writer;
  dsr_msgs::AgentState forged;
  if (const std::optional<std::string> suffix = write_row.From(cli)) {
    forged.agent(AgentOf(*suffix));
    writer = std::make_unique<dsr::dds::Writer<dsr_msgs::AgentStatePubSubType>>(
        participant, *suffix, dsr::dds::StreamWriterQos(options.stream));
  }
  std::vector<std::unique_ptr<Tap>> taps;
  for (const std::string& suffix : read_rows.From(cli)) taps.push_back(MakeTap(participant, suffix, options.stream));
  std::vector<std::unique_ptr<Injector>> injectors;
  for (const std::string& suffix : inject.From(cli)) {
    const std::uint32_t named = claim.From(cli);
    injectors.push_back(std::make_unique<Injector>(participant, suffix,
                                                   named ? named : AgentOf(suffix, "--inject") + 1, options.stream));
  }
  participant.Enable();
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
    for (const auto& injector : injectors) injector->InjectOne();
    int matched = writer ? writer->matched() : 0;
    for (const auto& tap : taps) matched += tap->matched();
    for (const auto& injector : injectors) matched += injector->matched();
    most_matched = std::max(most_matched, matched);
    // The pace of the forgeries, not a synchronisation: SIGTERM ends the loop.
    participant.signal().WaitUntil([] { return dsr::node::StopRequested(); }, std::chrono::milliseconds(2));
  }
  long samples = 0;
  for (const auto& tap : taps) samples += tap->samples();
  long injected = 0;
  for (const auto& injector : injectors) injected += injector->injected();
  std::cout << "probe: matched " << most_matched << ", samples " << samples << ", injected " << injected
            << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-security-probe", [&] { return Run(argc, argv); });
}
