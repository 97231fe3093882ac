#include "source_node.hpp"

#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"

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

protocol::SourceConfig ConfigFor(const Scenario& scenario, const node::NodeOptions& options, std::uint64_t run) {
  auto config = protocol::SourceConfig::For(scenario);
  static_cast<protocol::RunMode&>(config) = node::RunModeOf(options, run);
  return config;
}

}  // namespace

SourceNode::SourceNode(const Scenario& scenario, const node::NodeOptions& options)
    : options_(options),
      participants_(SourceDds(options.dds), dds::LayoutOf(options.dds, scenario.graph.size()),
                    protocol::Hub::kSource, "dsr-source"),
      participant_(participants_.home()),
      control_(participants_.All(), dds::Role::kSource, 0, node::RunFingerprint(scenario, options), true),
      machine_(ConfigFor(scenario, options, participant_.run_hash()), created_) {
  CreateWriters();
  record_.values().reserve(protocol::kRecordBatch);
  CreateReaders();
  participants_.Enable();
}

SourceNode::~SourceNode() {
  pinned_readers_.clear();
  beat_reader_.reset();
}

std::vector<bool> SourceNode::BlocksWithPinnedAgents() const {
  std::vector<bool> pinned_in(static_cast<std::size_t>(participants_.blocks()), false);
  for (int id : machine_.config().pinned) pinned_in[static_cast<std::size_t>(participants_.layout().BlockOf(id))] = true;
  return pinned_in;
}

void SourceNode::CreateWriters() {
  const std::vector<bool> pinned_in = BlocksWithPinnedAgents();
  for (int block = 0; block < participants_.blocks(); ++block) {
    if (pinned_in[static_cast<std::size_t>(block)] || block == 0)  // block 0: a graph without pinned agents is refused later
      writers_.push_back(std::make_unique<ZsWriter>(participants_.OfBlock(block), "source",
                                                    dds::StreamWriterQos(options_.stream)));
    custody_out_.push_back(std::make_unique<node::CustodyPublisher>(participants_.OfBlock(block)));
  }
  if (options_.expect_monitor)
    record_writer_ =
        std::make_unique<dds::Writer<dsr_msgs::RecordPubSubType>>(participant_, "record", dds::RecordWriterQos());
}

void SourceNode::CreateReaders() {
  using StateReader = dds::Reader<dsr_msgs::AgentStatePubSubType>;
  if (options_.expect_monitor)
    beat_reader_ = std::make_unique<dds::Reader<dsr_msgs::MonitorBeatPubSubType>>(
        participant_, "monitor", dds::BeatReaderQos(), [this](const dsr_msgs::MonitorBeat& b) { OnMonitorBeat(b); },
        [this](int remaining) { OnMonitorWritersGone(remaining); });
  const std::vector<int>& pinned = machine_.config().pinned;  // const: no lock needed
  if (options_.per_receiver) {  // one reader for all of a block, as the agents (AgentNode)
    const std::vector<bool> pinned_in = BlocksWithPinnedAgents();
    for (int block = 0; block < participants_.blocks(); ++block) {
      if (!pinned_in[static_cast<std::size_t>(block)]) continue;
      pinned_readers_.push_back(std::make_unique<StateReader>(
          participants_.OfBlock(block), "inbox/source", dds::StreamReaderQos(options_.stream),
          [this](const dsr_msgs::AgentState& s) { OnPinnedState(static_cast<int>(s.agent()), s); }));
    }
    return;
  }
  for (int id : pinned)
    pinned_readers_.push_back(std::make_unique<StateReader>(
        participants_.OfAgent(id), "state/" + std::to_string(id), dds::StreamReaderQos(options_.stream),
        [this, id](const dsr_msgs::AgentState& s) { OnPinnedState(id, s); },
        [this, id](int remaining) { OnPinnedWritersGone(id, remaining); }));
}

void SourceNode::OnPinnedState(int topic_agent, const dsr_msgs::AgentState& s) {
  const protocol::StateMsg msg = node::FromDds(s);
  std::lock_guard<node::PiMutex> lock(mutex_);
  machine_.OnPinnedState(node::Clock::now(), topic_agent, msg);
  WriteSamplesLocked();  // the hot path: Zs out at once, from this thread
}

void SourceNode::OnPinnedWritersGone(int agent, int remaining) {
  if (remaining > 0) return;  // another writer on its topic (a refused duplicate) went
  std::lock_guard<node::PiMutex> lock(mutex_);
  machine_.OnPinnedWritersGone(node::Clock::now(), agent);
  WriteSamplesLocked();
}

void SourceNode::OnMonitorBeat(const dsr_msgs::MonitorBeat& beat) {
  std::lock_guard<node::PiMutex> lock(mutex_);
  machine_.OnMonitorBeat(node::Clock::now(), beat.run_id(), beat.leaving());
  WriteSamplesLocked();
}

void SourceNode::OnMonitorWritersGone(int remaining) {
  if (remaining > 0) return;  // another monitor still beats
  std::lock_guard<node::PiMutex> lock(mutex_);
  machine_.OnMonitorWritersGone();
  WriteSamplesLocked();
}

void SourceNode::WriteSamplesLocked() {
  auto& out = machine_.outbox();
  for (const protocol::SourceMsg& s : out.sources) {
    node::ToDds(s, sample_);
    for (const auto& writer : writers_) writer->Write(sample_);  // none once it left the run after a fault
  }
  for (const protocol::RecordMsg& r : out.records) {
    if (!record_writer_) break;  // no monitor, or left the run
    node::ToDds(r, record_);
    record_writer_->Write(record_);
  }
  out.ClearSamples();
  if (std::exchange(out.wake, false)) participant_.signal().Notify();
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

std::optional<Stop> SourceNode::Tick() {
  auto tick = ReadTick();
  tick.pause_requests = control_.TakePauseRequests();
  tick.replacements = control_.TakeReplacements();
  tick.heard_again = control_.TakeHeardAgain();
  std::vector<protocol::LogLine> log;
  std::vector<protocol::CustodyMsg> custody;
  std::optional<Stop> stop;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    machine_.OnTick(node::Clock::now(), tick);
    SendControlsLocked();  // first: GO comes before the Zs it starts
    WriteSamplesLocked();
    auto& out = machine_.outbox();
    log.swap(out.log);
    custody.swap(out.custody);
    stop = std::exchange(out.stop, std::nullopt);
  }
  for (const auto& line : log) node::Print(line);
  // Outside the lock: creating the custody writer waits for DDS threads (CustodyPublisher).
  for (const auto& c : custody)
    custody_out_.at(static_cast<std::size_t>(participants_.layout().BlockOf(static_cast<int>(c.agent))))
        ->Publish(c.pause, c.agent, c.held);
  return stop;
}

void SourceNode::SendControlsLocked() {
  auto& controls = machine_.outbox().controls;
  for (const auto& c : controls) control_.Send(c);
  controls.clear();
}

void SourceNode::WaitForNews() {
  bool notified = false;
  participant_.signal().WaitUntil(
      [&] {
        if (std::exchange(notified, true)) return true;  // woken: something changed
        std::lock_guard<node::PiMutex> lock(mutex_);
        return machine_.Pending();
      },
      kTickEvery);
}

void SourceNode::RunClock() {
  const std::string warning = node::RaiseClockThreadPriority(options_.rt_priority);
  if (!warning.empty()) std::cerr << "source: " << warning << std::endl;
  const auto watch = node::Millis(machine_.config().timing.ClockWatch());
  // A stop or an ABORT ends the clock; the next tick reports it.
  while (!node::StopRequested() && !control_.abort_reason()) {
    std::optional<std::int64_t> due;
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      due = machine_.NextSlotNs();
    }
    if (!due) return;
    node::SleepUntilWallNs(*due);
    node::KeepAlive(watch);
    std::lock_guard<node::PiMutex> lock(mutex_);
    machine_.OnClockTick(node::Clock::now());
    WriteSamplesLocked();
  }
}

int SourceNode::Run() {
  const protocol::Timing& timing = machine_.config().timing;
  while (true) {
    bool started = false;
    bool clock_due = false;
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      started = machine_.phase() >= Machine::Phase::kStepping;
    }
    node::KeepAlive(node::Millis(started ? timing.LoopWatch() : timing.CoordinatorBarrierWatch()));
    if (const auto stop = Tick()) return Finish(*stop);
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      clock_due = machine_.ClockDue();
    }
    if (clock_due)
      RunClock();  // real time: the supervision goes on once the last Zs is out
    else
      WaitForNews();
  }
}

void SourceNode::Leave() {
  std::vector<std::unique_ptr<ZsWriter>> leaving;
  std::unique_ptr<dds::Writer<dsr_msgs::RecordPubSubType>> leaving_record;
  dsr_msgs::SourceValue last;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    leaving.swap(writers_);
    leaving_record = std::move(record_writer_);
    node::ToDds(machine_.outbox().farewell, last);
  }
  // Deleted after unlocking: deletion waits for DDS threads whose callbacks take the lock.
  for (const auto& writer : leaving) writer->Write(last);  // tell the pinned agents before going
  leaving.clear();
  leaving_record.reset();
}

int SourceNode::Finish(const Stop& stop) {
  if (!stop.line.empty()) std::cerr << "source: " << stop.line << std::endl;
  if (stop.leave) Leave();
  if (stop.abort) {
    std::int64_t step = 0;
    {
      std::lock_guard<node::PiMutex> lock(mutex_);
      step = machine_.published();
    }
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
