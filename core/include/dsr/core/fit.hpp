#pragma once
// Bracketed searches of one parameter: bisection, which needs nothing of f but a bracket, and so
// also finds where a step function (a settling step, an integer) reaches a level.
#include <functional>

namespace dsr {

/// Two points around a boundary: the predicate is false at `below` and true at `above`.
struct Bracket {
  double below = 0.0;
  double above = 0.0;
};

/// Bisection of [low, high] until it is at most `tolerance` wide, keeping is_past(below) false
/// and is_past(above) true. Throws std::invalid_argument unless is_past(low) is false and
/// is_past(high) true (the boundary is not bracketed) or if tolerance <= 0.
Bracket BisectBoundary(const std::function<bool(double)>& is_past, double low, double high,
                       double tolerance);

/// A root of f(x) - target in [low, high], where f(low) - target and f(high) - target have
/// opposite signs (or one is zero): the midpoint of the last bisection bracket, within
/// tolerance / 2 of a sign change of f - target.
double BracketedRoot(const std::function<double(double)>& f, double target, double low,
                     double high, double tolerance);

/// Where a nondecreasing step function equals a level: first and last are within `tolerance`
/// of the ends of {x : f(x) == target}, found by two bisections (f(x) >= target, f(x) > target).
struct LevelInterval {
  double first = 0.0;    ///< the smallest x found with f(x) == target (or the jump past it)
  double last = 0.0;     ///< the largest x found with f(x) == target
  bool reached = false;  ///< false: f jumps over target at `first`, and first == last
  double Midpoint() const { return 0.5 * (first + last); }
};

/// Needs f(low) < target < f(high); throws std::invalid_argument otherwise.
LevelInterval FindLevel(const std::function<double(double)>& f, double target, double low,
                        double high, double tolerance);

}  // namespace dsr
