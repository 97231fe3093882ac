#pragma once
#include <string>

#include "dsr/core/fit.hpp"

namespace dsr {

/// The paper's settling time with DSR, T_s = 0.4756 s: k_Ts = 633 steps of dt = 7.5131e-4 s.
inline constexpr double kPaperDsrSettlingTime = 0.4756;

/// The ramp time Tr the paper does not state, fitted: the interval of Tr over which the simulated
/// DSR ramp response (grid:5x5, beta 0.95) settles at the paper's step, found by bisection in
/// [kLow, kHigh] s to 1e-6 s. The settling step is an integer, so it matches on an interval.
/// Bisection needs "settles at or after k" to switch once in the bracket: the settling step grows
/// with Tr from about 0.18 s on, below which the ramp's overshoot leaves the 2% band and it does
/// not (docs/paper.md), so the bracket starts above that.
struct PaperRampFit {
  static constexpr double kLow = 0.2, kHigh = 2.0, kTolerance = 1e-6;
  long long target_steps = 0;  ///< round(0.4756 s / dt)
  LevelInterval level;         ///< of Tr [s]
  double ramp_time() const { return level.Midpoint(); }
};
PaperRampFit FitPaperRampTime();

/// "Tr = <value> s", how it was fitted, then the Markdown table of the paper's values beside ours,
/// both laws, grid:5x5, the ramp at that Tr.
std::string PaperTable();

}  // namespace dsr
