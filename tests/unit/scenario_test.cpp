// Scenario::Build: the checks on a user's options, Lemma 1's bound among them.
#include <gtest/gtest.h>

#include "dsr/core/number_format.hpp"
#include "dsr/core/scenario.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

ScenarioOptions WithGamma(double gamma, bool allow_unstable = false) {
  ScenarioOptions o;
  o.gamma = gamma;
  o.allow_unstable = allow_unstable;
  return o;
}

TEST(ScenarioBuild, DefaultsToHalfTheBound) {
  const Scenario s = Scenario::Build(ScenarioOptions{});
  EXPECT_NEAR(s.gamma_bar, 0.2763, 5e-5);
  EXPECT_EQ(s.gains.gamma, s.gamma_bar / 2.0);
  EXPECT_EQ(s.gains.beta, kPaperBeta);
  EXPECT_EQ(s.dt, kPaperDt);
  EXPECT_EQ(s.steps, 2000);
  EXPECT_EQ(s.zd(), kPaperZd);
  EXPECT_EQ(s.graph.size(), 25);
}

TEST(ScenarioBuild, RefusesGammaAtOrAboveTheBound) {
  const double gamma_bar = Scenario::Build(ScenarioOptions{}).gamma_bar;
  for (double gamma : {gamma_bar, 0.3, 5.0}) {
    const std::string message = InvalidArgumentMessage([&] { Scenario::Build(WithGamma(gamma)); });
    EXPECT_TRUE(Contains(message, "--gamma " + FormatShort(gamma)));
    EXPECT_TRUE(Contains(message, "gamma_bar = " + FormatExact(gamma_bar)));
    EXPECT_TRUE(Contains(message, "--allow-unstable"));
  }
  // Lemma 1 is the bound of the standard law; at beta = 0.95 so large a gamma diverges (the
  // stability check, delay_stability_test.cpp), so the standard law shows what the bound allows.
  ScenarioOptions below = WithGamma(0.999 * gamma_bar);
  below.beta = 0.0;
  EXPECT_EQ(Scenario::Build(below).gains.gamma, 0.999 * gamma_bar);
}

TEST(ScenarioBuild, AllowUnstableAcceptsGammaAboveTheBound) {
  const Scenario s = Scenario::Build(WithGamma(0.3, true));
  EXPECT_EQ(s.gains.gamma, 0.3);
  EXPECT_GT(s.gains.gamma, s.gamma_bar);
}

TEST(ScenarioBuild, RefusesBadOptionsNamingThem) {
  struct Bad {
    void (*edit)(ScenarioOptions&);
    const char* fragment;
  };
  const Bad cases[] = {
      {[](ScenarioOptions& o) { o.dt = 0.0; }, "--dt: must be a positive number of seconds"},
      {[](ScenarioOptions& o) { o.steps = 0; }, "--steps: must be in 1..100000000, got 0"},
      {[](ScenarioOptions& o) { o.beta = -0.1; }, "--beta: must be a finite value >= 0, got -0.1"},
      {[](ScenarioOptions& o) { o.gamma = -1.0; }, "--gamma: must be positive, got -1"},
      {[](ScenarioOptions& o) { o.zd = 0.0; }, "--zd: must be a finite non-zero value"},
      {[](ScenarioOptions& o) { o.profile = "wave"; }, "--profile: unknown profile 'wave'"},
      {[](ScenarioOptions& o) { o.graph = "grid:5"; }, "--graph grid:5: expected grid:RxC"},
  };
  for (const Bad& c : cases) {
    ScenarioOptions o;
    c.edit(o);
    EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(o); }), c.fragment));
  }
}

TEST(ScenarioFingerprint, ChangesWithWhatDecidesTheTrajectory) {
  const Scenario base = Scenario::Build(ScenarioOptions{});
  EXPECT_EQ(base.Fingerprint(), Scenario::Build(ScenarioOptions{}).Fingerprint());
  ScenarioOptions other_beta;
  other_beta.beta = 0.9;
  ScenarioOptions other_steps;
  other_steps.steps = 2001;
  EXPECT_NE(base.Fingerprint(), Scenario::Build(other_beta).Fingerprint());
  EXPECT_NE(base.Fingerprint(), Scenario::Build(other_steps).Fingerprint());
}

}  // namespace
}  // namespace dsr::test
