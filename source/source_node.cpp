#include "source_node.hpp"

#include <algorithm>
#include <iostream>
#include <utility>

#include "dsr/core/number_format.hpp"

namespace dsr {

namespace {
dds::DdsOptions AsDiscoveryServer(dds::DdsOptions options) {
  options.discovery_server = options.discovery == dds::Discovery::kServer;
  return dds::WithParticipantId(options, 0);
}

// How far Zs may run ahead of the slowest pinned agent: enough that a pinned agent never waits
// for the source, small enough that a pinned agent's inbox stays tiny.
constexpr std::int64_t kLookahead = 8;
constexpr size_t kRecordBatch = 64;
constexpr auto kRepublishAfter = std::chrono::milliseconds(20);
}  // namespace

SourceNode::SourceNode(const Scenario& scenario, const node::NodeOptions& options)
    : scenario_(scenario),
      options_(options),
      expected_peers_(scenario.graph.size() + (options.expect_monitor ? 1 : 0)),
      participant_(AsDiscoveryServer(options.dds), "dsr-source"),
      control_(participant_, dds::Role::kSource, 0, node::RunFingerprint(scenario, options), true) {
  for (const AgentRow& r : scenario.graph.rows())
    if (r.source_weight != 0.0) pinned_.push_back(r.id);
  pinned_progress_.assign(pinned_.size(), -1);
  writer_ = std::make_unique<dds::Writer<dsr_msgs::SourceValuePubSubType>>(
      participant_, "source", dds::StreamWriterQos(options.stream));
  if (options.expect_monitor) {
    record_writer_ = std::make_unique<dds::Writer<dsr_msgs::RecordPubSubType>>(
        participant_, "record", dds::RecordWriterQos());
    monitor_ = std::make_unique<node::MonitorWatch>(participant_, options.stream.liveliness_s);
  }
  if (options.per_receiver) {  // one reader for all, as the agents (AgentNode)
    if (!pinned_.empty())
      pinned_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentStatePubSubType>>(
          participant_, "inbox/source", dds::StreamReaderQos(options.stream),
          [this](const dsr_msgs::AgentState& s) { OnPinnedState(static_cast<int>(s.agent()), s); }));
  } else {
    for (int id : pinned_)
      pinned_readers_.push_back(std::make_unique<dds::Reader<dsr_msgs::AgentStatePubSubType>>(
          participant_, "state/" + std::to_string(id), dds::StreamReaderQos(options.stream),
          [this, id](const dsr_msgs::AgentState& s) { OnPinnedState(id, s); },
          [this, id](int remaining) {
            if (remaining > 0) return;  // another writer on its topic (a refused duplicate) went
            {
              std::lock_guard<node::PiMutex> lock(mutex_);
              PinnedLostLocked(id, "left the run");
            }
            participant_.signal().Notify();
          }));
  }
  if (options.wait_on_fault) custody_.assign(pinned_.size(), StateCustody(0));
  sample_.run_id(participant_.run_hash());
  record_.run_id(participant_.run_hash());
  record_.agent(0);
}

SourceNode::~SourceNode() {
  pinned_readers_.clear();
  monitor_.reset();
}

bool SourceNode::BarrierMatched() const {
  if (writer_->matched() < static_cast<int>(pinned_.size())) return false;
  // A peer can be READY (its reader matched our writer) before our writer has matched its
  // reader: GO sent then would not reach it.
  if (control_.ReadersMatched() < expected_peers_) return false;
  if (record_writer_ && record_writer_->matched() < 1) return false;
  if (monitor_ && !monitor_->Matched()) return false;
  const int writers_each = options_.per_receiver ? static_cast<int>(pinned_.size()) : 1;
  for (const auto& reader : pinned_readers_)
    if (reader->matched() < writers_each) return false;
  return true;
}

std::vector<std::string> SourceNode::PeersWithout(bool dds::RunControl::PeerStatus::*flag) const {
  const auto peers = control_.peers();
  std::vector<std::string> missing;
  auto check = [&](const std::string& name) {
    const auto found = peers.find(name);
    if (found == peers.end() || !(found->second.*flag)) missing.push_back(name);
  };
  for (const AgentRow& r : scenario_.graph.rows()) check("agent " + std::to_string(r.id));
  if (options_.expect_monitor) check("monitor");
  return missing;
}

void SourceNode::PinnedLostLocked(int id, const std::string& how) {
  // Leaving is normal once the last Zs is out: the run is ending.
  if (!fault_.empty() || published_ >= scenario_.steps) return;
  const std::string what = "agent " + std::to_string(id) + " " + how + " after Zs[" + std::to_string(published_) + "]";
  if (options_.wait_on_fault)
    PauseLocked(static_cast<std::uint32_t>(id), "source: " + what);
  else
    fault_ = what;
}

void SourceNode::PauseLocked(std::uint32_t agent, const std::string& text) {
  if (!started_ || paused_.count(agent) || !fault_.empty()) return;
  const Paused pause{++pauses_, node::Clock::now(), text};
  paused_[agent] = pause;
  control_.SendPause(agent, pause.number, text);
  if (std::find(pinned_.begin(), pinned_.end(), static_cast<int>(agent)) != pinned_.end())
    custody_due_.push_back(agent);  // published by the main loop, outside the lock
  std::cout << "source: pausing the run (pause " << pause.number << "): " << text << "; waiting up to "
            << FormatShort(std::chrono::duration<double>(options_.wait_timeout).count())
            << " s for `dsr-agent --id " << agent << " --resume`" << std::endl;
}

std::vector<std::uint32_t> SourceNode::FollowFaultsLocked(node::Clock::time_point now) {
  std::vector<std::uint32_t> to_hold;
  if (!options_.wait_on_fault) return to_hold;
  for (const auto& request : control_.TakePauseRequests()) PauseLocked(request.agent, request.text);
  to_hold.swap(custody_due_);
  auto heard_again = control_.TakeHeardAgain();
  for (std::uint32_t agent : std::exchange(heard_again_, {})) heard_again.push_back({agent, 0, "the source"});
  for (const auto& heard : heard_again) {
    const auto pause = paused_.find(heard.agent);
    if (pause == paused_.end()) continue;
    std::cout << "source: agent " << heard.agent << " was heard again by " << heard.text
              << ": it was not lost; the run goes on" << std::endl;
    EndPauseLocked(pause, control_.InstanceOf(heard.agent), now);
  }
  for (const auto& r : control_.TakeReplacements()) {
    const auto pause = paused_.find(r.agent);
    if (pause == paused_.end()) continue;
    std::cout << "source: agent " << r.agent << " resumed as process " << r.pid << " after "
              << FormatShort(std::chrono::duration<double>(now - pause->second.since).count())
              << " s; the run goes on" << std::endl;
    agent_replaced_ = true;
    EndPauseLocked(pause, r.instance, now);
  }
  for (const auto& [agent, pause] : paused_)
    if (now - pause.since > options_.wait_timeout && fault_.empty())
      fault_ = pause.text + "; it did not resume within " +
               FormatShort(std::chrono::duration<double>(options_.wait_timeout).count()) + " s (--wait-timeout)";
  return to_hold;
}

void SourceNode::EndPauseLocked(std::map<std::uint32_t, Paused>::iterator pause, std::uint64_t instance,
                                node::Clock::time_point now) {
  control_.SendResume(pause->first, pause->second.number, instance);
  paused_.erase(pause);
  last_progress_ = now;  // every wait starts afresh
  std::fill(last_heard_.begin(), last_heard_.end(), now);
}

void SourceNode::PublishCustody(std::uint32_t agent) {
  std::uint32_t number;
  HeldState held;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    const auto pinned = std::find(pinned_.begin(), pinned_.end(), static_cast<int>(agent));
    const auto pause = paused_.find(agent);
    if (pinned == pinned_.end() || pause == paused_.end()) return;  // not ours to hold, or resumed
    number = pause->second.number;
    held = custody_[static_cast<size_t>(pinned - pinned_.begin())].Held();
  }
  custody_out_.Publish(number, agent, held);  // outside the lock: see CustodyPublisher
}

void SourceNode::WatchMonitorLocked() {
  if (!monitor_) return;
  std::string how;
  const auto change = monitor_->Poll(how);
  if (change == node::MonitorWatch::Change::kNone) return;
  const std::string after = " after Zs[" + std::to_string(published_) + "]";
  if (change == node::MonitorWatch::Change::kBack) {
    monitor_present_ = true;
    std::cout << "source: a monitor joined" << after << std::endl;
    return;
  }
  monitor_present_ = false;
  monitor_lost_ = true;
  const auto peers = control_.peers();
  const auto monitor = peers.find("monitor");
  if (monitor != peers.end() && monitor->second.finished) return;  // it holds the whole record
  if (options_.require_monitor) {
    if (fault_.empty()) fault_ = "the monitor " + how + after;
  } else {
    std::cout << "source: the monitor " << how << after << "; the run goes on without it" << std::endl;
  }
}

bool SourceNode::EndWithoutMonitorLocked(node::Clock::time_point now) {
  if (!monitor_present_) {
    std::cout << "source: every agent finished; the monitor is gone: ending without it" << std::endl;
    return true;
  }
  if (options_.require_monitor) return false;  // "not finished after the last step" bounds this
  if (!only_monitor_since_) only_monitor_since_ = now;
  if (now - *only_monitor_since_ <= options_.timeout) return false;
  std::cout << "source: every agent finished; no FINISHED from the monitor after "
            << FormatShort(std::chrono::duration<double>(options_.timeout).count())
            << " s: ending without it" << std::endl;
  return true;
}

bool SourceNode::HasFault() {
  std::lock_guard<node::PiMutex> lock(mutex_);
  return !fault_.empty();
}

void SourceNode::OnPinnedState(int topic_agent, const dsr_msgs::AgentState& s) {
  // Only this run's samples of the topic's own agent, for a step of the run, move the source.
  if (s.run_id() != participant_.run_hash() || static_cast<int>(s.agent()) != topic_agent) return;
  if (s.step() != node::kLeavingStep && (s.step() < 0 || s.step() > scenario_.steps)) return;
  std::lock_guard<node::PiMutex> lock(mutex_);
  if (s.step() == node::kLeavingStep) {  // a pinned agent leaving after a fault
    PinnedLostLocked(static_cast<int>(s.agent()), "left the run");
    participant_.signal().Notify();
    return;
  }
  // In lockstep a pinned agent's Z[k] needs Zs[k-1]: a later step is no pinned agent's.
  if (!options_.realtime && s.step() > published_ + 1) return;
  for (size_t i = 0; i < pinned_.size(); ++i)
    if (pinned_[i] == static_cast<int>(s.agent())) {
      pinned_progress_[i] = std::max(pinned_progress_[i], s.step());
      if (!last_heard_.empty()) last_heard_[i] = node::Clock::now();  // set up at GO
      if (!paused_.empty() && paused_.count(static_cast<std::uint32_t>(pinned_[i])))  // not lost after all
        heard_again_.push_back(static_cast<std::uint32_t>(pinned_[i]));
      if (!custody_.empty()) custody_[i].Hold(s.step(), s.z(), s.z_prev(), s.v_prev());
    }
  PublishAheadLocked();
}

void SourceNode::PublishLocked(std::int64_t k) {
  if (!writer_) return;  // left the run after a fault
  sample_.step(k);
  sample_.zs(scenario_.profile.At(k, scenario_.dt));
  writer_->Write(sample_);
}

void SourceNode::PublishAheadLocked() {
  if (!started_ || options_.realtime) return;
  const std::int64_t slowest = *std::min_element(pinned_progress_.begin(), pinned_progress_.end());
  const std::int64_t target = std::min<std::int64_t>(scenario_.steps, std::max<std::int64_t>(slowest, 0) + kLookahead);
  while (published_ < target) {
    PublishRecordedLocked(published_ + 1);
    last_progress_ = node::Clock::now();
  }
}

void SourceNode::PublishRecordedLocked(std::int64_t k) {
  PublishLocked(k);
  published_ = k;
  if (!record_writer_) return;  // no monitor, or left the run
  if (record_.values().empty()) record_.first_step(k);
  record_.values().push_back(sample_.zs());
  if (record_.values().size() == kRecordBatch || k == scenario_.steps) {
    record_writer_->Write(record_);
    record_.values().clear();
  }
}

int SourceNode::Abort(const std::string& message, int status) {
  std::cerr << "source: " << message << std::endl;
  control_.Send(dsr_msgs::ABORT, published_, message);
  control_.Flush(std::chrono::milliseconds(300));  // a dead peer never acknowledges
  return status;
}

namespace {
std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < 12; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 12) out += ", ... (" + std::to_string(names.size()) + " in all)";
  return out;
}
}  // namespace

int SourceNode::Run() {
  using namespace std::chrono;
  auto& signal = participant_.signal();
  node::KeepAlive(2 * options_.ready_timeout + 2 * options_.timeout);  // the barrier's waits
  // Everyone READY (each has matched all its endpoints) and our own endpoints matched.
  signal.WaitUntil([&] { return node::StopRequested() || BarrierMatched(); }, options_.ready_timeout);
  std::cout << "source: own endpoints matched, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  const bool ready = signal.WaitUntil(
      [&] {
        return node::StopRequested() || control_.abort_reason() ||
               (BarrierMatched() && PeersWithout(&dds::RunControl::PeerStatus::ready).empty());
      },
      options_.ready_timeout);
  if (node::StopRequested()) return 128 + node::StopSignal();
  if (const auto reason = control_.abort_reason()) {
    // Before the start, some peers may not have matched our control writer yet: give them a
    // moment, so the ABORT reaches them instead of leaving them to their barrier's timeout.
    signal.WaitUntil([&] { return node::StopRequested() || control_.ReadersMatched() >= expected_peers_; },
                     options_.timeout);
    return Abort(*reason);
  }
  if (!ready) {
    const auto missing = PeersWithout(&dds::RunControl::PeerStatus::ready);
    return Abort("start barrier not reached after " +
                 std::to_string(duration_cast<seconds>(options_.ready_timeout).count()) + " s: not ready: " +
                 (missing.empty() ? "the source's own endpoints (its control writer matched " +
                                        std::to_string(control_.ReadersMatched()) + " readers)"
                                  : Join(missing)));
  }
  // Real time: step 0 starts a moment after GO, so every process has heard it by then.
  const std::int64_t start_ns = node::WallNs() + 300000000;
  control_.Send(dsr_msgs::GO, 0, "", start_ns);
  std::cout << "source: everyone ready, GO " << FormatShort(node::SecondsSince(created_))
            << " s after start, wall clock " << FormatExact(node::WallSeconds()) << std::endl;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    started_ = true;
    last_progress_ = node::Clock::now();
    last_heard_.assign(pinned_.size(), last_progress_);
    if (monitor_) monitor_->Start();
    if (options_.realtime)
      PublishRecordedLocked(0);  // Zs[0]; then Zs[k+1] at slot k, as the agents publish Z[k+1]
    else
      PublishAheadLocked();
  }
  if (options_.realtime) {
    const std::string warning = node::RaiseClockThreadPriority(options_.rt_priority);
    if (!warning.empty()) std::cerr << "source: " << warning << std::endl;
    const auto dt_ns = static_cast<std::int64_t>(scenario_.dt * 1e9);
    for (std::int64_t k = 0; k < scenario_.steps && !node::StopRequested() && !control_.abort_reason(); ++k) {
      node::SleepUntilWallNs(start_ns + k * dt_ns);
      node::KeepAlive(2 * options_.timeout);
      std::lock_guard<node::PiMutex> lock(mutex_);
      PublishRecordedLocked(k + 1);
      last_progress_ = node::Clock::now();
    }
  }
  auto last_republish = node::Clock::now();
  while (true) {
    if (node::StopRequested()) return 128 + node::StopSignal();
    if (const auto reason = control_.abort_reason()) return Abort(*reason);
    node::KeepAlive(2 * options_.timeout + std::chrono::seconds(5));  // one pass of this loop
    const auto unfinished = PeersWithout(&dds::RunControl::PeerStatus::finished);
    if (unfinished.empty()) break;
    {
      std::unique_lock<node::PiMutex> lock(mutex_);
      WatchMonitorLocked();
      if (const auto to_hold = FollowFaultsLocked(node::Clock::now()); !to_hold.empty()) {
        lock.unlock();  // creating the custody writer waits for DDS threads
        for (std::uint32_t agent : to_hold) PublishCustody(agent);
        lock.lock();
      }
      if (const auto failure = participant_.failure(); failure && fault_.empty()) fault_ = *failure;
      if (!fault_.empty()) {
        const std::string fault = fault_;
        // Leave at once, so the pinned agents see it and stop too; delete after unlocking:
        // deletion waits for DDS threads whose callbacks take this lock.
        auto leaving = std::move(writer_);
        auto leaving_record = std::move(record_writer_);
        lock.unlock();
        if (leaving) {  // tell the pinned agents before going (see AgentNode::Supervise)
          dsr_msgs::SourceValue last = sample_;
          last.step(node::kLeavingStep);
          leaving->Write(last);
        }
        leaving.reset();
        leaving_record.reset();
        return Abort(fault, 4);
      }
      const auto now = node::Clock::now();
      if (unfinished == std::vector<std::string>{"monitor"} && EndWithoutMonitorLocked(now)) break;
      // A live pinned agent sends at least every 20 ms (a step or a republish).
      for (size_t i = 0; i < pinned_.size(); ++i)
        if (now - last_heard_[i] > duration<double>(options_.stream.liveliness_s) &&
            !paused_.count(static_cast<std::uint32_t>(pinned_[i])))
          PinnedLostLocked(pinned_[i], "lost (silent for " + FormatShort(options_.stream.liveliness_s) + " s)");
      // A pinned agent may have lost a value: send the window again.
      if ((!options_.realtime || published_ >= scenario_.steps) && now - last_progress_ > kRepublishAfter &&
          now - last_republish > kRepublishAfter) {
        const std::int64_t slowest =
            *std::min_element(pinned_progress_.begin(), pinned_progress_.end());
        for (std::int64_t k = std::max<std::int64_t>(slowest, 0); k <= published_; ++k)
          PublishLocked(k);
        last_republish = now;
      }
      std::string failure;
      if (!paused_.empty()) {
        // A paused run waits for the resume, bounded by --wait-timeout (FollowFaultsLocked).
      } else if (now - last_progress_ > options_.timeout + options_.timeout && published_ < scenario_.steps)
        failure = "no progress of the pinned agents past step " +
                  std::to_string(*std::min_element(pinned_progress_.begin(), pinned_progress_.end())) +
                  " for " + std::to_string(2 * duration_cast<seconds>(options_.timeout).count()) + " s";
      else if (published_ >= scenario_.steps && now - last_progress_ > options_.timeout * 4)
        failure = "not finished after the last step: " + Join(unfinished);
      if (!failure.empty()) {
        lock.unlock();  // Abort waits for acknowledgments: never under this lock
        return Abort(failure);
      }
    }
    signal.WaitUntil([&] {
          return control_.abort_reason().has_value() || HasFault() ||
                 PeersWithout(&dds::RunControl::PeerStatus::finished).empty();
        },
                     milliseconds(10));
  }
  control_.Send(dsr_msgs::SHUTDOWN);
  node::KeepAlive(options_.timeout + std::chrono::seconds(5));
  bool monitor_lost;
  {
    std::lock_guard<node::PiMutex> lock(mutex_);
    monitor_lost = monitor_lost_ || agent_replaced_;  // so is a replaced agent's
  }
  // A SIGKILLed monitor's control reader stays matched (its participant's lease is 20 s) and never
  // acknowledges: then wait only as long as the live processes need.
  control_.Flush(monitor_lost ? std::chrono::milliseconds(1000) : options_.timeout);
  return 0;
}

}  // namespace dsr
