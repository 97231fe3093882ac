// The real-time staleness statistics: the histogram an agent counts, merged by the monitor, and
// its percentiles, checked against a sort of the same inputs.
#include "dsr/protocol/staleness.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace dsr::protocol {
namespace {

using H = StalenessHistogram;

TEST(StalenessHistogram, BucketsAndLabels) {
  EXPECT_EQ(H::kBuckets, 34u);
  EXPECT_EQ(H::BucketOf(-5), 0u);
  EXPECT_EQ(H::BucketOf(-1), 0u);
  EXPECT_EQ(H::BucketOf(0), 1u);
  EXPECT_EQ(H::BucketOf(31), 32u);
  EXPECT_EQ(H::BucketOf(32), 33u);
  EXPECT_EQ(H::BucketOf(1000), 33u);
  EXPECT_EQ(H::Label(0), "<=-1");
  EXPECT_EQ(H::Label(1), "0");
  EXPECT_EQ(H::Label(32), "31");
  EXPECT_EQ(H::Label(33), ">=32");
  for (size_t b = 0; b < H::kBuckets; ++b) EXPECT_EQ(H::BucketOf(H::StalenessOf(b)), b);
}

TEST(StalenessHistogram, PercentilesOfAFewInputs) {
  H h;
  for (std::int64_t s : {0, 0, 0, 0, 0, 1, 1, 2, 5, 40}) h.Add(s);
  EXPECT_EQ(h.Total(), 10);
  EXPECT_EQ(h.Percentile(50), 0);   // the 5th of 10
  EXPECT_EQ(h.Percentile(51), 1);   // the 6th
  EXPECT_EQ(h.Percentile(80), 2);   // the 8th
  EXPECT_EQ(h.Percentile(90), 5);   // the 9th
  EXPECT_EQ(h.Percentile(99), H::kCap);  // the 10th, 40 steps old: "32 or older"
  EXPECT_EQ(h.Percentile(100), H::kCap);
  H ahead;
  ahead.Add(-2);
  ahead.Add(0);
  EXPECT_EQ(ahead.Percentile(50), -1);  // newer than k
  EXPECT_EQ(ahead.Percentile(51), 0);
}

// Nearest rank on the sorted inputs, each clamped as the histogram clamps it.
std::int64_t SortedPercentile(std::vector<std::int64_t> inputs, int percent) {
  for (auto& s : inputs) s = std::clamp<std::int64_t>(s, -1, H::kCap);
  std::sort(inputs.begin(), inputs.end());
  const size_t rank = (static_cast<size_t>(percent) * inputs.size() + 99) / 100;
  return inputs[rank - 1];
}

TEST(StalenessHistogram, MergedAgentsGiveThePercentilesOfAllTheirInputs) {
  std::mt19937_64 random(17);  // only the test data: the histogram itself draws nothing
  std::geometric_distribution<int> staleness(0.3);
  std::vector<std::int64_t> all;
  H merged;
  for (int agent = 0; agent < 9; ++agent) {
    H own;
    const int inputs = 500 + 37 * agent;
    for (int i = 0; i < inputs; ++i) {
      const std::int64_t s = staleness(random) - (i % 50 == 0 ? 3 : 0);  // a few newer than k
      own.Add(s);
      all.push_back(s);
    }
    merged.Merge(own.counts());
  }
  ASSERT_EQ(merged.Total(), static_cast<std::int64_t>(all.size()));
  for (int percent : {1, 10, 50, 90, 99, 100})
    EXPECT_EQ(merged.Percentile(percent), SortedPercentile(all, percent)) << "p" << percent;
  for (size_t b = 0; b < H::kBuckets; ++b) {
    const auto in_bucket = std::count_if(all.begin(), all.end(), [&](std::int64_t s) { return H::BucketOf(s) == b; });
    EXPECT_EQ(merged.counts()[b], in_bucket) << H::Label(b);
  }
}

}  // namespace
}  // namespace dsr::protocol
