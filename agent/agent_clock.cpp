// Real-time mode: the agent updates on its own clock every dt with the newest inputs it holds.
#include <algorithm>
#include <iostream>
#include <iterator>

#include "agent_node.hpp"
#include "dsr/node/convert.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"

namespace dsr {

void AgentNode::RunClock() {
  // --rt-write thread: 25 clocks tick together on 2 cores, and a clock that also wrote its state
  // (a write wakes every listener) made the last clocks of a tick late. The clock hands its
  // state to this writer, of normal scheduling, instead. Made before the clock's priority is
  // raised, so that its thread keeps normal scheduling.
  std::optional<node::WriterThread<dsr_msgs::AgentState>> state_out;
  if (options_.rt_write_thread)
    state_out.emplace(node::Backlog::kNewestOnly, [this](dsr_msgs::AgentState& s) { state_writer_->Write(s); });
  // Record batches always go through a thread: the record is reliable, and its write blocked the
  // clock for 0.3-26 ms about ten times a run, each time making it late for as many periods.
  std::optional<node::WriterThread<dsr_msgs::Record>> record_out;
  if (record_writer_) {
    record_out.emplace(node::Backlog::kEvery, [this](dsr_msgs::Record& r) { record_writer_->Write(r); });
    host_.Locked([&](Machine&, AgentEffects& e) { e.record_thread = &*record_out; });
  }
  // However the loop ends: from here on, Apply writes the records itself again. Declared after
  // record_out, so it runs first, and record_out then writes every batch still pending.
  struct RecordHandBack {
    AgentNode& agent;
    ~RecordHandBack() {
      agent.host_.Locked([](Machine&, AgentEffects& e) { e.record_thread = nullptr; });
    }
  } hand_back{*this};
  const std::string warning = node::RaiseClockThreadPriority(options_.rt_priority);
  if (!warning.empty()) std::cerr << name_ << ": " << warning << std::endl;
  const std::int64_t steps = config_.steps;
  const auto dt_ns = static_cast<std::int64_t>(config_.dt * 1e9);
  // All clocks tick together. Spreading the agents' phases over the period was measured worse
  // here (17% late against 2% at dt = 0.75 ms): the receive threads then never get a quiet gap.
  const std::int64_t start = control_.start_ns();
  const auto keep_alive = node::Millis(config_.timing.ClockWatch());
  dsr_msgs::AgentState sample;
  // --beta adaptive: the main thread does not look while the clock runs (it runs the clock), so
  // the clock follows the source's verdicts and sends its window summaries itself.
  ClockBeta beta;
  for (std::int64_t k = 0; k < steps; ++k) {
    if (node::StopRequested() || control_.abort_reason()) return;  // the next tick says so
    const std::int64_t due = start + k * dt_ns;
    node::SleepUntilWallNs(due);
    node::KeepAlive(keep_alive, "its real-time clock");
    if (config_.adaptive_beta) {
      // A verdict's words are copied only when a newer one came (once a window at most).
      const std::int64_t decided = control_.beta_decided_through();
      if (decided > beta.seen) {
        beta.seen = decided;
        beta.words = control_.beta_schedule_words();
        beta.fresh = true;
      }
    }
    if (!ClockStep(due, dt_ns, sample, beta)) return;  // a fault: the next tick leaves the run
    // Outside the host's lock: a write wakes every listener, and the receive threads storing
    // neighbour states must not wait for that.
    if (state_out)
      state_out->Post(sample);
    else
      state_writer_->Write(sample);
    for (const protocol::ControlOut& c : beta.summaries) control_.Send(c);  // as the window ends
    beta.summaries.clear();
  }
  state_out.reset();  // the last state written before the report
  host_.Locked([](Machine& m, AgentEffects&) { m.OnClockDone(); });
}

bool AgentNode::ClockStep(std::int64_t due_ns, std::int64_t dt_ns, dsr_msgs::AgentState& sample, ClockBeta& beta) {
  return host_.Locked([&](Machine& m, AgentEffects&) {
    if (m.Stopping()) return false;
    const auto now = node::Clock::now();
    if (beta.fresh) {
      m.OnBetaVerdict(now, beta.seen, beta.words);
      beta.fresh = false;
    }
    m.OnClockTick(now, node::WallNs() - due_ns > dt_ns);  // late: more than a period after its time
    if (m.WatchDue(now)) {
      FeedBeats(m, now);
      m.OnWatch(now, ReadHealth());
    }
    protocol::AgentOutbox& out = m.outbox();
    node::ToDds(out.states.back(), sample);
    out.states.clear();  // written by the caller, outside the lock
    // The window's summary, sent by the caller too; any other control waits for the main thread.
    if (!out.controls.empty()) {
      const auto summary = [](const protocol::ControlOut& c) { return c.kind == protocol::ControlOut::Kind::kSummary; };
      std::copy_if(out.controls.begin(), out.controls.end(), std::back_inserter(beta.summaries), summary);
      out.controls.erase(std::remove_if(out.controls.begin(), out.controls.end(), summary), out.controls.end());
    }
    return true;
  });
}

}  // namespace dsr
