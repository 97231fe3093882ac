#pragma once
// Real-time input staleness, counted: k minus the step of the input an update used, per input.
// Each agent counts its own; the monitor merges them and reports percentiles and the histogram.
#include <array>
#include <cstdint>
#include <string>

namespace dsr::protocol {

/// Inputs counted per staleness in steps. Bucket 0 holds the inputs newer than k (staleness -1
/// or less: a neighbour's clock ticked first), bucket s + 1 staleness s for s in 0..kCap - 1,
/// and the last bucket everything kCap or older.
class StalenessHistogram {
 public:
  static constexpr std::int64_t kCap = 32;
  static constexpr std::size_t kBuckets = static_cast<std::size_t>(kCap) + 2;
  using Counts = std::array<std::int64_t, kBuckets>;

  StalenessHistogram() { counts_.fill(0); }
  explicit StalenessHistogram(const Counts& counts) : counts_(counts) {}

  void Add(std::int64_t staleness) { ++counts_[BucketOf(staleness)]; }
  void Merge(const Counts& counts);
  std::int64_t Total() const;
  /// The nearest-rank percentile, `percent` in 1..100: the least staleness s with at least
  /// `percent`% of the inputs at s or fresher. -1 stands for "newer than k", kCap for "kCap or
  /// older". Needs Total() > 0.
  std::int64_t Percentile(int percent) const;
  const Counts& counts() const { return counts_; }

  static std::size_t BucketOf(std::int64_t staleness);
  /// The staleness a bucket stands for, as Percentile() reports it: -1, 0, ..., kCap.
  static std::int64_t StalenessOf(std::size_t bucket) { return static_cast<std::int64_t>(bucket) - 1; }
  /// "<=-1", "0", "1", ..., ">=32".
  static std::string Label(std::size_t bucket);

 private:
  Counts counts_;
};

}  // namespace dsr::protocol
