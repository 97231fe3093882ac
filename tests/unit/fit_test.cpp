// The bracketed searches of core/fit.hpp on targets whose answers are known in closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "dsr/core/fit.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

TEST(BisectBoundary, NarrowsToTheToleranceAroundTheBoundary) {
  const double boundary = 0.3;
  const Bracket b = BisectBoundary([&](double x) { return x >= boundary; }, 0.0, 1.0, 1e-9);
  EXPECT_LT(b.below, boundary);
  EXPECT_GE(b.above, boundary);
  EXPECT_LE(b.above - b.below, 1e-9);
}

TEST(BisectBoundary, RefusesAnUnbracketedBoundary) {
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] {
                         BisectBoundary([](double x) { return x > 2.0; }, 0.0, 1.0, 1e-6);
                       }),
                       "does not bracket the boundary"));
  EXPECT_THROW(BisectBoundary([](double x) { return x > 0.5; }, 0.0, 1.0, 0.0), std::invalid_argument);
}

TEST(BracketedRoot, FindsTheCubeRootOfTwoAndAFallingRoot) {
  EXPECT_NEAR(BracketedRoot([](double x) { return x * x * x; }, 2.0, 0.0, 2.0, 1e-10),
              std::cbrt(2.0), 1e-10);
  // Falling: cos(x) = 0.5 at pi / 3.
  EXPECT_NEAR(BracketedRoot([](double x) { return std::cos(x); }, 0.5, 0.0, 2.0, 1e-10),
              std::acos(0.5), 1e-10);
  EXPECT_THROW(BracketedRoot([](double x) { return x; }, 5.0, 0.0, 1.0, 1e-6), std::invalid_argument);
}

TEST(FindLevel, TheIntervalOfAnIntegerStepFunction) {
  // floor(1000 x^2) = 250 exactly for x in [0.5, sqrt(0.251)).
  const auto steps = [](double x) { return std::floor(1000.0 * x * x); };
  const LevelInterval level = FindLevel(steps, 250.0, 0.0, 1.0, 1e-9);
  EXPECT_TRUE(level.reached);
  EXPECT_NEAR(level.first, 0.5, 1e-9);
  EXPECT_NEAR(level.last, std::sqrt(0.251), 1e-9);
  EXPECT_EQ(steps(level.first), 250.0);
  EXPECT_EQ(steps(level.last), 250.0);
  EXPECT_NEAR(level.Midpoint(), 0.5 * (0.5 + std::sqrt(0.251)), 1e-9);
}

TEST(FindLevel, SaysWhenTheFunctionJumpsOverTheLevel) {
  // 2 floor(x) takes only even values: 3 is never reached; the jump is at x = 2.
  const LevelInterval level = FindLevel([](double x) { return 2.0 * std::floor(x); }, 3.0, 0.0, 5.0, 1e-9);
  EXPECT_FALSE(level.reached);
  EXPECT_NEAR(level.first, 2.0, 1e-9);
  EXPECT_EQ(level.first, level.last);
}

TEST(FindLevel, RefusesALevelOutsideTheBracket) {
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] {
                         FindLevel([](double x) { return std::floor(x); }, 7.0, 0.0, 5.0, 1e-6);
                       }),
                       "do not bracket it"));
}

}  // namespace
}  // namespace dsr::test
