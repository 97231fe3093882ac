// Communication delay and loss: Simulate under a DeliveryModel against a model written here with
// plain loops and whole histories, the delay distribution's parser, the seeded draws, and the
// settling of the grid under delays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "dsr/core/delivery.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "expect_text.hpp"
#include "reference.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

constexpr double kZd = 0.02;

// The model, from its definition: agent i at step k uses, of each in-neighbour j and of the
// source, the sample of the newest step m <= k with m + delay(i, j, m) <= k (step 0 always
// held); its own Z_i[k], Z_i[k-1] and v_i[k-1] are its own. Every Z[m] and Zs[m] is kept.
Trajectory ModelReference(const Scenario& s) {
  const int n = s.graph.size();
  std::vector<std::vector<double>> z{s.graph.initial()};  // z[m][i - 1]
  std::vector<double> zs{s.profile.At(0, s.dt)};
  std::vector<double> z_prev = s.graph.initial(), v_prev(static_cast<size_t>(n), 0.0);
  auto newest = [&](int receiver, int sender, long long k) {
    for (long long m = k; m > 0; --m) {
      const auto delay = s.delivery.DelayOf(receiver, sender, m);
      if (delay && m + *delay <= k) return m;
    }
    return 0LL;
  };
  for (long long k = 0; k < s.steps; ++k) {
    std::vector<double> next(static_cast<size_t>(n));
    for (int i = 1; i <= n; ++i) {
      const AgentRow& row = s.graph.row(i);
      const auto me = static_cast<size_t>(i - 1);
      double sum = 0.0;
      for (const InLink& link : row.in)
        sum += link.weight * z[static_cast<size_t>(newest(i, link.from, k))][static_cast<size_t>(link.from - 1)];
      const double own = z[static_cast<size_t>(k)][me];
      const double g = s.gains.gamma, b = s.gains.beta;
      const double v = g * (row.SelfWeight() * own - sum);
      const double vp = k == 0 ? v : v_prev[me];
      double value = own - (v + b * (v - vp)) + b * (own - z_prev[me]);
      if (row.source_weight != 0.0) value += g * row.source_weight * zs[static_cast<size_t>(newest(i, 0, k))];
      next[me] = value;
      v_prev[me] = v;
      z_prev[me] = own;
    }
    z.push_back(next);
    zs.push_back(s.profile.At(k + 1, s.dt));
  }
  Trajectory t;
  t.dt = s.dt;
  t.z = z;
  t.zs = zs;
  return t;
}

::testing::AssertionResult SameBits(const Trajectory& a, const Trajectory& b) {
  if (a.z.size() != b.z.size()) return ::testing::AssertionFailure() << "lengths differ";
  for (size_t k = 0; k < a.z.size(); ++k)
    for (size_t i = 0; i < a.z[k].size(); ++i)
      if (std::memcmp(&a.z[k][i], &b.z[k][i], sizeof(double)) != 0)
        return ::testing::AssertionFailure()
               << "Z_" << i + 1 << "[" << k << "]: " << a.z[k][i] << " vs " << b.z[k][i];
  return ::testing::AssertionSuccess();
}

Scenario WithDelivery(const Graph& graph, double beta, DeliveryModel delivery, long long steps = 600) {
  Scenario s = MakeScenarioAtFraction(graph, 0.5, beta, SourceProfile::Step(kZd), steps);
  s.delivery = std::move(delivery);
  return s;
}

DeliveryModel Fixed(int delay) {
  DeliveryModel d;
  d.delay_steps = delay;
  return d;
}

Graph Directed6() { return Graph::LoadFile(DSR_TEST_DATA "/directed6.txt"); }

TEST(DelayedSimulate, ImmediateDeliveryIsTheModelBitForBit) {
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()})
    EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.95, DeliveryModel{})), ModelReference(WithDelivery(g, 0.95, DeliveryModel{}))));
}

TEST(DelayedSimulate, ADistributionOfDelayZeroGivesTheUndelayedBits) {
  DeliveryModel always_now;
  always_now.delay_pmf = {1.0};
  ASSERT_FALSE(always_now.Immediate());  // so Simulate takes the delivered path
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()})
    EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.95, always_now)), Simulate(WithDelivery(g, 0.95, DeliveryModel{}))));
}

TEST(DelayedSimulate, FixedDelaysAreTheModelBitForBit) {
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()})
    for (int delay : {1, 2, 4}) {
      const Scenario s = WithDelivery(g, 0.5, Fixed(delay));
      const Trajectory t = Simulate(s);
      EXPECT_TRUE(SameBits(t, ModelReference(s))) << g.name() << ", D = " << delay;
      EXPECT_FALSE(SameBits(t, Simulate(WithDelivery(g, 0.5, DeliveryModel{}))));
    }
}

TEST(DelayedSimulate, LossIsTheModelBitForBit) {
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()})
    for (int delay : {0, 2}) {
      DeliveryModel lossy = Fixed(delay);
      lossy.loss = 0.3;
      lossy.seed = 7;
      EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.5, lossy)), ModelReference(WithDelivery(g, 0.5, lossy))))
          << g.name() << ", D = " << delay;
    }
}

TEST(DelayedSimulate, ADelayDistributionIsTheModelBitForBit) {
  DeliveryModel random;
  random.delay_pmf = {0.2, 0.5, 0.0, 0.3};
  random.seed = 11;
  for (const Graph& g : {Graph::Grid(5, 5), Directed6()}) {
    EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.5, random)), ModelReference(WithDelivery(g, 0.5, random))));
    DeliveryModel lossy = random;
    lossy.loss = 0.2;
    EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.5, lossy)), ModelReference(WithDelivery(g, 0.5, lossy))));
  }
}

TEST(DelayedSimulate, OtherSeedsDrawOtherLosses) {
  DeliveryModel a = Fixed(0), b = Fixed(0);
  a.loss = b.loss = 0.3;
  a.seed = 1;
  b.seed = 2;
  const Graph g = Graph::Grid(5, 5);
  EXPECT_FALSE(SameBits(Simulate(WithDelivery(g, 0.5, a)), Simulate(WithDelivery(g, 0.5, b))));
  EXPECT_TRUE(SameBits(Simulate(WithDelivery(g, 0.5, a)), Simulate(WithDelivery(g, 0.5, a))));
}

// The draws as the header defines them: SplitMix64 chained over seed, receiver, sender, step and
// the purpose (1 loss, 2 delay), the top 53 bits as a fraction.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
double Draw(std::uint64_t seed, std::uint32_t receiver, std::uint32_t sender, std::uint64_t step, std::uint64_t purpose) {
  std::uint64_t x = Mix(Mix(Mix(Mix(Mix(seed) ^ receiver) ^ sender) ^ step) ^ purpose);
  return static_cast<double>(x >> 11) / 9007199254740992.0;
}

TEST(DeliveryModelDraws, AreTheDocumentedGeneratorOnEveryPlatform) {
  DeliveryModel d;
  d.loss = 0.25;
  d.delay_pmf = {0.5, 0.25, 0.25};
  d.seed = 42;
  for (std::uint32_t receiver = 1; receiver <= 5; ++receiver)
    for (std::uint32_t sender = 0; sender <= 5; ++sender)
      for (std::uint64_t step = 1; step <= 40; ++step) {
        const auto delay = d.DelayOf(static_cast<int>(receiver), static_cast<int>(sender), static_cast<std::int64_t>(step));
        const bool lost = Draw(42, receiver, sender, step, 1) < 0.25;
        ASSERT_EQ(!delay.has_value(), lost);
        if (lost) continue;
        const double u = Draw(42, receiver, sender, step, 2);
        EXPECT_EQ(*delay, u < 0.5 ? 0 : u < 0.75 ? 1 : 2);
      }
}

TEST(DeliveryModelDraws, FollowTheLossAndTheDistribution) {
  DeliveryModel d;
  d.loss = 0.1;
  d.delay_pmf = {0.6, 0.0, 0.4};
  std::map<int, int> count;
  int lost = 0;
  const int draws = 200000;
  for (int step = 1; step <= draws; ++step) {
    const auto delay = d.DelayOf(3, 4, step);
    if (delay) ++count[*delay];
    else ++lost;
  }
  EXPECT_NEAR(lost / double(draws), 0.1, 0.005);
  EXPECT_EQ(count.count(1), 0u);
  EXPECT_NEAR(count[0] / double(draws - lost), 0.6, 0.005);
  EXPECT_NEAR(count[2] / double(draws - lost), 0.4, 0.005);
  EXPECT_EQ(d.DelayOf(3, 4, 0), std::optional<int>(0));  // step 0 is known to all
  EXPECT_EQ(d.MinDelay(), 0);
  EXPECT_EQ(d.MaxDelay(), 2);
  EXPECT_DOUBLE_EQ(d.MeanDelay(), 0.8);
}

TEST(DelayDistribution, ParsesProbabilitiesByLineOrByDelay) {
  EXPECT_EQ(DeliveryModel::ParseDelayDistribution("# delays\n0.5\n\n0.25   # one step\n0.25\n", "d.txt"),
            (std::vector<double>{0.5, 0.25, 0.25}));
  EXPECT_EQ(DeliveryModel::ParseDelayDistribution("3 0.75\n1 0.25\n", "d.txt"),
            (std::vector<double>{0.0, 0.25, 0.0, 0.75}));
  EXPECT_EQ(DeliveryModel::ParseDelayDistribution("0.5\n0.5\n0\n", "d.txt"), (std::vector<double>{0.5, 0.5}));
}

TEST(DelayDistribution, RefusesBadFilesNamingTheLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"0.5\n-0.1\n0.6\n", "d.txt:2: probability must be >= 0, got -0.1"},
      {"0.5\n0.4\n", "d.txt:2: the probabilities sum to 0.90000000000000002, not 1"},
      {"0.5\nhalf\n", "d.txt:2: probability: bad number 'half'"},
      {"1 0.5\n1 0.5\n", "d.txt:2: delay 1 already given on line 1"},
      {"0.5\n1 0.5\n", "d.txt:2: mixes 'p' lines and 'delay p' lines"},
      {"1.5 1\n", "d.txt:1: delay must be a whole number of steps in 0..64, got 1.5"},
      {"1 2 3\n", "d.txt:1: expected 'p' or 'delay p'"},
      {"# nothing\n", "d.txt: no probabilities"},
  };
  for (const auto& [text, message] : cases) {
    const char* const t = text;  // C++17 lambdas cannot capture a structured binding (clang refuses)
    EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { DeliveryModel::ParseDelayDistribution(t, "d.txt"); }), message));
  }
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { DeliveryModel::LoadDelayDistribution("/nonexistent/d.txt"); }),
                       "/nonexistent/d.txt: cannot open delay distribution file"));
}

TEST(DelayOptions, AreCheckedAndPartOfTheFingerprint) {
  ScenarioOptions o;
  o.beta = 0.0;
  const std::uint64_t undelayed = Scenario::Build(o).Fingerprint();
  o.delay_steps = 1;
  const Scenario delayed = Scenario::Build(o);
  EXPECT_EQ(delayed.delivery.delay_steps, 1);
  EXPECT_NE(delayed.Fingerprint(), undelayed);
  o.delay_steps = 0;
  o.loss = 0.1;
  const std::uint64_t lossy = Scenario::Build(o).Fingerprint();
  EXPECT_NE(lossy, undelayed);
  o.seed = 2;
  EXPECT_NE(Scenario::Build(o).Fingerprint(), lossy);
  ScenarioOptions bad;
  bad.delay_steps = 65;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(bad); }), "--delay-steps: expected 0..64, got 65"));
  bad.delay_steps = 0;
  bad.loss = 1.0;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(bad); }), "--loss: must be a probability in [0, 1), got 1"));
  TempDir dir;
  const std::string file = dir.Write("delays.txt", "0.5\n0.6\n");
  bad.loss = 0.0;
  bad.delay_dist = file;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(bad); }), file + ":2: the probabilities sum to"));
  bad.delay_dist = dir.Write("good.txt", "0.5\n0.5\n");
  bad.delay_steps = 2;
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Scenario::Build(bad); }), "--delay-dist: a distribution of delays replaces --delay-steps 2"));
}

// The settling of the step response on grid:5x5 at gamma_bar / 2, D steps late.
TransitionMetrics GridSettling(int delay, double beta, long long steps = 4000) {
  ScenarioOptions o;
  o.beta = beta;
  o.delay_steps = delay;
  o.steps = steps;
  o.allow_unstable = true;
  const Scenario s = Scenario::Build(o);
  return ComputeMetrics(Simulate(s), s.zd());
}

TEST(DelayedGrid, SettlesAsMeasuredIndependently) {
  // grid:5x5, step, gamma = gamma_bar / 2: 1366 / 1974 / 2582 steps for the standard law at
  // D = 0 / 1 / 2; beta = 0.95 settles in 151 steps undelayed and never one step late.
  const struct {
    int delay;
    double beta;
    long long settling;  // 0: never
  } cases[] = {{0, 0.0, 1366}, {1, 0.0, 1974}, {2, 0.0, 2582}, {0, 0.95, 151}, {1, 0.95, 0}};
  for (const auto& c : cases) {
    const TransitionMetrics m = GridSettling(c.delay, c.beta);
    EXPECT_EQ(m.settled, c.settling != 0) << "D = " << c.delay << ", beta = " << c.beta;
    if (c.settling != 0) {
      EXPECT_EQ(m.settling_steps, c.settling) << "D = " << c.delay << ", beta = " << c.beta;
    }
  }
}

}  // namespace
}  // namespace dsr::test
