#include "agent_node.hpp"

#include <iostream>

#include "dsr/core/number_format.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/protocol/participant_ids.hpp"

namespace dsr {

namespace {

std::vector<int> NeighbourIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

protocol::AgentConfig ConfigOf(const Scenario& scenario, int id, const node::NodeOptions& options,
                               const dds::Participant& participant, bool resume) {
  protocol::AgentConfig c = protocol::AgentConfig::For(scenario, id);
  static_cast<protocol::RunMode&>(c) = node::RunModeOf(options, participant.run_hash());
  c.run_id = participant.run_id();
  c.resume = resume;
  return c;
}

}  // namespace

AgentNode::AgentNode(const Scenario& scenario, int id, const node::NodeOptions& options,
                     node::Clock::time_point created, bool resume)
    : options_(options),
      in_ids_(NeighbourIds(scenario.graph.row(id))),
      participant_(dds::WithPeers(dds::WithParticipantId(options.dds, protocol::AgentParticipant(id)),
                                   dds::LayoutOf(options.dds, scenario.graph.size()).AgentPeers(scenario.graph, id)),
                   "dsr-agent-" + std::to_string(id)),
      control_(participant_, dds::Role::kAgent, static_cast<std::uint32_t>(id),
               node::RunFingerprint(scenario, options), false),
      machine_(ConfigOf(scenario, id, options, participant_, resume), created) {
  CreateStreams(scenario);
  if (resume) {
    custody_reader_ = std::make_unique<dds::Reader<dsr_msgs::CustodyPubSubType>>(
        participant_, "custody", dds::ControlReaderQos(), [this](const dsr_msgs::Custody& c) {
          Locked([&](protocol::AgentMachine& m) { m.OnCustody(node::FromDds(c)); });
          participant_.signal().Notify();
        });
    control_.ResumeAs();
  }
  participant_.Enable();
}

AgentNode::~AgentNode() {
  // The readers' callbacks use the machine: stop them before it goes.
  neighbour_readers_.clear();
  source_reader_.reset();
  custody_reader_.reset();
  beat_reader_.reset();
}

void AgentNode::CreateStreams(const Scenario& scenario) {
  const int id = machine_.config().id;
  std::vector<std::string> out_topics{"state/" + std::to_string(id)};
  if (options_.per_receiver) {
    out_topics.clear();
    for (int listener : scenario.graph.Listeners(id)) out_topics.push_back("inbox/" + std::to_string(listener));
    if (machine_.config().pinned()) out_topics.push_back("inbox/source");
  }
  state_writer_ = std::make_unique<StateWriter>(participant_, out_topics, dds::StreamWriterQos(options_.stream));
  if (options_.expect_monitor) {
    record_writer_ = std::make_unique<RecordWriter>(participant_, "record", dds::RecordWriterQos());
    CreateWatchReaders();
  }
  CreateNeighbourReaders();
  if (machine_.config().pinned())
    source_reader_ = std::make_unique<dds::Reader<dsr_msgs::SourceValuePubSubType>>(
        participant_, "source", dds::StreamReaderQos(options_.stream),
        [this](const dsr_msgs::SourceValue& s) { Post(0, 0, {}, s); },
        [this](int remaining) {
          if (remaining == 0) Locked([](protocol::AgentMachine& m) { m.OnSourceWritersGone(); });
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
        // Noted without the node lock, which the stepping threads hold: the machine hears of it at
        // its next look (every 20 ms; the clock's every 10 ms), woken only by a goodbye.
        if (!beat.leaving()) return last_beat_ns_.store(node::Clock::now().time_since_epoch().count());
        beat_leaving_.store(true);
        participant_.signal().Notify();
      },
      [this](int writers_left) {
        if (writers_left > 0) return;  // another monitor still beats
        Locked([](protocol::AgentMachine& m) { m.OnMonitorWritersGone(); });
        participant_.signal().Notify();
      });
}

void AgentNode::CreateNeighbourReaders() {
  const int id = machine_.config().id;
  if (options_.per_receiver) {
    // One reader for all in-neighbours: one receive thread takes a step's samples in a burst,
    // where a reader per neighbour woke one thread per sample. A neighbour leaving is then not
    // told apart by its writer going: its silence or its "leaving" sample names it.
    if (!in_ids_.empty())
      neighbour_readers_.push_back(std::make_unique<StateReader>(
          participant_, "inbox/" + std::to_string(id), dds::StreamReaderQos(options_.stream),
          [this](const dsr_msgs::AgentState& s) { Post(static_cast<int>(s.agent()), in_ids_.size(), s, {}); }));
    return;
  }
  for (size_t lane = 0; lane < in_ids_.size(); ++lane)
    neighbour_readers_.push_back(std::make_unique<StateReader>(
        participant_, "state/" + std::to_string(in_ids_[lane]), dds::StreamReaderQos(options_.stream),
        [this, from = in_ids_[lane], lane](const dsr_msgs::AgentState& s) { Post(from, lane, s, {}); },
        [this, from = in_ids_[lane]](int remaining) {
          // Another writer on its topic going (a refused duplicate, a probe) is no loss.
          if (remaining == 0) Locked([from](protocol::AgentMachine& m) { m.OnNeighbourWritersGone(from); });
        }));
}

void AgentNode::Post(int from, size_t lane, const dsr_msgs::AgentState& state, const dsr_msgs::SourceValue& source) {
  {
    std::lock_guard<std::mutex> lock(mail_mutex_);
    mail_.push_back({from, lane, state, source});
  }
  DeliverMail();
}

// A receive thread that finds the node lock taken by another receive thread leaves its sample
// in the mail and returns: the holder delivers it after unlocking. Sleeping on the lock instead
// cost a futex wait and a wake-up per sample (perf: 12% of an agent's samples in lock waits while
// another thread wrote its state). Held by any other thread (supervision, start, the clock), the
// lock is waited for as before, since those threads do not deliver.
void AgentNode::DeliverMail() {
  while (true) {
    std::unique_lock<node::PiMutex> node(mutex_, std::try_to_lock);
    if (!node.owns_lock()) {
      if (delivering_.load()) return;  // the holder looks at the mail after unlocking
      node.lock();
    }
    delivering_.store(true);
    {
      std::lock_guard<std::mutex> lock(mail_mutex_);
      mail_taken_.swap(mail_);
    }
    const auto now = node::Clock::now();
    for (const Mail& m : mail_taken_) {  // in arrival order: one topic's samples stay in order
      if (m.from == 0)
        machine_.OnSource(now, node::FromDds(m.source));
      else if (m.lane == in_ids_.size())
        machine_.OnInbox(now, node::FromDds(m.state));
      else
        machine_.OnState(now, m.from, m.lane, node::FromDds(m.state));
      Apply(machine_.outbox());  // a step's state goes out at once
    }
    mail_taken_.clear();
    delivering_.store(false);
    node.unlock();
    std::lock_guard<std::mutex> lock(mail_mutex_);
    if (mail_.empty()) return;
  }
}

void AgentNode::Apply(protocol::AgentOutbox& out) {
  for (const protocol::LogLine& line : out.log) node::Print(line);
  for (const protocol::StateMsg& s : out.states) {
    if (!state_writer_) break;  // left the run
    node::ToDds(s, state_out_);
    state_writer_->Write(state_out_);
  }
  for (const protocol::RecordMsg& r : out.records) {
    node::ToDds(r, record_out_);
    if (record_thread_)
      record_thread_->Post(record_out_);
    else if (record_writer_)
      record_writer_->Write(record_out_);
  }
  set_aside_.controls.insert(set_aside_.controls.end(), out.controls.begin(), out.controls.end());
  set_aside_.custody.insert(set_aside_.custody.end(), out.custody.begin(), out.custody.end());
  if (out.report) set_aside_.report = out.report;
  if (out.stop && !set_aside_.stop) {
    set_aside_.stop = out.stop;
    set_aside_.farewell_state = out.farewell_state;
    set_aside_.farewell_record = out.farewell_record;
  }
  const bool wake = out.wake;
  out.Clear();
  if (wake) participant_.signal().Notify();
}

void AgentNode::FeedBeats(node::Clock::time_point now) {
  if (const auto ns = last_beat_ns_.exchange(0))
    machine_.OnMonitorBeat(node::Clock::time_point(node::Clock::duration(ns)), false);
  if (beat_leaving_.exchange(false)) machine_.OnMonitorBeat(now, true);
}

protocol::AgentMatches AgentNode::ReadMatches() const {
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
  std::cout << machine_.name() << ": DDS entities created " << FormatShort(node::SecondsSince(machine_.created()))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  auto& signal = participant_.signal();
  bool clock_ran = false;
  while (true) {
    node::KeepAlive(node::Millis(machine_.config().timing.LoopWatch()));  // one pass of this loop
    const std::uint64_t seen = signal.generation();
    protocol::AgentOutbox aside;
    protocol::Duration look{};
    const auto phase = Tick(aside, look);
    if (aside.stop) return Finish(aside);
    if (options_.realtime && !clock_ran && phase == protocol::AgentMachine::Phase::kStepping) {
      clock_ran = true;
      RunClock();
      continue;  // the clock's end, a fault or an ABORT: the next tick says which
    }
    signal.WaitPast(seen, node::Millis(look));
  }
}

protocol::AgentMachine::Phase AgentNode::Tick(protocol::AgentOutbox& aside, protocol::Duration& look) {
  const protocol::AgentTick tick = ReadTick();  // DDS state, read before the lock
  protocol::AgentMachine::Phase phase;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    const auto now = node::Clock::now();
    FeedBeats(now);
    machine_.OnTick(now, tick);
    Apply(machine_.outbox());
    phase = machine_.phase();
    look = machine_.LookAgainWithin();
    std::swap(aside, set_aside_);
  }
  SendAside(aside);
  return phase;
}

// The main thread, without the node lock: these writes may wait for DDS threads whose callbacks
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
  std::unique_ptr<StateWriter> state;
  std::unique_ptr<RecordWriter> record;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    state = std::move(state_writer_);
    record = std::move(record_writer_);
  }
  if (state) {
    node::ToDds(aside.farewell_state, state_out_);
    state->Write(state_out_);
  }
  if (record) {
    node::ToDds(aside.farewell_record, record_out_);
    record->Write(record_out_);
  }
}

}  // namespace dsr
