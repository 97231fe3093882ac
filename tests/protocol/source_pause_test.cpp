// The source machine under --on-fault wait: a lost agent pauses the run, which goes on when a
// new process takes its place or the agent is heard again, and stops at --wait-timeout.
#include "source_fixture.hpp"

namespace dsr::protocol::test {
namespace {

class SourcePauseTest : public SourceTest {
 protected:
  void SetUp() override {
    SourceConfig config = SmallRun();
    config.wait_on_fault = true;
    config.timing.timeout = seconds(2);
    Make(config);
    Start();
  }
  /// `total` passes in ticks of 100 ms, the monitor beating.
  void Wait(Duration total, const SourceTick& tick) {
    for (Duration spent{}; spent < total; spent += milliseconds(100)) {
      Advance(milliseconds(100));
      machine().OnMonitorBeat(now_, 42, false);
      Tick(tick);
    }
  }
  const ControlOut* SentOf(ControlOut::Kind kind) const {
    for (const ControlOut& c : machine_->outbox().controls)
      if (c.kind == kind) return &c;
    return nullptr;
  }
};

TEST_F(SourcePauseTest, APinnedAgentLeavingPausesTheRunAndItsReplacementResumesIt) {
  State(1, 3);  // held: the source's custody of its pinned agent
  Drain();
  State(1, kLeavingStep);
  EXPECT_TRUE(out().wake);
  EXPECT_FALSE(out().stop);
  EXPECT_EQ(Log(),
            "source: pausing the run (pause 1): source: agent 1 left the run after Zs[11]; waiting up to 3 s "
            "for `dsr-agent --id 1 --resume`\n");
  const ControlOut* pause = SentOf(ControlOut::Kind::kPause);
  ASSERT_NE(pause, nullptr);
  EXPECT_EQ(pause->agent, 1u);
  EXPECT_EQ(pause->pause, 1u);
  EXPECT_EQ(pause->text, "source: agent 1 left the run after Zs[11]");
  Drain();
  Tick(Everyone());
  ASSERT_EQ(out().custody.size(), 1u);
  EXPECT_EQ(out().custody[0].pause, 1u);
  EXPECT_EQ(out().custody[0].agent, 1u);
  EXPECT_EQ(out().custody[0].held.holder, 0);
  EXPECT_TRUE(out().custody[0].held.any);
  EXPECT_EQ(out().custody[0].held.state.k, 3);
  Drain();
  Wait(milliseconds(1500), Everyone());  // paused: neither silence nor the lack of progress counts
  EXPECT_FALSE(out().stop);
  Drain();
  SourceTick tick = Everyone();
  tick.replacements.push_back({1, 555, 77});
  Tick(tick);
  EXPECT_EQ(Log(), "source: agent 1 resumed as process 77 after 1.5 s; the run goes on\n");
  const ControlOut* resume = SentOf(ControlOut::Kind::kResume);
  ASSERT_NE(resume, nullptr);
  EXPECT_EQ(resume->agent, 1u);
  EXPECT_EQ(resume->pause, 1u);
  EXPECT_EQ(resume->instance, 555u);
  // The lost process's control reader may linger: SHUTDOWN is not waited for as long.
  for (const auto& name : {"agent 1", "agent 2", "agent 3", "monitor"}) Finish(tick, name);
  tick.replacements.clear();
  Tick(tick);
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->code(), 0);
  EXPECT_EQ(out().stop->flush_ms, 1000);
}

TEST_F(SourcePauseTest, AnAgentReportedLostAndHeardAgainWasNotLost) {
  SourceTick tick = Everyone();
  tick.pause_requests.push_back({2, 0, "agent 3: agent 2 lost (silent for 0.8 s)"});
  Tick(tick);
  EXPECT_EQ(Log(),
            "source: pausing the run (pause 1): agent 3: agent 2 lost (silent for 0.8 s); waiting up to 3 s for "
            "`dsr-agent --id 2 --resume`\n");
  EXPECT_TRUE(out().custody.empty()) << "the source holds only its pinned agents";
  Drain();
  tick = Everyone();
  tick.heard_again.push_back({2, 1, "agent 3"});
  Tick(tick);
  EXPECT_EQ(Log(), "source: agent 2 was heard again by agent 3: it was not lost; the run goes on\n");
  const ControlOut* resume = SentOf(ControlOut::Kind::kResume);
  ASSERT_NE(resume, nullptr);
  EXPECT_EQ(resume->instance, 102u);  // the process it was all along
}

TEST_F(SourcePauseTest, APausedPinnedAgentTheSourceHearsAgainWasNotLost) {
  SourceTick tick = Everyone();
  tick.pause_requests.push_back({1, 0, "agent 2: agent 1 lost (silent for 0.8 s)"});
  Tick(tick);
  Drain();
  State(1, 0);
  Tick(Everyone());
  EXPECT_EQ(Log(), "source: agent 1 was heard again by the source: it was not lost; the run goes on\n");
  ASSERT_NE(SentOf(ControlOut::Kind::kResume), nullptr);
  EXPECT_EQ(SentOf(ControlOut::Kind::kResume)->instance, 101u);
}

TEST_F(SourcePauseTest, NoResumeWithinTheWaitTimeoutStopsTheRun) {
  State(1, kLeavingStep);
  Wait(seconds(3), Everyone());
  EXPECT_FALSE(out().stop) << "exactly --wait-timeout";
  Advance(milliseconds(1));
  Tick(Everyone());
  Tick(Everyone());
  ASSERT_TRUE(out().stop);
  EXPECT_EQ(out().stop->line,
            "source: agent 1 left the run after Zs[8]; it did not resume within 3 s (--wait-timeout)");
  EXPECT_EQ(out().stop->code(), 4);
  EXPECT_TRUE(out().stop->leave);
}

TEST_F(SourcePauseTest, ASecondLossOfThePausedAgentIsTheSamePause) {
  State(1, kLeavingStep);
  machine().OnPinnedWritersGone(now_, 1);
  SourceTick tick = Everyone();
  tick.pause_requests.push_back({1, 0, "agent 2: agent 1 left the run"});
  Tick(tick);
  int pauses = 0;
  for (const ControlOut& c : out().controls) pauses += c.kind == ControlOut::Kind::kPause;
  EXPECT_EQ(pauses, 1);
}

}  // namespace
}  // namespace dsr::protocol::test
