// --impair's spec parser and the seeded dice behind the impaired transport.
#include "dsr/core/transport_impairment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "expect_text.hpp"

namespace dsr::test {
namespace {

TEST(ImpairmentSpec, EveryKeyIsOptional) {
  const TransportImpairment all = ParseImpairment("loss=0.2,delay=6,jitter=1.5,seed=42");
  EXPECT_EQ(all.loss, 0.2);
  EXPECT_EQ(all.delay_ms, 6.0);
  EXPECT_EQ(all.jitter_ms, 1.5);
  EXPECT_EQ(all.seed, 42u);
  EXPECT_TRUE(all.Delays());

  const TransportImpairment loss = ParseImpairment("loss=1");
  EXPECT_EQ(loss.loss, 1.0);
  EXPECT_EQ(loss.delay_ms, 0.0);
  EXPECT_EQ(loss.seed, 0u);
  EXPECT_FALSE(loss.Delays());

  const TransportImpairment delay = ParseImpairment("seed=18446744073709551615,delay=0.5");
  EXPECT_EQ(delay.delay_ms, 0.5);
  EXPECT_EQ(delay.seed, 18446744073709551615ull);
  EXPECT_EQ(delay.loss, 0.0);
}

TEST(ImpairmentSpec, WrittenBackItParsesTheSame) {
  const TransportImpairment a = ParseImpairment("jitter=2,delay=6,loss=0.25,seed=7");
  EXPECT_EQ(SpecOf(a), "loss=0.25,delay=6,jitter=2,seed=7");
  const TransportImpairment b = ParseImpairment(SpecOf(a));
  EXPECT_EQ(b.loss, a.loss);
  EXPECT_EQ(b.delay_ms, a.delay_ms);
  EXPECT_EQ(b.jitter_ms, a.jitter_ms);
  EXPECT_EQ(b.seed, a.seed);
}

TEST(ImpairmentSpec, BadSpecsSayWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"", "expected KEY=VALUE[,KEY=VALUE...] with keys loss, delay, jitter, seed, got ''"},
      {"loss", "expected KEY=VALUE with keys loss, delay, jitter, seed, got 'loss' in 'loss'"},
      {"=3", "expected KEY=VALUE with keys loss, delay, jitter, seed, got '=3' in '=3'"},
      {"loss=0.1,,delay=2", "expected KEY=VALUE with keys loss, delay, jitter, seed, got '' in 'loss=0.1,,delay=2'"},
      {"loss=0.1,", "expected KEY=VALUE after the last ',' in 'loss=0.1,'"},
      {"drop=0.1", "unknown key 'drop' (keys: loss, delay, jitter, seed)"},
      {"Loss=0.1", "unknown key 'Loss' (keys: loss, delay, jitter, seed)"},
      {"loss=1.5", "loss=1.5: expected a probability in [0, 1]"},
      {"loss=-0.1", "loss=-0.1: expected a probability in [0, 1]"},
      {"loss=nan", "loss=nan: expected a number"},
      {"loss=20%", "loss=20%: expected a number"},
      {"loss=", "loss=: expected a number"},
      {"delay=-1", "delay=-1: expected milliseconds in [0, 10000]"},
      {"delay=10001", "delay=10001: expected milliseconds in [0, 10000]"},
      {"delay=5ms", "delay=5ms: expected a number"},
      {"jitter=-2", "jitter=-2: expected milliseconds in [0, 10000]"},
      {"delay=2,jitter=3", "jitter=3 exceeds delay=2 (the delay is uniform in [delay - jitter, delay + jitter])"},
      {"jitter=1", "jitter=1 exceeds delay=0 (the delay is uniform in [delay - jitter, delay + jitter])"},
      {"seed=-1", "seed=-1: expected an unsigned 64-bit integer"},
      {"seed=1.5", "seed=1.5: expected an unsigned 64-bit integer"},
      {"seed=18446744073709551616", "seed=18446744073709551616: expected an unsigned 64-bit integer"},
      {"loss=0.1,loss=0.2", "loss given twice in 'loss=0.1,loss=0.2'"},
      {"loss=0.1\r", "loss=0.1\\r: expected a number"},
  };
  for (const auto& [spec, message] : cases) {
    const auto& s = spec;  // C++17 lambdas cannot capture a structured binding (clang refuses)
    EXPECT_EQ(InvalidArgumentMessage([&] { ParseImpairment(s); }), message) << spec;
  }
}

std::vector<DatagramFate> Fates(const TransportImpairment& impairment, std::uint64_t participant, int count) {
  ImpairmentDice dice(impairment, participant);
  std::vector<DatagramFate> fates;
  for (int i = 0; i < count; ++i) fates.push_back(dice.Next());
  return fates;
}

bool SameFates(const std::vector<DatagramFate>& a, const std::vector<DatagramFate>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const DatagramFate& x, const DatagramFate& y) {
    return x.dropped == y.dropped && x.delay_ms == y.delay_ms;
  });
}

TEST(ImpairmentDice, ASeedAndAParticipantGiveOneSequence) {
  const TransportImpairment impairment = ParseImpairment("loss=0.3,delay=6,jitter=2,seed=1");
  EXPECT_TRUE(SameFates(Fates(impairment, 3, 1000), Fates(impairment, 3, 1000)));
  EXPECT_FALSE(SameFates(Fates(impairment, 3, 1000), Fates(impairment, 4, 1000)));
  EXPECT_FALSE(SameFates(Fates(impairment, 3, 1000), Fates(ParseImpairment("loss=0.3,delay=6,jitter=2,seed=2"), 3, 1000)));
}

TEST(ImpairmentDice, LossIsTheFractionDropped) {
  for (double loss : {0.0, 0.05, 0.2, 0.5, 1.0}) {
    TransportImpairment impairment;
    impairment.loss = loss;
    impairment.seed = 9;
    const int count = 100000;
    int dropped = 0;
    for (const DatagramFate& fate : Fates(impairment, 1, count)) dropped += fate.dropped ? 1 : 0;
    // Binomial: 5 standard deviations of the fraction, and exact at 0 and 1.
    const double sigma = std::sqrt(loss * (1.0 - loss) / count);
    EXPECT_NEAR(static_cast<double>(dropped) / count, loss, 5.0 * sigma + 1e-12) << "loss " << loss;
  }
}

TEST(ImpairmentDice, DelaysAreUniformAroundTheMean) {
  const TransportImpairment impairment = ParseImpairment("delay=6,jitter=2,seed=5");
  const int count = 100000;
  double sum = 0.0, lo = 1e9, hi = -1e9;
  int below_mean = 0;
  for (const DatagramFate& fate : Fates(impairment, 2, count)) {
    EXPECT_FALSE(fate.dropped);
    sum += fate.delay_ms;
    lo = std::min(lo, fate.delay_ms);
    hi = std::max(hi, fate.delay_ms);
    below_mean += fate.delay_ms < 6.0 ? 1 : 0;
  }
  EXPECT_GE(lo, 4.0);
  EXPECT_LT(hi, 8.0);
  EXPECT_LT(lo, 4.01);  // the whole interval is reached
  EXPECT_GT(hi, 7.99);
  // Uniform on [4, 8): mean 6, standard deviation 4 / sqrt(12) per draw.
  EXPECT_NEAR(sum / count, 6.0, 5.0 * (4.0 / std::sqrt(12.0)) / std::sqrt(count));
  EXPECT_NEAR(static_cast<double>(below_mean) / count, 0.5, 5.0 * 0.5 / std::sqrt(count));
}

TEST(ImpairmentDice, WithoutJitterEveryDelayIsTheDelay) {
  for (const DatagramFate& fate : Fates(ParseImpairment("delay=6"), 7, 1000)) EXPECT_EQ(fate.delay_ms, 6.0);
  for (const DatagramFate& fate : Fates(ParseImpairment("delay=3,jitter=3"), 7, 1000)) EXPECT_GE(fate.delay_ms, 0.0);
}

TEST(ImpairmentDice, TheDelaysOfASeedDoNotDependOnTheLoss) {
  const auto lossless = Fates(ParseImpairment("delay=6,jitter=2,seed=3"), 1, 1000);
  const auto lossy = Fates(ParseImpairment("loss=0.5,delay=6,jitter=2,seed=3"), 1, 1000);
  for (size_t i = 0; i < lossy.size(); ++i)
    if (!lossy[i].dropped) {
      EXPECT_EQ(lossy[i].delay_ms, lossless[i].delay_ms) << i;
    }
}

// --impair's later phases: the link changes at given times after the first impaired datagram.
TEST(ImpairmentSpec, LaterPhasesChangeTheLinkAndReadBack) {
  const TransportImpairment i = ParseImpairment("delay=0,seed=4;at=3,delay=6;at=7.5,loss=0.1,delay=2,jitter=1");
  EXPECT_EQ(i.delay_ms, 0.0);
  EXPECT_EQ(i.seed, 4u);
  ASSERT_EQ(i.later.size(), 2u);
  EXPECT_EQ(i.later[0].at_s, 3.0);
  EXPECT_EQ(i.later[0].delay_ms, 6.0);
  EXPECT_EQ(i.later[0].loss, 0.0);
  EXPECT_EQ(i.later[1].at_s, 7.5);
  EXPECT_EQ(i.later[1].loss, 0.1);
  EXPECT_EQ(i.later[1].jitter_ms, 1.0);
  EXPECT_TRUE(i.Delays());
  EXPECT_TRUE(ParseImpairment("loss=0.1;at=2,delay=1").Delays()) << "a later phase's delay counts";
  const std::string written = SpecOf(i);
  EXPECT_EQ(written, "loss=0,delay=0,jitter=0,seed=4;at=3,loss=0,delay=6,jitter=0;at=7.5,loss=0.1,delay=2,jitter=1");
  EXPECT_EQ(SpecOf(ParseImpairment(written)), written);
}

TEST(ImpairmentSpec, BadPhasesSayWhatIsWrong) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"delay=1;", "expected a phase after the last ';' in 'delay=1;'"},
      {"delay=1;delay=6", "'delay=6': a later phase needs at=SECONDS"},
      {"delay=1;at=0,delay=6", "at=0: expected seconds in (0, 86400]"},
      {"delay=1;at=-2,delay=6", "at=-2: expected seconds in (0, 86400]"},
      {"delay=1;at=x,delay=6", "at=x: expected a number"},
      {"delay=1;at=5,delay=6;at=5,delay=2", "at=5: the phases' times must increase (after at=5)"},
      {"delay=1;at=5,delay=6;at=4,delay=2", "at=4: the phases' times must increase (after at=5)"},
      {"at=3,delay=1", "at=3: a later phase's only (after ';')"},
      {"delay=1;at=3,seed=2", "seed=2: the first phase's only (one seed for the run)"},
      {"delay=1;at=3,jitter=2", "jitter=2 exceeds delay=0 (the delay is uniform in [delay - jitter, delay + jitter])"},
      {"delay=1;;at=3,delay=2", "expected KEY=VALUE[,KEY=VALUE...] with keys at, loss, delay, jitter, got '' in "
                                "'delay=1;;at=3,delay=2'"},
      {"delay=1;at=3,drop=1", "unknown key 'drop' (keys: at, loss, delay, jitter)"},
  };
  for (const auto& [spec, message] : cases) {
    const std::string& s = spec;  // a structured binding is not a lambda's to capture in C++17
    EXPECT_EQ(InvalidArgumentMessage([&] { ParseImpairment(s); }), message) << spec;
  }
}

// The dice draw the same numbers whatever the phase; the phase in force at a datagram's time
// decides what they mean.
TEST(ImpairmentDice, ThePhaseInForceDecidesEachFate) {
  const TransportImpairment phased = ParseImpairment("delay=1,seed=6;at=2,delay=6;at=4,loss=1,delay=6");
  ImpairmentDice dice(phased, 3);
  for (int i = 0; i < 100; ++i) {
    const double t = 0.06 * i;  // 0 to 5.94 s
    const DatagramFate fate = dice.Next(t);
    if (t < 2.0) {
      EXPECT_FALSE(fate.dropped);
      EXPECT_EQ(fate.delay_ms, 1.0) << t;
    } else if (t < 4.0) {
      EXPECT_FALSE(fate.dropped);
      EXPECT_EQ(fate.delay_ms, 6.0) << t;
    } else {
      EXPECT_TRUE(fate.dropped) << t;
    }
  }
  // Before its first change a phased spec is its first phase, draw for draw.
  EXPECT_TRUE(SameFates(Fates(phased, 3, 500), Fates(ParseImpairment("delay=1,seed=6"), 3, 500)));
}

}  // namespace
}  // namespace dsr::test
