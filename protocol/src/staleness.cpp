#include "dsr/protocol/staleness.hpp"

#include <algorithm>
#include <cassert>

namespace dsr::protocol {

std::size_t StalenessHistogram::BucketOf(std::int64_t staleness) {
  return static_cast<std::size_t>(std::clamp<std::int64_t>(staleness, -1, kCap) + 1);
}

std::string StalenessHistogram::Label(std::size_t bucket) {
  if (bucket == 0) return "<=-1";
  if (bucket + 1 == kBuckets) return ">=" + std::to_string(kCap);
  return std::to_string(StalenessOf(bucket));
}

void StalenessHistogram::Merge(const Counts& counts) {
  for (std::size_t b = 0; b < kBuckets; ++b) counts_[b] += counts[b];
}

std::int64_t StalenessHistogram::Total() const {
  std::int64_t total = 0;
  for (std::int64_t c : counts_) total += c;
  return total;
}

std::int64_t StalenessHistogram::Percentile(int percent) const {
  const std::int64_t total = Total();
  assert(total > 0 && percent >= 1 && percent <= 100);
  // Nearest rank: the ceil(percent N / 100)-th input in order of staleness, in integers.
  const std::int64_t rank = (percent * total + 99) / 100;
  std::int64_t seen = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    seen += counts_[b];
    if (seen >= rank) return StalenessOf(b);
  }
  return kCap;
}

}  // namespace dsr::protocol
