// --delay-dist with a real-time run's monitor JSON: the parser of its staleness histogram, the
// mapping from staleness to the model's delays and loss, and the mapping's inverse, the model's
// own staleness (DelayLine), computed here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/core/delivery.hpp"
#include "dsr/core/measured_delay.hpp"
#include "dsr/core/scenario.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

// The histogram as the monitor writes it: "<=-1", "0", ..., "31", ">=32".
std::string HistogramJson(std::int64_t newer, const std::vector<std::int64_t>& steps, std::int64_t capped) {
  std::string json = "{\"<=-1\": " + std::to_string(newer);
  for (int s = 0; s < 32; ++s)
    json += ", \"" + std::to_string(s) + "\": " + std::to_string(s < static_cast<int>(steps.size()) ? steps[static_cast<size_t>(s)] : 0);
  return json + ", \">=32\": " + std::to_string(capped) + "}";
}

// A monitor JSON around it, keys as a real-time run's metrics.json has them.
std::string MonitorJson(const std::string& histogram) {
  return "{\n  \"n\": 9,\n  \"settled\": true,\n  \"mode\": \"realtime\",\n  \"staleness_mean_steps\": 1.5,\n"
         "  \"staleness_histogram_steps\": " + histogram + ",\n  \"fresh_input_fraction\": 0.5\n}\n";
}

StalenessCounts Counts(std::int64_t newer, const std::vector<std::int64_t>& steps, std::int64_t capped) {
  return ParseStalenessHistogram(MonitorJson(HistogramJson(newer, steps, capped)), "run.json");
}

void ExpectThrowsWith(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one with: " << fragment;
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), fragment)) << e.what();
  }
}

TEST(MeasuredDelay, ParsesTheMonitorsHistogram) {
  const StalenessCounts c = Counts(7, {100, 20, 3}, 2);
  EXPECT_EQ(c.cap, 32);
  EXPECT_EQ(c.newer, 7);
  ASSERT_EQ(c.steps.size(), 32u);
  EXPECT_EQ(c.steps[0], 100);
  EXPECT_EQ(c.steps[1], 20);
  EXPECT_EQ(c.steps[2], 3);
  EXPECT_EQ(c.steps[31], 0);
  EXPECT_EQ(c.capped, 2);
  EXPECT_EQ(c.Total(), 132);
  EXPECT_TRUE(LooksLikeJson(" \n{\"a\": 1}"));
  EXPECT_FALSE(LooksLikeJson("# delays\n0.5\n0.5\n"));
}

TEST(MeasuredDelay, RefusesAJsonWithoutTheHistogram) {
  ExpectThrowsWith([] { ParseStalenessHistogram("{\"n\": 9, \"settled\": true}", "lockstep.json"); },
                   "lockstep.json: no \"staleness_histogram_steps\" in this JSON");
}

TEST(MeasuredDelay, RefusesMalformedHistograms) {
  const std::string file = "run.json";
  auto parse = [&](const std::string& histogram) { return [=] { ParseStalenessHistogram(MonitorJson(histogram), file); }; };
  ExpectThrowsWith(parse("{\"0\": 5, \"1\": x}"), "run.json: staleness_histogram_steps: \"1\": expected a count");
  ExpectThrowsWith(parse("{\"0\": 5, \"1\": -3, \">=32\": 0}"), "\"1\": expected a count");
  ExpectThrowsWith(parse("{\"0\": 5, \"zero\": 3, \">=32\": 0}"), "unknown bucket \"zero\"");
  ExpectThrowsWith(parse("{\"0\": 5, \"0\": 3, \">=32\": 0}"), "bucket \"0\" given twice");
  ExpectThrowsWith(parse("{\"0\": 5, \"40\": 3, \">=32\": 0}"), "bucket \"40\" not below \">=32\"");
  ExpectThrowsWith(parse("{\"0\": 5, \"1\": 3}"), "no \">=N\" bucket");
  ExpectThrowsWith(parse("{\"0\": 0, \">=32\": 0}"), "counts no input at all");
  ExpectThrowsWith(parse("{}"), "an empty histogram");
  ExpectThrowsWith(parse("[1, 2]"), "expected '{'");
  ExpectThrowsWith([&] { ParseStalenessHistogram("{\"staleness_histogram_steps\": {\"0\": 5", file); },
                   "run.json: staleness_histogram_steps: expected '}' before the end");
}

TEST(MeasuredDelay, LockstepsStalenessIsTheDelayZero) {
  // Every input as fresh as lockstep's (staleness 0), or newer: the undelayed model.
  const MeasuredDelivery m = DeliveryFromStaleness(Counts(40, {1000}, 0), "run.json");
  EXPECT_EQ(m.delay_pmf, std::vector<double>{1.0});
  EXPECT_EQ(m.loss, 0.0);
  EXPECT_EQ(m.mean_staleness, 0.0);
}

TEST(MeasuredDelay, AFixedStalenessIsThatDelay) {
  for (int d : {1, 3, 8, 31}) {
    std::vector<std::int64_t> steps(static_cast<size_t>(d) + 1, 0);
    steps.back() = 500;
    const MeasuredDelivery m = DeliveryFromStaleness(Counts(0, steps, 0), "run.json");
    std::vector<double> expected(static_cast<size_t>(d) + 1, 0.0);
    expected.back() = 1.0;
    EXPECT_EQ(m.delay_pmf, expected) << "staleness " << d;
    EXPECT_EQ(m.loss, 0.0) << "staleness " << d;
    EXPECT_EQ(m.mean_staleness, d);
  }
}

TEST(MeasuredDelay, TheCappedBucketIsLost) {
  // 90% fresh, 10% 32 or more steps old: delay 0, and 10% of the deliveries never arrive.
  const MeasuredDelivery m = DeliveryFromStaleness(Counts(0, {900}, 100), "run.json");
  EXPECT_EQ(m.delay_pmf, std::vector<double>{1.0});
  EXPECT_NEAR(m.loss, 0.1, 1e-12);
  EXPECT_NEAR(m.mean_staleness, 3.2, 1e-12);
  ExpectThrowsWith([] { DeliveryFromStaleness(Counts(0, {}, 50), "old.json"); },
                   "old.json: every input is 32 or more steps old");
}

// The model's own staleness: over many (receiver, sender) lines, k minus the step of the sample
// At(k) gives, counted as the monitor counts it.
StalenessCounts ModelStaleness(const DeliveryModel& model, int lines, long long steps) {
  StalenessCounts c;
  c.steps.assign(32, 0);
  for (int line = 0; line < lines; ++line) {
    DelayLine delayed(model, 1 + line / 8, 1 + line % 8);
    for (long long k = 0; k < steps; ++k) {
      delayed.Push(k, 0.0);
      delayed.At(k);
      const long long stale = k - delayed.held_step();
      if (stale >= 32) ++c.capped;
      else ++c.steps[static_cast<size_t>(stale)];
    }
  }
  return c;
}

// The mapping inverts the model: the staleness of known delays and loss gives them back.
TEST(MeasuredDelay, RecoversTheDelaysAndLossThatMadeTheStaleness) {
  struct Case {
    std::vector<double> pmf;
    double loss;
  };
  for (const Case& c : {Case{{0.5, 0.3, 0.2}, 0.0}, Case{{0.0, 0.0, 0.7, 0.3}, 0.05}, Case{{1.0}, 0.3},
                        Case{{0.0, 0.6, 0.4}, 0.2}}) {
    DeliveryModel model;
    model.delay_pmf = c.pmf;
    model.loss = c.loss;
    model.seed = 7;
    const MeasuredDelivery m = DeliveryFromStaleness(ModelStaleness(model, 64, 4000), "model");
    EXPECT_NEAR(m.loss, c.loss, 0.01) << "loss " << c.loss;
    for (size_t d = 0; d < std::max(c.pmf.size(), m.delay_pmf.size()); ++d)
      EXPECT_NEAR(d < m.delay_pmf.size() ? m.delay_pmf[d] : 0.0, d < c.pmf.size() ? c.pmf[d] : 0.0, 0.01)
          << "delay " << d << ", loss " << c.loss;
  }
}

// Not the naive reading: a staleness histogram is not the delay distribution when newer samples
// overtake older ones. Delays 0 or 2 with equal odds: half the inputs fresh, and of the others,
// half (the step before's sample, arrived on time) one step old.
TEST(MeasuredDelay, StalenessIsNotTheDelayOfOneDelivery) {
  const MeasuredDelivery m = DeliveryFromStaleness(Counts(0, {500, 250, 250}, 0), "run.json");
  ASSERT_EQ(m.delay_pmf.size(), 3u);
  EXPECT_NEAR(m.delay_pmf[0], 0.5, 1e-12);
  EXPECT_NEAR(m.delay_pmf[1], 0.0, 1e-12);
  EXPECT_NEAR(m.delay_pmf[2], 0.5, 1e-12);
  EXPECT_EQ(m.loss, 0.0);
}

TEST(MeasuredDelay, AScenarioTakesAMonitorJson) {
  TempDir dir;
  const std::string path = dir.Write("metrics.json", MonitorJson(HistogramJson(5, {0, 0, 900}, 100)));
  ScenarioOptions o;
  o.graph = "grid:3x3";
  o.beta = 0.0;
  o.delay_dist = path;
  o.loss = 0.5;
  const Scenario s = Scenario::Build(o);
  // "<=-1" as delay 0. Of 1005 inputs, 1000 are at least 2 old and 100 of those at least 3
  // (the ">=32" bucket): a delivery arrives within 2 steps with probability 0.9, never otherwise.
  ASSERT_EQ(s.delivery.delay_pmf.size(), 3u);
  EXPECT_NEAR(s.delivery.delay_pmf[0], (5.0 / 1005.0) / 0.9, 1e-12);
  EXPECT_EQ(s.delivery.delay_pmf[1], 0.0);
  EXPECT_NEAR(s.delivery.delay_pmf[2], (0.9 - 5.0 / 1005.0) / 0.9, 1e-12);
  // The measured loss on top of --loss 0.5.
  EXPECT_NEAR(s.delivery.loss, 1.0 - 0.5 * 0.9, 1e-12);
  EXPECT_EQ(s.delivery.delay_source, path);
}

}  // namespace
}  // namespace dsr::test
