// RepublishPace: when a waiting lockstep process sends its newest sample again.
#include <gtest/gtest.h>

#include <vector>

#include "dsr/protocol/watches.hpp"

namespace dsr::protocol {
namespace {

using std::chrono::milliseconds;

// The times after `from` at which a process that makes no progress republishes, looked at every
// millisecond up to `until`.
std::vector<int> RepublishTimes(RepublishPace& pace, Time from, int until) {
  std::vector<int> at;
  for (int ms = 1; ms <= until; ++ms)
    if (pace.Due(from + milliseconds(ms))) at.push_back(ms);
  return at;
}

TEST(RepublishPace, RepublishesEvery20MsWithoutProgress) {
  RepublishPace pace;
  const Time t0{};
  pace.Start(t0);
  EXPECT_EQ(RepublishTimes(pace, t0, 100), (std::vector<int>{21, 42, 63, 84}));
}

TEST(RepublishPace, ProgressStartsTheWaitAgain) {
  RepublishPace pace;
  const Time t0{};
  pace.Start(t0);
  EXPECT_TRUE(pace.Due(t0 + milliseconds(21)));
  pace.Progress(t0 + milliseconds(30));
  EXPECT_FALSE(pace.Due(t0 + milliseconds(45)));
  EXPECT_TRUE(pace.Due(t0 + milliseconds(51)));
  EXPECT_EQ(pace.wait(), kRepublishAfter);
}

}  // namespace
}  // namespace dsr::protocol
