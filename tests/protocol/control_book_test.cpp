// The control topics' bookkeeping, message by message: one process per identity, the run's
// fingerprint, one source, the --join observer and the resumed agent of a paused run.
#include <gtest/gtest.h>

#include "dsr/protocol/control_book.hpp"

namespace dsr::protocol::test {
namespace {

using Kind = ControlMsg::Kind;

constexpr std::uint64_t kRun = 42;
constexpr std::uint64_t kFingerprint = 0xabc;

ControlSelf Self(Role role, std::uint32_t id, bool coordinator, std::uint64_t instance = 1000) {
  ControlSelf self;
  self.role = role;
  self.id = id;
  self.fingerprint = kFingerprint;
  self.coordinator = coordinator;
  self.instance = instance;
  self.run = kRun;
  self.run_id = "wire-7";
  self.domain = 7;
  return self;
}

/// A message from `role` `id`, process `instance` (pid = instance, started at `started_ns`).
ControlMsg From(Role role, std::uint32_t id, Kind kind, std::uint64_t instance, std::int64_t started_ns = 0) {
  ControlMsg c;
  c.run = kRun;
  c.fingerprint = kFingerprint;
  c.kind = kind;
  c.sender_role = static_cast<std::uint32_t>(role);
  c.sender_id = id;
  c.instance = instance;
  c.started_ns = started_ns;
  c.pid = static_cast<std::uint32_t>(instance);
  return c;
}

ControlMsg Agent(std::uint32_t id, Kind kind, std::uint64_t instance, std::int64_t started_ns = 0) {
  return From(Role::kAgent, id, kind, instance, started_ns);
}

TEST(ControlBook, TheCoordinatorCountsReadyAndFinished) {
  ControlBook book(Self(Role::kSource, 0, true));
  EXPECT_FALSE(book.Handle(Agent(3, Kind::kReady, 30)).refuse);
  auto finished = Agent(3, Kind::kFinished, 30);
  finished.step = 200;
  book.Handle(finished);
  const PeerStatus& peer = book.peers().at("agent 3");
  EXPECT_TRUE(peer.ready);
  EXPECT_TRUE(peer.finished);
  EXPECT_EQ(peer.finished_step, 200);
  EXPECT_EQ(peer.pid, 30u);
  EXPECT_EQ(book.InstanceOf(3), 30u);
  auto other_run = Agent(4, Kind::kReady, 40);
  other_run.run = 7;
  book.Handle(other_run);
  EXPECT_EQ(book.peers().count("agent 4"), 0u);
}

TEST(ControlBook, BeforeGoTheLaterStartedOfTwoProcessesOfOneIdentityIsRefused) {
  ControlBook book(Self(Role::kSource, 0, true));
  book.Handle(Agent(5, Kind::kReady, 51, 2000));  // spoke first, started later
  const auto outcome = book.Handle(Agent(5, Kind::kReady, 52, 1000));
  ASSERT_TRUE(outcome.refuse);
  EXPECT_EQ(outcome.refuse->refused, 51u);
  EXPECT_EQ(outcome.refuse->text,
            "agent 5 is already process 52 in run wire-7 (domain 7); a second agent 5 may not join");
  ASSERT_EQ(outcome.log.size(), 1u);
  EXPECT_EQ(outcome.log[0].text, "source: refused a second agent 5 (process 51): agent 5 is process 52");
  EXPECT_EQ(book.InstanceOf(5), 52u);
  EXPECT_TRUE(book.peers().at("agent 5").ready) << "the READY of the one kept";
  // The refused one speaks again: refused once only, and it counts for nothing.
  const auto again = book.Handle(Agent(5, Kind::kFinished, 51, 2000));
  EXPECT_FALSE(again.refuse);
  EXPECT_FALSE(book.peers().at("agent 5").finished);
}

TEST(ControlBook, BeforeGoALaterStartedNewcomerIsRefused) {
  ControlBook book(Self(Role::kSource, 0, true));
  book.Handle(Agent(5, Kind::kReady, 51, 1000));
  const auto outcome = book.Handle(Agent(5, Kind::kReady, 52, 2000));
  ASSERT_TRUE(outcome.refuse);
  EXPECT_EQ(outcome.refuse->refused, 52u);
  EXPECT_EQ(book.InstanceOf(5), 51u);
}

TEST(ControlBook, AfterGoTheNewcomerIsRefusedHoweverEarlyItStarted) {
  ControlBook book(Self(Role::kSource, 0, true));
  book.Handle(Agent(1, Kind::kReady, 11, 5000));
  book.Handle(From(Role::kMonitor, 0, Kind::kReady, 90));
  EXPECT_EQ(book.GoSent(), (std::vector<std::uint64_t>{11, 90}));  // GO names the accepted ones
  const auto outcome = book.Handle(Agent(1, Kind::kReady, 12, 1));
  ASSERT_TRUE(outcome.refuse);
  EXPECT_EQ(outcome.refuse->refused, 12u);
  EXPECT_EQ(book.InstanceOf(1), 11u);
}

TEST(ControlBook, ADifferentFingerprintIsAnAbortReasonAndCountsForNothing) {
  ControlBook book(Self(Role::kSource, 0, true));
  auto ready = Agent(2, Kind::kReady, 20);
  ready.fingerprint = 0xdef;
  book.Handle(ready);
  ASSERT_TRUE(book.abort_reason());
  EXPECT_EQ(*book.abort_reason(),
            "agent 2 runs a different scenario (fingerprint def, expected abc): same graph and parameters everywhere");
  EXPECT_FALSE(book.peers().at("agent 2").ready);
  auto abort = Agent(3, Kind::kAbort, 30);
  abort.text = "agent 3: something else";
  book.Handle(abort);
  EXPECT_EQ(book.abort_reason()->substr(0, 7), "agent 2") << "the first reason stays";
}

TEST(ControlBook, AnAbortCountsEvenFromAMismatchedPeer) {
  ControlBook book(Self(Role::kAgent, 4, false));
  auto abort = From(Role::kSource, 0, Kind::kAbort, 7);
  abort.fingerprint = 0xdef;
  abort.text = "agent 2 runs a different scenario";
  book.Handle(abort);
  EXPECT_EQ(book.abort_reason(), std::optional<std::string>("agent 2 runs a different scenario"));
}

TEST(ControlBook, TwoSourcesInOneRunAreAnAbortReason) {
  ControlBook book(Self(Role::kAgent, 4, false));
  auto go = From(Role::kSource, 0, Kind::kGo, 11);
  go.instances = {1000};
  go.time_ns = 123;
  book.Handle(go);
  EXPECT_TRUE(book.go());
  EXPECT_EQ(book.start_ns(), 123);
  EXPECT_FALSE(book.abort_reason());
  book.Handle(From(Role::kSource, 0, Kind::kShutdown, 12));
  ASSERT_TRUE(book.abort_reason());
  EXPECT_EQ(*book.abort_reason(), "two sources in run wire-7 (processes 11 and 12): start one source per run");
  EXPECT_FALSE(book.shutdown()) << "nothing the second one says counts";
}

TEST(ControlBook, AGoNotNamingThisProcessIsARefusalUnlessItJoinsAsAnObserver) {
  auto go = From(Role::kSource, 0, Kind::kGo, 11);
  go.instances = {500};
  ControlBook second(Self(Role::kMonitor, 0, false));
  second.Handle(go);
  EXPECT_FALSE(second.go());
  ASSERT_TRUE(second.refused());
  EXPECT_EQ(*second.refused(),
            "the run started with another process as monitor; a second monitor may not join (dsr-monitor --join "
            "records a run under way)");
  ControlBook joining(Self(Role::kMonitor, 0, false));
  joining.JoinAsObserver();
  joining.Handle(go);
  EXPECT_TRUE(joining.go());
  EXPECT_FALSE(joining.refused());
  auto refuse = From(Role::kSource, 0, Kind::kRefuse, 11);
  refuse.instances = {1000};
  refuse.text = "monitor is already process 9";
  joining.Handle(refuse);
  EXPECT_FALSE(joining.refused()) << "an observer takes nobody's place";
}

TEST(ControlBook, AfterGoTheCoordinatorTakesAJoiningMonitorAsAnObserver) {
  ControlBook book(Self(Role::kSource, 0, true));
  book.Handle(From(Role::kMonitor, 0, Kind::kReady, 90));
  book.GoSent();
  const auto outcome = book.Handle(From(Role::kMonitor, 0, Kind::kReady, 91));
  EXPECT_FALSE(outcome.refuse);
  book.Handle(From(Role::kMonitor, 0, Kind::kFinished, 91));
  EXPECT_TRUE(book.peers().at("monitor").finished) << "its FINISHED ends the wait for a monitor";
  EXPECT_EQ(book.peers().at("monitor").instance, 90u) << "and it takes nobody's place";
}

TEST(ControlBook, DuringAPauseANewProcessTakesTheLostAgentsPlace) {
  ControlBook book(Self(Role::kSource, 0, true));
  book.Handle(Agent(5, Kind::kReady, 51));
  book.GoSent();
  book.PauseSent(5);
  const auto outcome = book.Handle(Agent(5, Kind::kReady, 52));
  EXPECT_FALSE(outcome.refuse);
  ASSERT_EQ(outcome.log.size(), 1u);
  EXPECT_EQ(outcome.log[0].text, "source: process 52 takes the place of the lost agent 5");
  const auto replacements = book.TakeReplacements();
  ASSERT_EQ(replacements.size(), 1u);
  EXPECT_EQ(replacements[0].agent, 5u);
  EXPECT_EQ(replacements[0].instance, 52u);
  EXPECT_EQ(replacements[0].pid, 52u);
  EXPECT_TRUE(book.TakeReplacements().empty());
  EXPECT_EQ(book.InstanceOf(5), 52u);
  book.ResumeSent(5);
  EXPECT_TRUE(book.Handle(Agent(5, Kind::kReady, 53)).refuse) << "the pause is over";
}

TEST(ControlBook, TheCoordinatorCollectsPauseRequestsAndHeardAgain) {
  ControlBook book(Self(Role::kSource, 0, true));
  auto pause = Agent(2, Kind::kPause, 20);
  pause.subject = 5;
  pause.text = "agent 2: agent 5 lost";
  book.Handle(pause);
  auto resume = Agent(3, Kind::kResume, 30);
  resume.subject = 5;
  resume.pause = 1;
  book.Handle(resume);
  const auto requests = book.TakePauseRequests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].agent, 5u);
  EXPECT_EQ(requests[0].text, "agent 2: agent 5 lost");
  const auto heard = book.TakeHeardAgain();
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(heard[0].text, "agent 3");
  EXPECT_TRUE(book.TakePauseRequests().empty());
}

TEST(ControlBook, AResumingAgentWaitsForTheResumeNamingIt) {
  ControlBook book(Self(Role::kAgent, 5, false, 52));
  book.ResumeAs();
  auto pause = From(Role::kSource, 0, Kind::kPause, 11);
  pause.subject = 5;
  pause.pause = 1;
  book.Handle(pause);
  ASSERT_EQ(book.pauses().size(), 1u);
  auto go = From(Role::kSource, 0, Kind::kGo, 11);
  go.instances = {51};
  book.Handle(go);
  EXPECT_FALSE(book.go());
  EXPECT_FALSE(book.refused()) << "the run started without it";
  auto resume = From(Role::kSource, 0, Kind::kResume, 11);
  resume.subject = 5;
  resume.pause = 1;
  resume.instances = {52};
  book.Handle(resume);
  EXPECT_TRUE(book.resumed());
  EXPECT_TRUE(book.pauses().empty());
}

}  // namespace
}  // namespace dsr::protocol::test
