// --beta adaptive (core/adaptive_beta.hpp): the rule on made-up summaries, the schedule CSV, and
// the simulator's adaptive run against its own replay and against fixed betas.
#include "dsr/core/adaptive_beta.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/tuning.hpp"

namespace dsr {
namespace {

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

Scenario Grid(const std::string& graph, int delay, bool adaptive, double beta = 0.0, long long steps = 400) {
  ScenarioOptions o;
  o.graph = graph;
  o.steps = steps;
  o.delay_steps = delay;
  o.beta = beta;
  o.adaptive_beta = adaptive;
  o.allow_unstable = true;  // the sweeps below run unstable betas too
  return Scenario::Build(o);
}

// Every agent's summary of `window` with all of its inputs `staleness` steps old.
std::vector<std::optional<StalenessSummary>> Uniform(const Scenario& s, long long window, int staleness) {
  std::vector<std::optional<StalenessSummary>> out;
  for (const AgentRow& row : s.graph.rows()) {
    StalenessSummary summary{row.id, window, {}};
    summary.counts.steps.assign(32, 0);
    summary.counts.steps[static_cast<size_t>(staleness)] = s.adaptive_beta->window_steps * InputsPerUpdate(row);
    out.emplace_back(summary);
  }
  return out;
}

bool SameBits(const Trajectory& a, const Trajectory& b) {
  if (a.z.size() != b.z.size() || a.zs.size() != b.zs.size()) return false;
  for (size_t k = 0; k < a.z.size(); ++k)
    if (std::memcmp(a.z[k].data(), b.z[k].data(), a.z[k].size() * sizeof(double)) != 0) return false;
  return std::memcmp(a.zs.data(), b.zs.data(), a.zs.size() * sizeof(double)) == 0;
}

TEST(AdaptiveBetaRule, FreshInputsGiveTheUndelayedTunedBetaAtTheAnnouncedStep) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  EXPECT_EQ(rule.announced_beta(), 0.0);  // the start: the standard law
  const WindowVerdict v = rule.Decide(0, Uniform(s, 0, 0));
  ASSERT_EQ(v.kind, WindowVerdict::Kind::kSwitch);
  const auto eigenvalues = Eigenvalues(PinnedLaplacian(s.graph));
  EXPECT_EQ(v.announced->beta, BestBeta(eigenvalues, s.gains.gamma).beta);
  EXPECT_EQ(v.announced->announced_step, 5);
  EXPECT_EQ(v.announced->from_step, 10);  // the end of window 0 plus the lead
  EXPECT_EQ(v.announced->tuning_delay, 0);
  EXPECT_EQ(v.announced->inputs, 5 * 24 + 5);  // 24 links of grid:3x3 and the source
  // The same measurement again changes nothing; a late decision starts no earlier than asked.
  EXPECT_EQ(rule.Decide(1, Uniform(s, 1, 0)).kind, WindowVerdict::Kind::kSame);
  EXPECT_EQ(rule.schedule().size(), 2u);
}

TEST(AdaptiveBetaRule, AFixedDelayGivesTheDelayAwareTunedBetaWithinTheCeiling) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  const WindowVerdict v = rule.Decide(3, Uniform(s, 3, 2), 100);
  ASSERT_EQ(v.kind, WindowVerdict::Kind::kSwitch);
  const DelayedRecursion at_two(PinnedLaplacian(s.graph), 2);
  EXPECT_EQ(v.announced->beta, BestDelayedBeta(at_two, s.gains.gamma).beta);
  EXPECT_EQ(v.announced->tuning_delay, 2);
  EXPECT_LE(v.announced->radius, kAdaptiveRadiusCeiling);
  EXPECT_EQ(v.announced->from_step, 100);  // later than 4 * 5 + 5: the earliest step asked for
  EXPECT_EQ(v.announced->mean_staleness, 2.0);
}

TEST(AdaptiveBetaRule, ABetaTooHighForARareLongDelayIsLoweredUnderTheCeiling) {
  // Most inputs fresh, a few 6 steps old: the tuned beta of delay 0 (about 0.8) is unstable at
  // delay 6, so the choice must come down until every measured delay is inside the margin.
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  std::vector<std::optional<StalenessSummary>> summaries = Uniform(s, 0, 0);
  for (auto& summary : summaries) {
    const std::int64_t all = summary->counts.steps[0];
    summary->counts.steps[6] = all / 5;
    summary->counts.steps[0] = all - all / 5;
  }
  const WindowVerdict v = rule.Decide(0, summaries);
  ASSERT_EQ(v.kind, WindowVerdict::Kind::kSwitch);
  const Eigen::MatrixXd k = PinnedLaplacian(s.graph);
  const auto eigenvalues = Eigenvalues(k);
  EXPECT_LT(v.announced->beta, BestBeta(eigenvalues, s.gains.gamma).beta);
  for (int delay = 0; delay <= 6; ++delay)
    EXPECT_LE(DelayedRecursion(k, delay, eigenvalues).SpectralRadius(s.gains.gamma, v.announced->beta),
              kAdaptiveRadiusCeiling)
        << "delay " << delay;
}

// Delays of 2 and 3 steps alike: the mean wanders about 2.5 from window to window, and the rule
// must not announce the betas of D = 2 and D = 3 by turns.
TEST(AdaptiveBetaRule, AMeanDelayNearHalfWayDoesNotMakeItSwitchBackAndForth) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  const auto mixed = [&](long long window, int threes_in_ten) {
    std::vector<std::optional<StalenessSummary>> summaries = Uniform(s, window, 2);
    for (auto& summary : summaries) {
      const std::int64_t all = summary->counts.steps[2];
      summary->counts.steps[3] = all * threes_in_ten / 10;
      summary->counts.steps[2] = all - summary->counts.steps[3];
    }
    return summaries;
  };
  EXPECT_EQ(rule.Decide(0, mixed(0, 4)).kind, WindowVerdict::Kind::kSwitch);
  const size_t rows = rule.schedule().size();
  for (long long w = 1; w <= 6; ++w) {
    const WindowVerdict v = rule.Decide(w, mixed(w, w % 2 == 1 ? 6 : 4));
    EXPECT_EQ(v.kind, WindowVerdict::Kind::kSame) << "window " << w;
  }
  EXPECT_EQ(rule.schedule().size(), rows);
  EXPECT_EQ(rule.schedule().back().tuning_delay, 2);
  // A mean that moves well away does change the tuning delay.
  EXPECT_EQ(rule.Decide(7, Uniform(s, 7, 4)).kind, WindowVerdict::Kind::kSwitch);
  EXPECT_EQ(rule.schedule().back().tuning_delay, 4);
}

// A real-time source deciding several windows in one look gives them one earliest step: the
// switches must still take effect at increasing steps (a replay refuses anything else).
TEST(AdaptiveBetaRule, SwitchesDecidedTogetherTakeEffectAtIncreasingSteps) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  ASSERT_EQ(rule.Decide(0, Uniform(s, 0, 0), 500).kind, WindowVerdict::Kind::kSwitch);
  ASSERT_EQ(rule.Decide(1, Uniform(s, 1, 4), 500).kind, WindowVerdict::Kind::kSwitch);
  ASSERT_EQ(rule.Decide(2, Uniform(s, 2, 0), 500).kind, WindowVerdict::Kind::kSwitch);
  const BetaSchedule& schedule = rule.schedule();
  ASSERT_EQ(schedule.size(), 4u);
  EXPECT_EQ(schedule[1].from_step, 500);
  EXPECT_EQ(schedule[2].from_step, 501);
  EXPECT_EQ(schedule[3].from_step, 502);
  std::ostringstream csv;
  WriteBetaScheduleCsv(schedule, csv);
  EXPECT_EQ(ParseBetaSchedule(csv.str(), "s.csv").size(), 4u);
}

TEST(AdaptiveBetaRule, ASilentAgentKeepsTheLastBeta) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  ASSERT_EQ(rule.Decide(0, Uniform(s, 0, 0)).kind, WindowVerdict::Kind::kSwitch);
  const double before = rule.announced_beta();
  std::vector<std::optional<StalenessSummary>> summaries = Uniform(s, 1, 2);
  summaries[4].reset();
  const WindowVerdict v = rule.Decide(1, summaries);
  EXPECT_EQ(v.kind, WindowVerdict::Kind::kMissing);
  EXPECT_TRUE(Contains(v.why, "from agent 5")) << v.why;
  EXPECT_EQ(rule.announced_beta(), before);
  EXPECT_EQ(rule.missing_windows(), 1);
  EXPECT_EQ(rule.dropped_summaries(), 0);
}

TEST(AdaptiveBetaRule, BadSummariesAreDroppedAndCounted) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  struct Case {
    const char* name;
    void (*spoil)(StalenessSummary&);
    const char* why;
  };
  const Case cases[] = {
      {"total", [](StalenessSummary& m) { m.counts.steps[0] += 1; }, "inputs, not"},
      {"negative", [](StalenessSummary& m) { m.counts.steps[3] = -1; }, "negative count"},
      {"window", [](StalenessSummary& m) { m.window = 7; }, "of window 7, not 0"},
      {"agent", [](StalenessSummary& m) { m.agent = 2; }, "names agent 2"},
      {"buckets", [](StalenessSummary& m) { m.counts.steps.resize(5); }, "5 staleness buckets"},
  };
  long long dropped = 0;
  for (const Case& c : cases) {
    std::vector<std::optional<StalenessSummary>> summaries = Uniform(s, 0, 2);
    c.spoil(*summaries[0]);
    const WindowVerdict v = rule.Decide(0, summaries);
    EXPECT_EQ(v.kind, WindowVerdict::Kind::kBad) << c.name;
    EXPECT_TRUE(Contains(v.why, c.why)) << c.name << ": " << v.why;
    EXPECT_EQ(rule.dropped_summaries(), ++dropped) << c.name;
    EXPECT_EQ(rule.announced_beta(), 0.0) << c.name;
  }
}

TEST(BetaSchedule, CsvRoundTripsBitForBit) {
  BetaSchedule schedule{{0, 0.0}, {10, 0.52904507141344859, 5, 0, 405, 1.4, 1.55, 0.0, 2, 0.9978427840446038},
                        {25, 0.1 + 0.2, 20, 3, 405, 2.0, 2.0, 0.125, 2, 0.99}};
  std::ostringstream csv;
  WriteBetaScheduleCsv(schedule, csv);
  const BetaSchedule back = ParseBetaSchedule(csv.str(), "s.csv");
  ASSERT_EQ(back.size(), schedule.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].from_step, schedule[i].from_step);
    EXPECT_EQ(std::memcmp(&back[i].beta, &schedule[i].beta, sizeof(double)), 0);
    EXPECT_EQ(back[i].window, schedule[i].window);
    EXPECT_EQ(back[i].loss, schedule[i].loss);
  }
  EXPECT_EQ(BetaAt(back, 9, 0.7), 0.0);
  EXPECT_EQ(BetaAt(back, 10, 0.7), schedule[1].beta);
  EXPECT_EQ(BetaAt(ParseBetaSchedule("from_step,beta\n# hand-written\n\n5,0.5\n", "h.csv"), 4, 0.7), 0.7);
}

TEST(BetaSchedule, BadFilesNameTheLine) {
  const std::pair<const char*, const char*> cases[] = {
      {"step,t\n0,1\n", "b.csv:1: expected the header"},
      {"from_step,beta\n0,0.5\nx,0.5\n", "b.csv:3: from_step: expected an integer, got 'x'"},
      {"from_step,beta\n0,0.5\n0,0.6\n", "b.csv:3: from_step 0 is not after the previous row's 0"},
      {"from_step,beta\n0,-0.5\n", "b.csv:2: beta: must be >= 0"},
      {"from_step,beta\n0,nan\n", "b.csv:2: beta: expected a finite number, got 'nan'"},
      {"from_step,beta\n-3,0.5\n", "b.csv:2: from_step: must be >= 0"},
      {"from_step,beta\n7\n", "b.csv:2: expected 2 to 10 comma-separated fields, got 1"},
      {"from_step,beta\n", "b.csv:1: no schedule row"},
      {"", "b.csv:1: no schedule row"},
  };
  for (const auto& [text, message] : cases) {
    try {
      ParseBetaSchedule(text, "b.csv");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind(message, 0), 0u) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

TEST(AdaptiveSimulation, EqualsTheReplayOfItsScheduleBitForBit) {
  for (int delay : {0, 2}) {
    const Scenario adaptive = Grid("grid:3x3", delay, true);
    BetaSchedule schedule;
    const Trajectory t = Simulate(adaptive, &schedule);
    ASSERT_GE(schedule.size(), 2u) << "delay " << delay;
    Scenario replay = Grid("grid:3x3", delay, false, schedule.front().beta);
    replay.beta_schedule = schedule;
    BetaSchedule replayed;
    EXPECT_TRUE(SameBits(Simulate(replay, &replayed), t)) << "delay " << delay;
    EXPECT_EQ(replayed.size(), schedule.size());
    // Not the trajectory of beta 0 throughout: the switch did something.
    EXPECT_FALSE(SameBits(Simulate(Grid("grid:3x3", delay, false, 0.0)), t));
  }
}

TEST(AdaptiveSimulation, AFixedBetaScheduleOfOneRowIsThatBeta) {
  Scenario replay = Grid("grid:3x3", 2, false, 0.4);
  replay.beta_schedule = {{0, 0.4}};
  EXPECT_TRUE(SameBits(Simulate(replay), Simulate(Grid("grid:3x3", 2, false, 0.4))));
}

// Done-when (1) in the model: lockstep grid:5x5 with --delay-steps 2, the adaptive run within
// 1.1 times the best fixed beta of a 0.02 sweep (docs/delay.md: 0.52 settles at 1872).
TEST(AdaptiveSimulation, SettlesWithinTenPercentOfTheBestFixedBetaAtDelayTwo) {
  const long long steps = 3000;
  const TransitionMetrics adaptive = ComputeMetrics(Simulate(Grid("grid:5x5", 2, true, 0.0, steps)), kPaperZd);
  ASSERT_TRUE(adaptive.settled);
  long long best = -1;
  for (int i = 0; i < 50; ++i) {
    const TransitionMetrics m = ComputeMetrics(Simulate(Grid("grid:5x5", 2, false, 0.02 * i, steps)), kPaperZd);
    if (m.settled && (best < 0 || m.settling_steps < best)) best = m.settling_steps;
  }
  ASSERT_GT(best, 0);
  EXPECT_LE(static_cast<double>(adaptive.settling_steps), 1.1 * static_cast<double>(best))
      << "adaptive " << adaptive.settling_steps << ", best fixed " << best;
}

// Done-when (3) in the model: no delay, within 1.1 times the fixed tuned beta.
TEST(AdaptiveSimulation, SettlesWithinTenPercentOfTheTunedBetaWithoutDelay) {
  const Scenario adaptive = Grid("grid:5x5", 0, true);
  const TransitionMetrics a = ComputeMetrics(Simulate(adaptive), kPaperZd);
  const double tuned = BestBeta(Eigenvalues(PinnedLaplacian(adaptive.graph)), adaptive.gains.gamma).beta;
  const TransitionMetrics f = ComputeMetrics(Simulate(Grid("grid:5x5", 0, false, tuned)), kPaperZd);
  ASSERT_TRUE(a.settled && f.settled);
  EXPECT_LE(static_cast<double>(a.settling_steps), 1.1 * static_cast<double>(f.settling_steps))
      << "adaptive " << a.settling_steps << ", tuned " << f.settling_steps;
}

TEST(AdaptiveScenario, IsPartOfTheFingerprintAndStartsAtTheStandardLaw) {
  const Scenario adaptive = Grid("grid:3x3", 0, true, 0.0);
  const Scenario fixed = Grid("grid:3x3", 0, false, 0.0);
  EXPECT_EQ(adaptive.gains.beta, 0.0);
  EXPECT_NE(adaptive.Fingerprint(), fixed.Fingerprint());
  ScenarioOptions o;
  o.adaptive_beta = true;
  o.adaptive.window_steps = 0;
  try {
    Scenario::Build(o);
    ADD_FAILURE() << "window 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "--beta-window: expected 1..100000 steps, got 0")) << e.what();
  }
}

// Real time (SetRealTime): a VM stall, seen through the windows of the on-time updates, neither
// makes the rule tune a delay it did not prepare nor leaves a timid beta after it; a delay that
// really grew beyond the bound chooses the standard law; a window of fewer on-time updates than W
// is taken, one with none is missing.
TEST(AdaptiveBetaRule, RealTimeABoundedRuleIsRobustToAStallAndFollowsAGrownDelay) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  rule.Prepare(4);
  rule.SetRealTime(4, 4, 1);  // each window on its own
  const WindowVerdict fresh = rule.Decide(0, Uniform(s, 0, 2));
  ASSERT_EQ(fresh.kind, WindowVerdict::Kind::kSwitch);
  const double tuned = fresh.announced->beta;
  EXPECT_EQ(fresh.announced->tuning_delay, 2);
  // A stall: 3% of the window's inputs 58 steps old (capped at 32). Counted as lost: no delay
  // beyond the bound is tuned (that took seconds), the beta stays.
  std::vector<std::optional<StalenessSummary>> stall = Uniform(s, 1, 2);
  long long total = 0;
  for (const auto& summary : stall) total += summary->counts.Total();
  const long long old = total * 3 / 100;
  stall[0]->counts.steps[2] -= old;
  stall[0]->counts.capped += old;
  EXPECT_EQ(rule.Decide(1, stall).kind, WindowVerdict::Kind::kSame);
  // Every input of a window 20 steps old (the delay grew, or a long stall with on-time updates):
  // beyond the bound, the standard law; the next window of 2-step inputs tunes again.
  const WindowVerdict grown = rule.Decide(2, Uniform(s, 2, 20));
  ASSERT_EQ(grown.kind, WindowVerdict::Kind::kSwitch);
  EXPECT_EQ(grown.announced->beta, 0.0);
  EXPECT_EQ(grown.announced->tuning_delay, -1);
  EXPECT_EQ(grown.announced->mean_staleness, 20.0);
  const WindowVerdict back = rule.Decide(3, Uniform(s, 3, 2));
  ASSERT_EQ(back.kind, WindowVerdict::Kind::kSwitch);
  EXPECT_EQ(back.announced->beta, tuned) << "a timid beta outlived the stall";
  // Late updates left out: 3 of the 5 updates counted is a summary; 0 of 5 in every agent is a
  // window without a measurement; 7 inputs of an agent with 4 a bad one.
  const auto partial = [&](long long window) {
    std::vector<std::optional<StalenessSummary>> three = Uniform(s, window, 2);
    for (auto& summary : three) summary->counts.steps[2] = summary->counts.steps[2] * 3 / 5;
    return three;
  };
  EXPECT_EQ(rule.Decide(4, partial(4)).kind, WindowVerdict::Kind::kSame);
  std::vector<std::optional<StalenessSummary>> none = Uniform(s, 5, 2);
  for (auto& summary : none) summary->counts.steps[2] = 0;
  EXPECT_EQ(rule.Decide(5, none).kind, WindowVerdict::Kind::kMissing);
  EXPECT_EQ(rule.missing_windows(), 1);
  std::vector<std::optional<StalenessSummary>> odd = Uniform(s, 6, 2);
  odd[4]->counts.steps[2] = InputsPerUpdate(s.graph.row(5)) + 3;
  EXPECT_EQ(rule.Decide(6, odd).kind, WindowVerdict::Kind::kBad);
  EXPECT_EQ(rule.dropped_summaries(), 1);
  // In lockstep (no SetRealTime) the short window is bad, as before.
  AdaptiveBetaRule lockstep = MakeAdaptiveBetaRule(s);
  EXPECT_EQ(lockstep.Decide(0, partial(0)).kind, WindowVerdict::Kind::kBad);
}

// Real time merges a window with the measured ones before it: fresh inputs after a window of
// 2-step ones measure a mean of 1, and a delay past the tuned ones takes the ceiling's beta.
TEST(AdaptiveBetaRule, RealTimeMergesTheLastWindowsAndTunesNoDelayMidRun) {
  const Scenario s = Grid("grid:3x3", 0, true);
  AdaptiveBetaRule rule = MakeAdaptiveBetaRule(s);
  rule.Prepare(2, 6);
  rule.SetRealTime(2, 6, 2);
  ASSERT_EQ(rule.Decide(0, Uniform(s, 0, 2)).announced->tuning_delay, 2);
  const WindowVerdict one = rule.Decide(1, Uniform(s, 1, 0));
  ASSERT_EQ(one.kind, WindowVerdict::Kind::kSwitch);
  EXPECT_NEAR(one.announced->mean_staleness, 1.0, 0.3);  // the oldest 5% counted as lost, at the cap
  long long window_inputs = 0;
  for (const auto& summary : Uniform(s, 1, 0)) window_inputs += summary->counts.Total();
  EXPECT_EQ(one.announced->inputs, 2 * window_inputs);
  EXPECT_EQ(one.announced->tuning_delay, 1);
  AdaptiveBetaRule check = MakeAdaptiveBetaRule(s);
  const WindowVerdict at_one = check.Decide(0, Uniform(s, 0, 1));
  EXPECT_LT(one.announced->beta, at_one.announced->beta);  // lowered under the ceiling at delay 2
  EXPECT_LE(one.announced->radius, kAdaptiveRadiusCeiling);
  // Windows of 5-step inputs, past the tuned bound (2) once two are merged: the largest beta
  // under the ceiling at 5, no lower than the tuned one at 5, with no tuning at 5 done.
  rule.Decide(2, Uniform(s, 2, 5));
  rule.Decide(3, Uniform(s, 3, 5));
  EXPECT_EQ(rule.Decide(4, Uniform(s, 4, 5)).kind, WindowVerdict::Kind::kSame);
  AdaptiveBetaRule lockstep = MakeAdaptiveBetaRule(s);
  lockstep.Prepare(6);
  EXPECT_GE(rule.announced_beta(), lockstep.Decide(0, Uniform(s, 0, 5)).announced->beta);
  EXPECT_GT(rule.announced_beta(), 0.0);
  EXPECT_LE(rule.schedule().back().radius, kAdaptiveRadiusCeiling);
}

}  // namespace
}  // namespace dsr
