#include "dsr/core/fit.hpp"

#include <cmath>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

Bracket BisectBoundary(const std::function<bool(double)>& is_past, double low, double high,
                       double tolerance) {
  if (!(tolerance > 0.0)) throw std::invalid_argument("bisection: the tolerance must be positive");
  if (is_past(low) || !is_past(high))
    throw std::invalid_argument("bisection: [" + FormatShort(low) + ", " + FormatShort(high) +
                                "] does not bracket the boundary");
  Bracket b{low, high};
  while (std::abs(b.above - b.below) > tolerance) {
    const double middle = 0.5 * (b.below + b.above);
    if (middle == b.below || middle == b.above) break;  // no double between them
    (is_past(middle) ? b.above : b.below) = middle;
  }
  return b;
}

double BracketedRoot(const std::function<double(double)>& f, double target, double low,
                     double high, double tolerance) {
  const double at_low = f(low) - target, at_high = f(high) - target;
  if (at_low == 0.0) return low;
  if (at_high == 0.0) return high;
  if ((at_low < 0.0) == (at_high < 0.0))
    throw std::invalid_argument("root: f - " + FormatShort(target) + " has the same sign at " +
                                FormatShort(low) + " and " + FormatShort(high));
  // "Past" the root: f - target has the sign it has at `high`.
  const bool rising = at_high > 0.0;
  const Bracket b = BisectBoundary(
      [&](double x) { return rising ? f(x) - target >= 0.0 : f(x) - target <= 0.0; }, low, high,
      tolerance);
  return 0.5 * (b.below + b.above);
}

LevelInterval FindLevel(const std::function<double(double)>& f, double target, double low,
                        double high, double tolerance) {
  if (!(f(low) < target && f(high) > target))
    throw std::invalid_argument("level " + FormatShort(target) + ": f(" + FormatShort(low) +
                                ") = " + FormatShort(f(low)) + " and f(" + FormatShort(high) +
                                ") = " + FormatShort(f(high)) + " do not bracket it");
  const Bracket rise = BisectBoundary([&](double x) { return f(x) >= target; }, low, high, tolerance);
  LevelInterval level;
  level.first = rise.above;
  level.reached = f(rise.above) == target;
  if (!level.reached) {
    level.last = level.first;
    return level;
  }
  // Past the level: from rise.above, where f equals it, up to high, where f exceeds it.
  const Bracket leave =
      BisectBoundary([&](double x) { return f(x) > target; }, rise.above, high, tolerance);
  level.last = leave.below;
  return level;
}

}  // namespace dsr
