// RepublishPace: when a waiting lockstep process sends its newest sample again.
#include <gtest/gtest.h>

#include <vector>

#include "dsr/protocol/watches.hpp"

namespace dsr::protocol {
namespace {

using std::chrono::milliseconds;

// The times, relative to stepping's start, at which a process that makes no progress after
// `last_step` republishes, looked at every millisecond up to `until`.
std::vector<int> RepublishTimes(RepublishPace& pace, Time start, int until) {
  std::vector<int> at;
  for (int ms = 1; ms <= until; ++ms)
    if (pace.Due(start + milliseconds(ms))) at.push_back(ms);
  return at;
}

TEST(RepublishPace, FastNetworkRepublishesAfter20MsThenBacksOff) {
  RepublishPace pace(milliseconds(800));
  const Time t0{};
  pace.Start(t0);
  for (int k = 1; k <= 50; ++k) pace.Progress(t0 + milliseconds(k));  // a step per millisecond
  const Time last = t0 + milliseconds(50);
  // 20 ms after the last step, then 40, 80, 160 and 200 (the cap: a quarter of 0.8 s) apart.
  EXPECT_EQ(RepublishTimes(pace, last, 1000), (std::vector<int>{21, 62, 143, 304, 505, 706, 907}));
}

TEST(RepublishPace, SlowNetworkWaitsFourOfItsSteps) {
  RepublishPace pace(milliseconds(800));
  const Time t0{};
  pace.Start(t0);
  for (int k = 1; k <= 100; ++k) pace.Progress(t0 + milliseconds(30 * k));  // 30 ms per step
  const double wait_ms = std::chrono::duration<double, std::milli>(pace.wait()).count();
  EXPECT_NEAR(wait_ms, 120.0, 1.0);
  const Time last = t0 + milliseconds(3000);
  EXPECT_FALSE(pace.Due(last + milliseconds(100)));
  EXPECT_TRUE(pace.Due(last + milliseconds(121)));
}

TEST(RepublishPace, ProgressStartsTheWaitAgain) {
  RepublishPace pace(milliseconds(800));
  const Time t0{};
  pace.Start(t0);
  EXPECT_TRUE(pace.Due(t0 + milliseconds(21)));
  EXPECT_FALSE(pace.Due(t0 + milliseconds(50)));  // the next is 40 ms after the first
  EXPECT_TRUE(pace.Due(t0 + milliseconds(62)));
  pace.Progress(t0 + milliseconds(63));
  EXPECT_EQ(pace.wait(), kRepublishAfter);
  EXPECT_TRUE(pace.Due(t0 + milliseconds(84)));
}

TEST(RepublishPace, NeverWaitsLongerThanAQuarterOfTheLiveliness) {
  RepublishPace pace(milliseconds(400));
  const Time t0{};
  pace.Start(t0);
  for (int k = 1; k <= 100; ++k) pace.Progress(t0 + milliseconds(500 * k));  // 2 steps/s
  EXPECT_EQ(pace.wait(), milliseconds(100));
}

}  // namespace
}  // namespace dsr::protocol
