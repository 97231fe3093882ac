#include "agent_node.hpp"

#include <iostream>

#include "dsr/core/number_format.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/dds/qos.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/watchdog.hpp"

namespace dsr {

namespace {

std::vector<int> NeighbourIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

// A vector run's components after x.
std::vector<Scenario> MoreComponents(const std::optional<VectorScenario>& vector) {
  if (!vector) return {};
  return std::vector<Scenario>(vector->components.begin() + 1, vector->components.end());
}

protocol::AgentConfig ConfigOf(const Scenario& scenario, int id, const node::NodeOptions& options,
                               const dds::Participant& participant, bool resume,
                               const std::optional<VectorScenario>& vector) {
  protocol::AgentConfig c = protocol::AgentConfig::For(scenario, id, MoreComponents(vector));
  static_cast<protocol::RunMode&>(c) = node::RunModeOf(options, participant.run_hash());
  c.run_id = participant.run_id();
  c.resume = resume;
  return c;
}

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
                     node::Clock::time_point created, bool resume,
                     const std::optional<VectorScenario>& vector)
    : options_(options),
      in_ids_(NeighbourIds(scenario.graph.row(id))),
      created_(created),
      participant_(dds::WithPeers(dds::WithParticipantId(options.dds, protocol::AgentParticipant(id)),
                                   dds::LayoutOf(options.dds, scenario.graph.size()).AgentPeers(scenario.graph, id)),
                   "dsr-agent-" + std::to_string(id)),
      config_(ConfigOf(scenario, id, options, participant_, resume, vector)),
      name_("agent " + std::to_string(id)),
      control_(participant_, dds::Role::kAgent, static_cast<std::uint32_t>(id),
               node::RunFingerprint(scenario, options, vector), false),
      host_(Machine(config_, created), AgentEffects{},
            options.realtime, participant_.signal()) {
  CreateStreams(scenario);
  if (resume) {
    custody_reader_ = std::make_unique<dds::Reader<dsr_msgs::CustodyPubSubType>>(
        participant_, "custody", dds::ControlReaderQos(), [this](const dsr_msgs::Custody& c) {
          host_.Locked([&](Machine& m, AgentEffects&) { m.OnCustody(node::FromDds(c)); });
          host_.signal().Notify();
        });
    control_.ResumeAs();
  }
  participant_.Enable();
}

AgentNode::~AgentNode() {
  // The readers' callbacks use the host: stop them before it goes.
  neighbour_readers_.clear();
  source_reader_.reset();
  custody_reader_.reset();
  beat_reader_.reset();
}

void AgentNode::CreateStreams(const Scenario& scenario) {
  const int id = config_.id;
  if (options_.per_receiver) {
    std::vector<std::string> listeners;
    for (int listener : scenario.graph.Listeners(id)) listeners.push_back(dds::InboxPartition(listener));
    if (config_.pinned()) listeners.push_back(dds::InboxPartition(0));
    state_writer_ = std::make_unique<AgentStateWriter>(participant_, dds::kInboxTopic,
                                                       dds::StreamWriterQos(options_.stream), listeners);
  } else {
    state_writer_ = std::make_unique<AgentStateWriter>(participant_, "state/" + std::to_string(id),
                                                       dds::StreamWriterQos(options_.stream));
  }
  if (options_.expect_monitor) {
    record_writer_ = std::make_unique<AgentRecordWriter>(participant_, "record", dds::RecordWriterQos());
    CreateWatchReaders();
  }
  host_.Locked([this](Machine&, AgentEffects& e) {
    e.state = state_writer_.get();
    e.record = record_writer_.get();
  });
  CreateNeighbourReaders();
  if (config_.pinned())
    source_reader_ = std::make_unique<dds::Reader<dsr_msgs::SourceValuePubSubType>>(
        participant_, "source", dds::StreamReaderQos(options_.stream),
        [this](const dsr_msgs::SourceValue& s) { host_.Post({0, 0, {}, s}); },
        [this](int remaining) {
          if (remaining == 0) host_.Locked([](Machine& m, AgentEffects&) { m.OnSourceWritersGone(); });
        });
  if (options_.realtime && options_.expect_monitor)
    report_writer_ = std::make_unique<dds::Writer<dsr_msgs::AgentReportPubSubType>>(participant_, "report",
                                                                                   dds::ControlWriterQos());
}

void AgentNode::CreateWatchReaders() {
  const std::uint64_t run = participant_.run_hash();
  beat_reader_ = std::make_unique<dds::Reader<dsr_msgs::MonitorBeatPubSubType>>(
      participant_, "monitor", dds::BeatReaderQos(),
      [this, run](const dsr_msgs::MonitorBeat& beat) {
        if (beat.run_id() != run) return;
        // Noted without the host's lock, which the stepping threads hold: the machine hears of
        // it at its next look (every 20 ms; the clock's every 10 ms), woken only by a goodbye.
        if (!beat.leaving()) return last_beat_.Note(node::Clock::now());
        beat_leaving_.Note(true);
        host_.signal().Notify();
      },
      [this](int writers_left) {
        if (writers_left > 0) return;  // another monitor still beats
        host_.Locked([](Machine& m, AgentEffects&) { m.OnMonitorWritersGone(); });
        host_.signal().Notify();
      });
}

void AgentNode::CreateNeighbourReaders() {
  const int id = config_.id;
  if (options_.per_receiver) {
    // One reader for all in-neighbours: one receive thread takes a step's samples in a burst,
    // where a reader per neighbour woke one thread per sample. A neighbour leaving is then not
    // told apart by its writer going: its silence or its "leaving" sample names it.
    if (!in_ids_.empty())
      neighbour_readers_.push_back(std::make_unique<StateReader>(
          participant_, dds::kInboxTopic, dds::StreamReaderQos(options_.stream),
          [this](const dsr_msgs::AgentState& s) {
            host_.Post({static_cast<int>(s.agent()), AgentMail::kInbox, s, {}});
          },
          StateReader::LeftCallback{}, std::vector<std::string>{dds::InboxPartition(id)}));
    return;
  }
  for (size_t lane = 0; lane < in_ids_.size(); ++lane)
    neighbour_readers_.push_back(std::make_unique<StateReader>(
        participant_, "state/" + std::to_string(in_ids_[lane]), dds::StreamReaderQos(options_.stream),
        [this, from = in_ids_[lane], lane](const dsr_msgs::AgentState& s) { host_.Post({from, lane, s, {}}); },
        [this, from = in_ids_[lane]](int remaining) {
          // Another writer on its topic going (a refused duplicate, a probe) is no loss.
          if (remaining == 0)
            host_.Locked([from](Machine& m, AgentEffects&) { m.OnNeighbourWritersGone(from); });
        }));
}

void AgentEffects::Feed(protocol::AgentMachine& machine, node::Clock::time_point now, const AgentMail& mail) {
  if (mail.from == 0)
    machine.OnSource(now, node::FromDds(mail.source));
  else if (mail.lane == AgentMail::kInbox)
    machine.OnInbox(now, node::FromDds(mail.state));
  else
    machine.OnState(now, mail.from, mail.lane, node::FromDds(mail.state));
}

void AgentEffects::Apply(protocol::AgentOutbox& out) {
  for (const protocol::LogLine& line : out.log) node::Print(line);
  for (const protocol::StateMsg& s : out.states) {
    if (!state) break;  // left the run
    node::ToDds(s, state_out);
    state->Write(state_out);
  }
  for (const protocol::RecordMsg& r : out.records) {
    node::ToDds(r, record_out);
    if (record_thread)
      record_thread->Post(record_out);
    else if (record)
      record->Write(record_out);
  }
  aside.controls.insert(aside.controls.end(), out.controls.begin(), out.controls.end());
  aside.custody.insert(aside.custody.end(), out.custody.begin(), out.custody.end());
  if (out.report) aside.report = out.report;
  if (out.stop && !aside.stop) {
    aside.stop = out.stop;
    aside.farewell_state = out.farewell_state;
    aside.farewell_record = out.farewell_record;
  }
  out.Clear();
}

void AgentEffects::SetAside(protocol::AgentOutbox&, protocol::AgentOutbox& taken) { std::swap(taken, aside); }

void AgentNode::FeedBeats(Machine& machine, node::Clock::time_point now) {
  if (const auto beat = last_beat_.Take()) machine.OnMonitorBeat(*beat, false);
  if (beat_leaving_.Take()) machine.OnMonitorBeat(now, true);
}

protocol::AgentMatches AgentNode::ReadMatches() const {
  // The writers change only on this thread (Leave): read without the host's lock.
  protocol::AgentMatches m;
  m.control = control_.Matched();
  m.state_readers = state_writer_ ? state_writer_->matched() : 0;
  if (record_writer_) m.record_readers = record_writer_->matched();
  if (beat_reader_) m.beat_writers = beat_reader_->matched();
  if (report_writer_) m.report_readers = report_writer_->matched();
  for (const auto& reader : neighbour_readers_) m.neighbour_writers.push_back(reader->matched());
  if (source_reader_) m.source_writers = source_reader_->matched();
  m.participants_known = participant_.participants_known();
  return m;
}

protocol::Health AgentNode::ReadHealth() const {
  return {beat_reader_ ? beat_reader_->matched() : 0, participant_.failure()};
}

protocol::AgentTick AgentNode::ReadTick() {
  protocol::AgentTick tick;
  tick.stop_signal = node::StopSignal();
  tick.wall_s = node::WallSeconds();
  tick.control = node::ViewOf(control_, options_.wait_on_fault);
  tick.matches = ReadMatches();
  tick.health = ReadHealth();
  return tick;
}

int AgentNode::Run() {
  std::cout << name_ << ": DDS entities created " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  return host_.Loop([this] { return Look(); });
}

node::NextLook AgentNode::Look() {
  node::KeepAlive(node::Millis(config_.timing.LoopWatch()));  // one look and one wait
  const protocol::AgentTick tick = ReadTick();  // DDS state, read before the lock
  Machine::Phase phase{};
  protocol::Duration look{};
  const protocol::AgentOutbox aside = host_.Take([&](Machine& m, AgentEffects&) {
    const auto now = node::Clock::now();
    FeedBeats(m, now);
    m.OnTick(now, tick);
    phase = m.phase();
    look = m.LookAgainWithin();
  });
  SendAside(aside);
  if (aside.stop) return node::NextLook::Done(Finish(aside));
  if (options_.realtime && !clock_ran_ && phase == Machine::Phase::kStepping) {
    clock_ran_ = true;
    RunClock();
    return node::NextLook::Within({});  // the clock's end, a fault or an ABORT: the next look says which
  }
  return node::NextLook::Within(node::Millis(look));
}

// The main thread, without the host's lock: these writes may wait for DDS threads whose callbacks
// take it.
void AgentNode::SendAside(const protocol::AgentOutbox& aside) {
  for (const protocol::ControlOut& c : aside.controls) control_.Send(c);
  for (const protocol::CustodyMsg& c : aside.custody) custody_out_.Publish(c.pause, c.agent, c.held);
  if (aside.report && report_writer_) {
    dsr_msgs::AgentReport report;
    node::ToDds(*aside.report, report);
    report_writer_->Write(report);
  }
}

int AgentNode::Finish(const protocol::AgentOutbox& aside) {
  const protocol::Stop& stop = *aside.stop;
  if (stop.leave) Leave(aside);
  if (!stop.line.empty()) std::cerr << stop.line << std::endl;
  if (stop.abort) {
    control_.Send(dsr_msgs::ABORT, 0, stop.line);
    control_.Flush(std::chrono::milliseconds(stop.flush_ms));  // a dead peer never acknowledges
  }
  if (!stop.epilogue.empty()) std::cerr << stop.epilogue << std::endl;
  return stop.code();
}

// Our listeners and the monitor hear that we go, then see our writers go. Deleted with the
// lock released: deletion waits for DDS threads whose callbacks take it.
void AgentNode::Leave(const protocol::AgentOutbox& aside) {
  host_.Locked([](Machine&, AgentEffects& e) { e.state = nullptr, e.record = nullptr; });
  std::unique_ptr<AgentStateWriter> state = std::move(state_writer_);
  std::unique_ptr<AgentRecordWriter> record = std::move(record_writer_);
  if (state) {
    dsr_msgs::AgentState farewell;
    node::ToDds(aside.farewell_state, farewell);
    state->Write(farewell);
  }
  if (record) {
    dsr_msgs::Record farewell;
    node::ToDds(aside.farewell_record, farewell);
    record->Write(farewell);
  }
}

}  // namespace dsr
