#include "paper.hpp"

#include <cmath>
#include <sstream>

#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/scenario.hpp"

namespace dsr {

namespace {

TransitionMetrics Measure(const std::string& profile, double beta, double ramp_time) {
  ScenarioOptions o;  // grid:5x5, gamma = gamma_bar / 2, Zd = 0.02, dt = 7.5131e-4
  o.profile = profile;
  o.beta = beta;
  o.ramp_time = ramp_time;
  o.steps = 4000;
  const Scenario s = Scenario::Build(o);
  return ComputeMetrics(Simulate(s), s.zd());
}

std::string Fixed(double value, int digits) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

// "matches" within half a unit of the paper's last printed digit, else the relative difference.
std::string Compare(double paper, double ours, int digits) {
  if (std::abs(ours - paper) <= 0.5 * std::pow(10.0, -digits)) return "matches";
  const double percent = 100.0 * (ours - paper) / paper;
  return (percent > 0 ? "+" : "") + Fixed(percent, 1) + "%";
}

}  // namespace

PaperRampFit FitPaperRampTime() {
  PaperRampFit fit;
  fit.target_steps = std::llround(kPaperDsrSettlingTime / kPaperDt);
  // Not settled within the horizon counts as later than any step.
  const auto settling_steps = [](double ramp_time) {
    const TransitionMetrics m = Measure("ramp", kPaperBeta, ramp_time);
    return m.settled ? static_cast<double>(m.settling_steps) : 1e300;
  };
  fit.level = FindLevel(settling_steps, static_cast<double>(fit.target_steps), PaperRampFit::kLow,
                        PaperRampFit::kHigh, PaperRampFit::kTolerance);
  return fit;
}

std::string PaperTable() {
  ScenarioOptions base;
  const Scenario s = Scenario::Build(base);
  const PaperRampFit fit = FitPaperRampTime();
  const double tr = fit.ramp_time();
  const TransitionMetrics step0 = Measure("step", 0.0, tr), step1 = Measure("step", kPaperBeta, tr);
  const TransitionMetrics ramp0 = Measure("ramp", 0.0, tr), ramp1 = Measure("ramp", kPaperBeta, tr);
  const double zd = kPaperZd;

  std::ostringstream t;
  t << "Tr = " << Fixed(tr, 6) << " s\n\n";
  t << "The paper does not state the ramp time Tr of its sinusoidal-acceleration profile. Fitted: "
       "with DSR (beta = 0.95) the ramp response settles at the paper's k_Ts = "
    << fit.target_steps << " (T_s = " << FormatShort(kPaperDsrSettlingTime) << " s) for Tr in ["
    << Fixed(fit.level.first, 6) << ", " << Fixed(fit.level.last, 6)
    << "] s (bisection to " << FormatShort(PaperRampFit::kTolerance)
    << " s); the table uses its midpoint.";
  if (!fit.level.reached)
    t << " No Tr settles at exactly that step: the settling step jumps past it at Tr = "
      << Fixed(fit.level.first, 6) << " s.";
  t << "\n\n";
  t << "grid:5x5, gamma = gamma_bar/2 = " << Fixed(s.gains.gamma, 6) << ", beta = 0.95, Zd = 0.02, "
    << "dt = 7.5131e-4 s. Ramp: sinusoidal acceleration over Tr = " << Fixed(tr, 6)
    << " s. Delta values are printed as Zd * Delta, the form the "
       "paper's numbers match (the formula itself is Delta / Zd larger). The last column is "
       "(ours - paper) / paper for each of our profiles.\n\n";
  t << "| quantity | paper | ours, step | ours, ramp | ours vs paper |\n";
  t << "|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, double paper, int digits, double step, double ramp,
                 const std::string& versus) {
    t << "| " << name << " | " << Fixed(paper, digits) << " | " << Fixed(step, digits) << " | "
      << Fixed(ramp, digits) << " | " << versus << " |\n";
  };
  t << "| gamma_bar (Lemma 1) | 0.2763 | " << Fixed(s.gamma_bar, 4) << " | " << Fixed(s.gamma_bar, 4)
    << " | " << Compare(0.2763, s.gamma_bar, 4) << " |\n";
  row("k_Ts without DSR [steps]", 1331, 0, static_cast<double>(step0.settling_steps),
      static_cast<double>(ramp0.settling_steps),
      "step " + Compare(1331, static_cast<double>(step0.settling_steps), 0));
  row("T_s without DSR [s]", 1.0, 4, step0.settling_time, ramp0.settling_time,
      "step " + Compare(1.0, step0.settling_time, 4));
  row("T_s with DSR [s]", 0.4756, 4, step1.settling_time, ramp1.settling_time,
      "step " + Compare(0.4756, step1.settling_time, 4) + ", ramp " +
          Compare(0.4756, ramp1.settling_time, 4));
  row("Zd * Delta without DSR", 0.0103, 4, step0.delta_zd, ramp0.delta_zd,
      "step " + Compare(0.0103, step0.delta_zd, 4) + ", ramp " + Compare(0.0103, ramp0.delta_zd, 4));
  row("Zd * Delta with DSR", 0.0006, 4, step1.delta_zd, ramp1.delta_zd,
      "step " + Compare(0.0006, step1.delta_zd, 4) + ", ramp " + Compare(0.0006, ramp1.delta_zd, 4));
  row("Zd * Delta* without DSR [1/s]", 0.0103, 4, zd * step0.delta_star, zd * ramp0.delta_star,
      "step " + Compare(0.0103, zd * step0.delta_star, 4) + ", ramp " +
          Compare(0.0103, zd * ramp0.delta_star, 4));
  row("Zd * Delta* with DSR [1/s]", 0.0012, 4, zd * step1.delta_star, zd * ramp1.delta_star,
      "step " + Compare(0.0012, zd * step1.delta_star, 4) + ", ramp " +
          Compare(0.0012, zd * ramp1.delta_star, 4));
  const double paper_settling_ratio = 0.4756 / 1.0, paper_delta_ratio = 0.0012 / 0.0103;
  const double step_settling_ratio = step1.settling_time / step0.settling_time;
  const double ramp_settling_ratio = ramp1.settling_time / ramp0.settling_time;
  row("settling ratio T_s(DSR) / T_s(standard)", paper_settling_ratio, 3, step_settling_ratio,
      ramp_settling_ratio,
      "step " + Compare(paper_settling_ratio, step_settling_ratio, 3) + ", ramp " +
          Compare(paper_settling_ratio, ramp_settling_ratio, 3));
  const double step_delta_ratio = step1.delta_star / step0.delta_star;
  const double ramp_delta_ratio = ramp1.delta_star / ramp0.delta_star;
  row("Delta* ratio DSR / standard", paper_delta_ratio, 3, step_delta_ratio, ramp_delta_ratio,
      "step " + Compare(paper_delta_ratio, step_delta_ratio, 3) + ", ramp " +
          Compare(paper_delta_ratio, ramp_delta_ratio, 3));
  return t.str();
}

}  // namespace dsr
