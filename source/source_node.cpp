#include "source_node.hpp"

#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/dds/qos.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr/node/run_identity.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"

#include <iostream>
#include <utility>

namespace dsr {

namespace {

using protocol::Stop;

// The source is the discovery server (--discovery server) and talks to every participant.
dds::DdsOptions SourceDds(dds::DdsOptions options) {
  options.discovery_server = options.discovery == dds::Discovery::kServer;
  return options;
}

// The main thread looks this often when nothing wakes it: the republish interval is 20 ms.
constexpr auto kTickEvery = std::chrono::milliseconds(10);
// The watchdog's margin over a final flush of the control topic.
constexpr auto kFlushWatchMargin = std::chrono::seconds(5);

protocol::SourceConfig ConfigFor(const Scenario& scenario, const node::NodeOptions& options, std::uint64_t run,
                                 const std::optional<VectorScenario>& vector) {
  std::vector<Scenario> more;  // a vector run's components after x
  if (vector) more.assign(vector->components.begin() + 1, vector->components.end());
  auto config = protocol::SourceConfig::For(scenario, more);
  static_cast<protocol::RunMode&>(config) = node::RunModeOf(options, run);
  return config;
}

}  // namespace

SourceNode::SourceNode(const Scenario& scenario, const node::NodeOptions& options,
                       const std::optional<VectorScenario>& vector)
    : options_(options),
      participants_(SourceDds(options.dds), dds::LayoutOf(options.dds, scenario.graph.size()),
                    protocol::Hub::kSource, "dsr-source"),
      participant_(participants_.home()),
      config_(ConfigFor(scenario, options, participant_.run_hash(), vector)),
      control_(participants_.All(), dds::Role::kSource, 0, node::RunFingerprint(scenario, options, vector), true),
      host_(Machine(config_, created_), SourceEffects{}, options.realtime, participant_.signal()) {
  CreateWriters();
  CreateReaders();
  participants_.Enable();
}

SourceNode::~SourceNode() {
  pinned_readers_.clear();
  beat_reader_.reset();
}

std::vector<bool> SourceNode::BlocksWithPinnedAgents() const {
  std::vector<bool> pinned_in(static_cast<std::size_t>(participants_.blocks()), false);
  for (int id : config_.pinned) pinned_in[static_cast<std::size_t>(participants_.layout().BlockOf(id))] = true;
  return pinned_in;
}

void SourceNode::CreateWriters() {
  const std::vector<bool> pinned_in = BlocksWithPinnedAgents();
  for (int block = 0; block < participants_.blocks(); ++block) {
    if (pinned_in[static_cast<std::size_t>(block)] || block == 0)  // block 0: a graph without pinned agents is refused later
      writers_.push_back(std::make_unique<SourceZsWriter>(participants_.OfBlock(block), "source",
                                                          dds::StreamWriterQos(options_.stream)));
    custody_out_.push_back(std::make_unique<node::CustodyPublisher>(participants_.OfBlock(block)));
  }
  if (options_.expect_monitor)
    record_writer_ = std::make_unique<SourceRecordWriter>(participant_, "record", dds::RecordWriterQos());
  host_.Locked([this](Machine&, SourceEffects& e) {
    for (const auto& writer : writers_) e.writers.push_back(writer.get());
    e.record = record_writer_.get();
    e.record_out.values().reserve(protocol::kRecordBatch);
  });
}

void SourceNode::CreateReaders() {
  using StateReader = dds::Reader<dsr_msgs::AgentStatePubSubType>;
  if (options_.expect_monitor)
    beat_reader_ = std::make_unique<dds::Reader<dsr_msgs::MonitorBeatPubSubType>>(
        participant_, "monitor", dds::BeatReaderQos(),
        [this](const dsr_msgs::MonitorBeat& b) {
          host_.Locked([&](Machine& m, SourceEffects&) { m.OnMonitorBeat(node::Clock::now(), b.run_id(), b.leaving()); });
        },
        [this](int remaining) {
          if (remaining > 0) return;  // another monitor still beats
          host_.Locked([](Machine& m, SourceEffects&) { m.OnMonitorWritersGone(); });
        });
  if (options_.per_receiver) {  // one reader for all of a block, as the agents (AgentNode)
    const std::vector<bool> pinned_in = BlocksWithPinnedAgents();
    for (int block = 0; block < participants_.blocks(); ++block) {
      if (!pinned_in[static_cast<std::size_t>(block)]) continue;
      pinned_readers_.push_back(std::make_unique<StateReader>(
          participants_.OfBlock(block), dds::kInboxTopic, dds::StreamReaderQos(options_.stream),
          [this](const dsr_msgs::AgentState& s) { host_.Post({static_cast<int>(s.agent()), node::FromDds(s)}); },
          StateReader::LeftCallback{}, std::vector<std::string>{dds::InboxPartition(0)}));
    }
    return;
  }
  for (int id : config_.pinned)
    pinned_readers_.push_back(std::make_unique<StateReader>(
        participants_.OfAgent(id), "state/" + std::to_string(id), dds::StreamReaderQos(options_.stream),
        [this, id](const dsr_msgs::AgentState& s) { host_.Post({id, node::FromDds(s)}); },
        [this, id](int remaining) {
          if (remaining > 0) return;  // another writer on its topic (a refused duplicate) went
          host_.Locked([id](Machine& m, SourceEffects&) { m.OnPinnedWritersGone(node::Clock::now(), id); });
        }));
}

void SourceEffects::Feed(protocol::SourceMachine& machine, node::Clock::time_point now, const SourceMail& mail) {
  machine.OnPinnedState(now, mail.topic_agent, mail.state);
}

void SourceEffects::Apply(protocol::SourceOutbox& out) {
  for (const protocol::SourceMsg& s : out.sources) {
    node::ToDds(s, sample);
    for (SourceZsWriter* writer : writers) writer->Write(sample);
  }
  for (const protocol::RecordMsg& r : out.records) {
    if (!record) break;
    node::ToDds(r, record_out);
    record->Write(record_out);
  }
  out.ClearSamples();
}

void SourceEffects::SetAside(protocol::SourceOutbox& out, protocol::SourceOutbox& aside) {
  aside.log.swap(out.log);
  aside.custody.swap(out.custody);
  aside.stop = std::exchange(out.stop, std::nullopt);
}

protocol::SourceTick SourceNode::ReadTick() const {
  protocol::SourceTick tick;
  tick.stop_signal = node::StopSignal();
  tick.wall_s = node::WallSeconds();
  tick.wall_ns = node::WallNs();
  // The writers change only on this thread (Leave): read without the lock.
  for (const auto& writer : writers_) tick.matches.zs_readers += writer->matched();
  tick.matches.control_readers = control_.ReadersMatched();
  if (record_writer_) tick.matches.record_readers = record_writer_->matched();
  if (beat_reader_) tick.matches.beat_writers = beat_reader_->matched();
  if (options_.per_receiver) {  // the blocks' inbox readers: together the one the machine counts
    if (!pinned_readers_.empty()) tick.matches.pinned_writers.push_back(0);
    for (const auto& reader : pinned_readers_) tick.matches.pinned_writers.back() += reader->matched();
  } else {
    for (const auto& reader : pinned_readers_) tick.matches.pinned_writers.push_back(reader->matched());
  }
  tick.peers = control_.peers();
  tick.abort = control_.abort_reason();
  tick.dds_failure = participants_.failure();
  return tick;
}

int SourceNode::Run() {
  return host_.Loop([this] { return Look(); });
}

node::NextLook SourceNode::Look() {
  const protocol::Timing& timing = config_.timing;
  node::KeepAlive(node::Millis(started_ ? timing.LoopWatch() : timing.CoordinatorBarrierWatch()));
  auto tick = ReadTick();
  tick.pause_requests = control_.TakePauseRequests();
  tick.replacements = control_.TakeReplacements();
  tick.heard_again = control_.TakeHeardAgain();
  for (const protocol::ControlMsg& c : control_.TakeSummaries())
    tick.summaries.push_back(protocol::SummaryMsg{c.sender_id, c.step, c.instances});
  const auto [aside, after] = host_.Take(
      [&](Machine& m, SourceEffects&) {
        m.OnTick(node::Clock::now(), tick);
        // Here, before the host writes the Zs: GO comes before the Zs it starts.
        auto& controls = m.outbox().controls;
        for (const auto& c : controls) control_.Send(c);
        controls.clear();
      },
      [](const Machine& m) { return AfterLook{m.phase() >= Machine::Phase::kStepping, m.ClockDue(), m.Pending()}; });
  started_ = after.started;
  for (const auto& line : aside.log) node::Print(line);
  // Outside the lock: creating the custody writer waits for DDS threads (CustodyPublisher).
  for (const auto& c : aside.custody)
    custody_out_.at(static_cast<std::size_t>(participants_.layout().BlockOf(static_cast<int>(c.agent))))
        ->Publish(c.pause, c.agent, c.held);
  if (aside.stop) return node::NextLook::Done(Finish(*aside.stop));
  if (after.clock_due) {
    RunClock();  // real time: the supervision goes on once the last Zs is out
    return node::NextLook::Within({});
  }
  return node::NextLook::Within(after.pending ? std::chrono::milliseconds(0) : kTickEvery);
}

void SourceNode::RunClock() {
  const std::string warning = node::RaiseClockThreadPriority(options_.rt_priority);
  if (!warning.empty()) std::cerr << "source: " << warning << std::endl;
  const auto watch = node::Millis(config_.timing.ClockWatch());
  // --beta adaptive: the main thread does not look while it runs the clock, so the clock decides
  // the windows as their summaries come, and sends the verdicts.
  const bool adaptive = config_.adaptive_rule.has_value();
  std::vector<protocol::SummaryMsg> summaries;
  std::vector<protocol::ControlOut> controls;
  std::vector<protocol::LogLine> log;
  // A stop or an ABORT ends the clock; the next tick reports it.
  while (!node::StopRequested() && !control_.abort_reason()) {
    const std::optional<std::int64_t> due = host_.Locked([](Machine& m, SourceEffects&) { return m.NextSlotNs(); });
    if (!due) return;
    node::SleepUntilWallNs(*due);
    node::KeepAlive(watch);
    host_.Locked([](Machine& m, SourceEffects&) { m.OnClockTick(node::Clock::now()); });
    if (adaptive) FollowSummaries(summaries, controls, log);
  }
}

void SourceNode::FollowSummaries(std::vector<protocol::SummaryMsg>& summaries,
                                 std::vector<protocol::ControlOut>& controls, std::vector<protocol::LogLine>& log) {
  for (const protocol::ControlMsg& c : control_.TakeSummaries())
    summaries.push_back(protocol::SummaryMsg{c.sender_id, c.step, c.instances});
  host_.Locked([&](Machine& m, SourceEffects&) {
    m.OnClockSummaries(node::Clock::now(), summaries);
    controls.swap(m.outbox().controls);
    log.swap(m.outbox().log);
  });
  summaries.clear();
  // Outside the lock: the writes wait for DDS threads.
  for (const protocol::LogLine& line : log) node::Print(line);
  for (const protocol::ControlOut& c : controls) control_.Send(c);
  controls.clear();
  log.clear();
}

void SourceNode::Leave() {
  dsr_msgs::SourceValue last;
  host_.Locked([&](Machine& m, SourceEffects& e) {
    e.writers.clear();
    e.record = nullptr;
    node::ToDds(m.outbox().farewell, last);
  });
  // Deleted with the lock released: deletion waits for DDS threads whose callbacks take it.
  for (const auto& writer : writers_) writer->Write(last);  // tell the pinned agents before going
  writers_.clear();
  record_writer_.reset();
}

int SourceNode::Finish(const Stop& stop) {
  if (!stop.line.empty()) std::cerr << "source: " << stop.line << std::endl;
  if (stop.leave) Leave();
  if (stop.abort) {
    const std::int64_t step = host_.Locked([](Machine& m, SourceEffects&) { return m.published(); });
    control_.Send(dsr_msgs::ABORT, step, stop.line);
  }
  if (stop.flush_ms > 0) {
    const std::chrono::milliseconds flush(stop.flush_ms);
    node::KeepAlive(flush + kFlushWatchMargin, "flushing the control topic");
    if (!control_.Flush(flush))
      std::cerr << "source: what it sent last was not acknowledged by every process within "
                << protocol::SecondsOf(flush) << " s" << std::endl;
  }
  return stop.code();
}

}  // namespace dsr
