// node::MachineHost with a fake machine and a fake DDS edge (effects that record what they were
// asked to write): the lock, the receive threads' hand-off, the order of the effects, what the
// main thread takes, and its loop.
#include "dsr/node/machine_host.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace dsr::node {
namespace {

using Time = std::chrono::steady_clock::time_point;

struct FakeOutbox {
  std::vector<int> samples;         // to write at once, in order
  std::vector<std::string> controls;  // for the main thread
  std::optional<int> stop;
  bool wake = false;
};

// A machine that echoes every input as a sample, and is told to ask for a control or a wake-up.
class FakeMachine {
 public:
  void OnInput(Time now, int value) {
    inputs_.push_back(value);
    times_.push_back(now);
    out_.samples.push_back(value);
  }
  void OnTick() { ++ticks_; }
  void AskControl(std::string text) { out_.controls.push_back(std::move(text)); }
  void AskWake() { out_.wake = true; }
  void AskStop(int status) { out_.stop = status; }
  FakeOutbox& outbox() { return out_; }
  const FakeOutbox& outbox() const { return out_; }
  const std::vector<int>& inputs() const { return inputs_; }
  const std::vector<Time>& times() const { return times_; }
  int ticks() const { return ticks_; }

 private:
  FakeOutbox out_;
  std::vector<int> inputs_;
  std::vector<Time> times_;
  int ticks_ = 0;
};

struct FakeMail {
  int value;
};

// The fake DDS edge: what the role would write, recorded. `inside` counts the threads in an
// effect at once: more than one means the host let two threads at its state together.
struct FakeEffects {
  std::vector<int> written;
  int applies = 0;
  int set_asides = 0;
  std::atomic<int>* inside = nullptr;
  std::atomic<int>* overlaps = nullptr;
  std::function<void(int)> on_feed;  // runs inside Feed: another receive thread arriving meanwhile

  void Apply(FakeOutbox& out) {
    Enter();
    ++applies;
    written.insert(written.end(), out.samples.begin(), out.samples.end());
    out.samples.clear();
    Leave();
  }
  void SetAside(FakeOutbox& out, FakeOutbox& aside) {
    ++set_asides;
    aside.controls.swap(out.controls);
    aside.stop = std::exchange(out.stop, std::nullopt);
  }
  void Feed(FakeMachine& machine, Time now, const FakeMail& mail) {
    Enter();
    machine.OnInput(now, mail.value);
    if (on_feed) on_feed(mail.value);
    Leave();
  }

 private:
  void Enter() {
    if (inside && inside->fetch_add(1) > 0) overlaps->fetch_add(1);
  }
  void Leave() {
    if (inside) inside->fetch_sub(1);
  }
};

using Host = MachineHost<FakeMachine, FakeEffects, FakeMail>;

struct HostTest : ::testing::Test {
  dds::Signal signal;
  Host host{FakeMachine{}, FakeEffects{}, false, signal};

  std::vector<int> Written() {
    return host.Locked([](FakeMachine&, FakeEffects& e) { return e.written; });
  }
  std::vector<int> Inputs() {
    return host.Locked([](FakeMachine& m, FakeEffects&) { return m.inputs(); });
  }
};

TEST_F(HostTest, AnEventsSamplesAreWrittenBeforeLockedReturns) {
  host.Locked([](FakeMachine& m, FakeEffects&) { m.OnInput(Time{}, 7); });
  EXPECT_EQ(Written(), std::vector<int>{7});
}

TEST_F(HostTest, LockedReturnsWhatTheEventReturns) {
  EXPECT_EQ(host.Locked([](FakeMachine&, FakeEffects&) { return 42; }), 42);
  EXPECT_EQ(host.Locked([](FakeMachine&, FakeEffects&) { return std::string("x"); }), "x");
}

TEST_F(HostTest, EveryEventIsFollowedByOneApply) {
  host.Locked([](FakeMachine&, FakeEffects&) {});
  host.Locked([](FakeMachine&, FakeEffects&) {});
  EXPECT_EQ(host.Locked([](FakeMachine&, FakeEffects& e) { return e.applies; }), 2);  // read before its own
}

TEST_F(HostTest, AMachineAskingForAWakeUpNotifiesTheMainThread) {
  const std::uint64_t before = signal.generation();
  host.Locked([](FakeMachine& m, FakeEffects&) { m.AskWake(); });
  EXPECT_EQ(signal.generation(), before + 1);
}

TEST_F(HostTest, NoWakeUpUnlessTheMachineAsks) {
  const std::uint64_t before = signal.generation();
  host.Locked([](FakeMachine& m, FakeEffects&) { m.OnInput(Time{}, 1); });
  EXPECT_EQ(signal.generation(), before);
}

TEST_F(HostTest, TheWakeFlagIsConsumedOnce) {
  const std::uint64_t before = signal.generation();
  host.Locked([](FakeMachine& m, FakeEffects&) { m.AskWake(); });
  host.Locked([](FakeMachine&, FakeEffects&) {});
  EXPECT_EQ(signal.generation(), before + 1);
  EXPECT_FALSE(host.Locked([](FakeMachine& m, FakeEffects&) { return m.outbox().wake; }));
}

TEST_F(HostTest, TakeRunsItsEventAndHandsOverWhatWasSetAside) {
  const FakeOutbox aside = host.Take([](FakeMachine& m, FakeEffects&) {
    m.OnTick();
    m.AskControl("READY");
  });
  EXPECT_EQ(aside.controls, std::vector<std::string>{"READY"});
  EXPECT_EQ(host.Locked([](FakeMachine& m, FakeEffects&) { return m.ticks(); }), 1);
}

TEST_F(HostTest, WhatEventsLeaveForTheMainThreadWaitsForItsTake) {
  host.Locked([](FakeMachine& m, FakeEffects&) { m.AskControl("PAUSE"); });
  host.Locked([](FakeMachine& m, FakeEffects&) { m.AskControl("RESUME"); });
  const FakeOutbox aside = host.Take([](FakeMachine&, FakeEffects&) {});
  EXPECT_EQ(aside.controls, (std::vector<std::string>{"PAUSE", "RESUME"}));
  EXPECT_TRUE(host.Take([](FakeMachine&, FakeEffects&) {}).controls.empty());  // taken once
}

TEST_F(HostTest, TakeWritesTheTicksSamplesBeforeSettingAside) {
  FakeOutbox aside = host.Take([](FakeMachine& m, FakeEffects&) {
    m.OnInput(Time{}, 3);
    m.AskStop(0);
  });
  EXPECT_TRUE(aside.samples.empty());  // written, not handed to the main thread
  EXPECT_EQ(aside.stop, 0);
  EXPECT_EQ(Written(), std::vector<int>{3});
}

TEST_F(HostTest, TakeWithAfterReadsTheMachineOnceItsOutboxIsSetAside) {
  const auto [aside, left] = host.Take([](FakeMachine& m, FakeEffects&) { m.AskControl("GO"); },
                                       [](const FakeMachine& m) { return m.outbox().controls.size(); });
  EXPECT_EQ(aside.controls, std::vector<std::string>{"GO"});
  EXPECT_EQ(left, 0u);  // read after the setting aside, not before
}

TEST_F(HostTest, TakeWithAfterSeesTheEventsOwnChanges) {
  const auto [aside, ticks] = host.Take([](FakeMachine& m, FakeEffects&) { m.OnTick(); },
                                        [](const FakeMachine& m) { return m.ticks(); });
  EXPECT_FALSE(aside.stop);
  EXPECT_EQ(ticks, 1);
}

TEST_F(HostTest, TakeWithNothingPendingHandsOverNothing) {
  const FakeOutbox aside = host.Take([](FakeMachine&, FakeEffects&) {});
  EXPECT_TRUE(aside.controls.empty());
  EXPECT_FALSE(aside.stop);
}

TEST_F(HostTest, APostIsDeliveredAtOnceWhenNoOneHoldsTheLock) {
  host.Post({5});
  EXPECT_EQ(Inputs(), std::vector<int>{5});
  EXPECT_EQ(Written(), std::vector<int>{5});
}

TEST_F(HostTest, EachPostedSamplesEffectsAreAppliedBeforeTheNextIsFed) {
  std::vector<std::size_t> written_when_fed;
  host.Locked([&](FakeMachine&, FakeEffects& e) {
    e.on_feed = [&e, &written_when_fed](int) { written_when_fed.push_back(e.written.size()); };
  });
  host.Post({1});
  host.Post({2});
  EXPECT_EQ(written_when_fed, (std::vector<std::size_t>{0, 1}));
}

// Another receive thread arriving while one delivers must not wait for the lock: it leaves its
// sample in the mail and returns, and the delivering thread feeds it before letting go.
TEST_F(HostTest, APostDuringADeliveryIsLeftInTheMailAndDeliveredByTheHolder) {
  bool posted_inside = false;
  host.Locked([&](FakeMachine&, FakeEffects& e) {
    e.on_feed = [this, &posted_inside](int value) {
      if (value != 1) return;
      std::thread other([this] { host.Post({2}); });  // would deadlock if it waited for the lock
      other.join();
      posted_inside = true;
    };
  });
  host.Post({1});
  EXPECT_TRUE(posted_inside);
  EXPECT_EQ(Inputs(), (std::vector<int>{1, 2}));
  EXPECT_EQ(Written(), (std::vector<int>{1, 2}));
}

TEST_F(HostTest, SamplesLeftInTheMailKeepTheirArrivalOrder) {
  host.Locked([&](FakeMachine&, FakeEffects& e) {
    e.on_feed = [this](int value) {
      if (value != 1) return;
      std::thread other([this] {
        for (int v = 2; v <= 5; ++v) host.Post({v});
      });
      other.join();
    };
  });
  host.Post({1});
  EXPECT_EQ(Inputs(), (std::vector<int>{1, 2, 3, 4, 5}));
}

TEST_F(HostTest, AllPostsFromManyThreadsAreDeliveredEachThreadInOrder) {
  constexpr int kThreads = 4;
  constexpr int kEach = 2000;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([this, t] {
      for (int i = 0; i < kEach; ++i) host.Post({t * kEach + i});
    });
  for (auto& thread : threads) thread.join();
  const std::vector<int> inputs = Inputs();
  ASSERT_EQ(inputs.size(), static_cast<std::size_t>(kThreads * kEach));
  std::vector<int> last(kThreads, -1);
  for (int v : inputs) {
    int& thread_last = last[static_cast<std::size_t>(v / kEach)];
    EXPECT_GT(v, thread_last);
    thread_last = v;
  }
  EXPECT_EQ(Written(), inputs);  // written in the order fed
}

TEST_F(HostTest, NoTwoThreadsAreEverInsideTheEffectsTogether) {
  std::atomic<int> inside{0};
  std::atomic<int> overlaps{0};
  host.Locked([&](FakeMachine&, FakeEffects& e) {
    e.inside = &inside;
    e.overlaps = &overlaps;
  });
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([this] {
      for (int i = 0; i < 3000; ++i) host.Post({i});
    });
  threads.emplace_back([this] {
    for (int i = 0; i < 3000; ++i) host.Locked([](FakeMachine& m, FakeEffects&) { m.OnInput(Time{}, -1); });
  });
  threads.emplace_back([this] {
    for (int i = 0; i < 300; ++i) host.Take([](FakeMachine& m, FakeEffects&) { m.OnTick(); });
  });
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(Inputs().size(), 3u * 3000u + 3000u);
}

TEST_F(HostTest, AFeedGetsTheTimeOfItsDeliveryInOrder) {
  const Time before = std::chrono::steady_clock::now();
  host.Post({1});
  host.Post({2});
  const std::vector<Time> times = host.Locked([](FakeMachine& m, FakeEffects&) { return m.times(); });
  ASSERT_EQ(times.size(), 2u);
  EXPECT_LE(before, times[0]);
  EXPECT_LE(times[0], times[1]);
}

TEST_F(HostTest, TheLoopEndsWithTheStatusItsLookReturns) {
  int looks = 0;
  const int status = host.Loop([&] {
    ++looks;
    return looks < 3 ? NextLook::Within(std::chrono::milliseconds(0)) : NextLook::Done(4);
  });
  EXPECT_EQ(status, 4);
  EXPECT_EQ(looks, 3);
}

// The notification count is read before the look: a wake-up during the look is not lost, the
// wait after it ends at once (a lost one would cost the whole minute).
TEST_F(HostTest, AWakeUpDuringALookEndsTheNextWaitAtOnce) {
  int looks = 0;
  const auto start = std::chrono::steady_clock::now();
  host.Loop([&] {
    if (++looks == 2) return NextLook::Done(0);
    host.Locked([](FakeMachine& m, FakeEffects&) { m.AskWake(); });
    return NextLook::Within(std::chrono::minutes(1));
  });
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST_F(HostTest, AWakeUpFromAnotherThreadEndsTheWait) {
  std::thread waker;
  int looks = 0;
  host.Loop([&] {
    if (++looks == 2) return NextLook::Done(0);
    waker = std::thread([this] { host.Locked([](FakeMachine& m, FakeEffects&) { m.AskWake(); }); });
    return NextLook::Within(std::chrono::minutes(1));
  });
  waker.join();
  EXPECT_EQ(looks, 2);
}

TEST_F(HostTest, ALoopWithoutWakeUpsLooksAgainAfterItsWithin) {
  int looks = 0;
  host.Loop([&] { return ++looks == 3 ? NextLook::Done(0) : NextLook::Within(std::chrono::milliseconds(1)); });
  EXPECT_EQ(looks, 3);
}

TEST(MachineHostPriority, AHostWithPriorityInheritanceDeliversAsAnother) {
  dds::Signal signal;
  Host host(FakeMachine{}, FakeEffects{}, true, signal);
  host.Post({9});
  EXPECT_EQ(host.Locked([](FakeMachine&, FakeEffects& e) { return e.written; }), std::vector<int>{9});
}

TEST(Noted, NothingNotedTakesNothing) {
  Noted<int> noted;
  EXPECT_FALSE(noted.Take());
}

TEST(Noted, TheNewestNoteIsTakenOnce) {
  Noted<int> noted;
  noted.Note(1);
  noted.Note(2);
  EXPECT_EQ(noted.Take(), 2);
  EXPECT_FALSE(noted.Take());
}

TEST(Noted, ANoteFromAnotherThreadIsSeen) {
  Noted<std::string> noted;
  std::thread([&] { noted.Note("beat"); }).join();
  EXPECT_EQ(noted.Take(), "beat");
}

}  // namespace
}  // namespace dsr::node
