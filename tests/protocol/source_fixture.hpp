#pragma once
// A source machine on a small run, driven by hand: a fake clock advanced by the test, ticks
// built from plain values, and the outbox read and cleared as the adapter would.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "dsr/protocol/source_machine.hpp"

namespace dsr::protocol::test {

using std::chrono::milliseconds;
using std::chrono::seconds;

/// Three agents, agent 1 pinned, 100 steps; --timeout 1, --ready-timeout 2, --wait-timeout 3.
inline SourceConfig SmallRun() {
  SourceConfig config;
  config.agents = {1, 2, 3};
  config.pinned = {1};
  config.steps = 100;
  config.dt = 0.001;
  config.profile = SourceProfile::Step(0.02);
  config.run = 42;
  config.timing.timeout = seconds(1);
  config.timing.ready_timeout = seconds(2);
  config.timing.liveliness = milliseconds(800);
  config.timing.wait_timeout = seconds(3);
  return config;
}

/// The source of `scenario`, with SmallRun's run id and timeouts.
inline SourceConfig SmallRunOf(const Scenario& scenario) {
  SourceConfig config = SourceConfig::For(scenario);
  const SourceConfig small = SmallRun();
  config.run = small.run;
  config.timing = small.timing;
  return config;
}

class SourceTest : public ::testing::Test {
 protected:
  static constexpr std::int64_t kWallNs = 1'800'000'000'000'000'000;

  void Make(const SourceConfig& config) { machine_.emplace(config, created_); }
  SourceMachine& machine() { return *machine_; }
  SourceOutbox& out() { return machine_->outbox(); }
  void Advance(Duration d) { now_ += d; }

  /// Every endpoint matched, every peer READY, nobody FINISHED.
  SourceTick Everyone() const {
    const SourceConfig& c = machine_->config();
    SourceTick tick;
    tick.wall_s = 1.8e9;
    tick.wall_ns = kWallNs;
    tick.matches.zs_readers = static_cast<int>(c.pinned.size());
    tick.matches.control_readers = c.Peers();
    tick.matches.record_readers = c.expect_monitor ? 1 : -1;
    tick.matches.beat_writers = c.expect_monitor ? 1 : -1;
    tick.matches.pinned_writers.assign(c.pinned.size(), 1);
    for (int id : c.agents) tick.peers["agent " + std::to_string(id)] = Ready(static_cast<std::uint64_t>(100 + id));
    if (c.expect_monitor) tick.peers["monitor"] = Ready(200);
    return tick;
  }
  static PeerStatus Ready(std::uint64_t instance) {
    PeerStatus p;
    p.ready = true;
    p.instance = instance;
    return p;
  }
  static void Finish(SourceTick& tick, const std::string& peer) { tick.peers[peer].finished = true; }

  void Tick(const SourceTick& tick) { machine_->OnTick(now_, tick); }
  /// Ticks `tick` a millisecond before `wait` has passed, expecting no stop yet, then as it passes.
  void TickAcross(const SourceTick& tick, Duration wait) {
    Advance(wait - milliseconds(1));
    Tick(tick);
    EXPECT_FALSE(out().stop) << "stopped before the wait was over: " << out().stop->line;
    Advance(milliseconds(1));
    Tick(tick);
  }
  /// Ticks until GO, then forgets the outbox.
  void Start() {
    Tick(Everyone());
    ASSERT_TRUE(Sent(ControlOut::Kind::kGo));
    Drain();
  }
  void State(int agent, std::int64_t step) {
    StateMsg s;
    s.run = 42;
    s.agent = static_cast<std::uint32_t>(agent);
    s.step = step;
    s.z = 0.5;
    s.z_prev = 0.25;
    s.v_prev = 0.125;
    machine_->OnPinnedState(now_, agent, s);
  }
  /// The agent stays heard (a repeat of `step`) and the monitor beats, each `every`, for `total`.
  void KeepHearing(int agent, std::int64_t step, Duration total, Duration every = milliseconds(100)) {
    for (Duration spent{}; spent < total; spent += every) {
      Advance(every);
      State(agent, step);
      machine_->OnMonitorBeat(now_, 42, false);
      Tick(Everyone());
    }
  }

  std::vector<std::int64_t> Steps() const {
    std::vector<std::int64_t> steps;
    for (const SourceMsg& s : machine_->outbox().sources) steps.push_back(s.step);
    return steps;
  }
  std::string Log() const {
    std::string text;
    for (const LogLine& line : machine_->outbox().log) text += line.text + "\n";
    return text;
  }
  bool Sent(ControlOut::Kind kind) const {
    const auto& c = machine_->outbox().controls;
    return std::any_of(c.begin(), c.end(), [&](const ControlOut& o) { return o.kind == kind; });
  }
  void Drain() {
    out().ClearSamples();
    out().log.clear();
    out().controls.clear();
    out().custody.clear();
    out().wake = false;
  }

  const Time created_ = Time{} + seconds(1000);
  Time now_ = created_ + milliseconds(500);
  std::optional<SourceMachine> machine_;
};

}  // namespace dsr::protocol::test
