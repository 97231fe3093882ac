#pragma once
// --beta adaptive: one beta for the whole network, chosen from the input staleness the agents
// measure (docs/delay.md, "Adaptive beta"). Every agent counts, per window of W updates, the
// staleness of each input it used (k minus the step of the input, as the real-time histogram
// counts it); the rule merges the summaries of a window, maps them to a delay distribution
// (DeliveryFromStaleness), tunes beta for it with the delay-aware tuning and keeps it only if
// the delayed recursion is stable with a margin at every delay of that distribution. A switch
// is announced at the end of window w, step (w + 1) W, for step (w + 1) W + lead: every agent
// changes at the same step, so the network always runs one beta and the stability analysis of
// that beta holds. Pure and deterministic: the source machine and dsr-sim run this one class,
// so a lockstep run and its simulation choose the same bits.
#include <cstdint>
#include <iosfwd>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <complex>

#include "dsr/core/measured_delay.hpp"

namespace dsr {

/// What every process of an adaptive run agrees on (part of the fingerprint).
struct AdaptiveBetaSettings {
  /// Updates per window: each agent sends one summary per window. Small enough that the first
  /// choice comes early in an undelayed settling of about a hundred steps (W + lead = 10: within
  /// 1.1 times the tuned beta on grid:5x5), large enough that a window holds more inputs than the
  /// 1% resolution of DeliveryFromStaleness needs (docs/delay.md, "Adaptive beta").
  long long window_steps = 5;
  /// From the end of a window to the step the switch takes effect: the time for the summaries
  /// to reach the source and the announcement every agent (lockstep: agents wait at that step
  /// for it; real time: lead x dt must exceed the round trip).
  long long lead_steps = 5;
};

/// The largest spectral radius a chosen beta may have at any measured delay. Below 1 by a
/// margin: the measured distribution is an estimate, and a mode that decays by 0.1% a step is
/// still decaying; the tuned betas of grid:5x5 at D = 1, 2 and 4 are inside it (0.9958, 0.9978,
/// 0.9987). A beta over it is lowered until it fits, to 0 if it must.
inline constexpr double kAdaptiveRadiusCeiling = 0.999;
/// A chosen beta within this of the one in force changes nothing: no announcement.
inline constexpr double kAdaptiveSwitchTolerance = 1e-3;
/// The delay beta is tuned at stays that of the beta in force while the measured mean delay is
/// within this of it: a mean near 2.5 (delays of 2 and 3 steps alike) would otherwise round to 2
/// and 3 in turn and announce two betas by turns, window after window.
inline constexpr double kAdaptiveDelayHysteresis = 0.75;
/// Real time: the share of a window's inputs older than the delays the source prepared over which
/// the window is taken as a delay beyond them (the standard law, beta 0, is chosen); a smaller
/// share is counted as lost, as DeliveryFromStaleness counts what it cannot resolve.
inline constexpr double kAdaptiveBeyondShare = 0.10;
/// Real time: the share of a window's inputs, the oldest, counted as lost before the delays are
/// read: the clocks' scheduling puts a thin tail of old inputs into every window (2026-12-24,
/// grid:5x5, dt = 3 ms, --impair delay=6, 9% of the updates late: p50 2, p90 6, p99 14 steps,
/// 5.4% older than 8), and a delay of positive probability lowers beta under its ceiling however
/// rare it is: with 2% the rule ran beta 0 for 42% of the steps of that run.
inline constexpr double kAdaptiveTailShare = 0.05;

/// One agent's summary of one window: the inputs it used, counted by staleness (cap 32).
struct StalenessSummary {
  int agent = 0;
  long long window = 0;
  StalenessCounts counts;
};

/// A beta in force from `from_step`, and the measurement behind it (the start row has none).
struct BetaSwitch {
  long long from_step = 0;
  double beta = 0.0;
  long long announced_step = 0;  ///< when it was chosen: the end of its window
  long long window = -1;         ///< the window measured, -1 for the start beta
  long long inputs = 0;          ///< inputs the window's summaries counted
  double mean_staleness = 0.0;   ///< of those inputs, in steps
  double mean_delay = 0.0;       ///< of the mapped delay distribution
  double loss = 0.0;             ///< of the mapped distribution
  int tuning_delay = 0;          ///< the delay beta was tuned at (the rounded mean)
  double radius = 0.0;           ///< the worst spectral radius over the distribution's delays
};
using BetaSchedule = std::vector<BetaSwitch>;

/// The beta of `schedule` at step k (`fallback` before its first row).
double BetaAt(const BetaSchedule& schedule, long long k, double fallback);

/// The schedule's CSV (docs/delay.md): a header, then one row per switch, doubles with 17
/// significant digits so a replay runs the same bits.
std::string BetaScheduleCsvHeader();
void WriteBetaScheduleCsv(const BetaSchedule& schedule, std::ostream& out);
/// Parses a schedule CSV: the header line, then rows whose first two fields are from_step (an
/// integer >= 0, increasing) and beta (finite, >= 0); the other fields are read when present
/// (a hand-written file may give only the two). '#' comment lines and blank lines are skipped.
/// Errors are std::invalid_argument("FILE:LINE: ...").
BetaSchedule ParseBetaSchedule(const std::string& text, const std::string& file_name);
BetaSchedule LoadBetaSchedule(const std::string& path);
/// The schedule as a JSON array (the monitor's "beta_schedule").
std::string BetaScheduleJson(const BetaSchedule& schedule);

/// What the rule did with one window.
struct WindowVerdict {
  enum class Kind {
    kSwitch,   ///< a new beta: `announced` holds it
    kSame,     ///< the chosen beta is the one in force
    kMissing,  ///< an agent sent nothing for the window: the last beta is kept
    kBad,      ///< a summary was malformed and dropped: the last beta is kept
  };
  Kind kind = Kind::kSame;
  std::optional<BetaSwitch> announced;
  std::string why;  ///< for kMissing and kBad: who and what
};

class AdaptiveBetaRule {
 public:
  /// `inputs_per_update[i]`: how many inputs agent i + 1 uses per update (its in-neighbours,
  /// plus one when the source feeds it), to check each summary's total.
  AdaptiveBetaRule(Eigen::MatrixXd k, std::vector<std::complex<double>> eigenvalues_of_k, double gamma,
                   AdaptiveBetaSettings settings, double start_beta, std::vector<int> inputs_per_update);

  /// The window whose updates include step k (k >= 0).
  long long WindowOf(long long k) const { return k / settings_.window_steps; }
  /// True when step k ends a window: the updates of window k / W - 1 are all done.
  bool EndsWindow(long long k) const { return k > 0 && k % settings_.window_steps == 0; }

  /// Decides window `window` from one summary per agent (index i for agent i + 1; none: the agent
  /// was silent). A switch takes effect at (window + 1) W + lead, or at `earliest_step` if later
  /// (a real-time source that decided late). Remembers what it announced.
  WindowVerdict Decide(long long window, const std::vector<std::optional<StalenessSummary>>& summaries,
                       long long earliest_step = 0);

  /// The beta for a measured delivery: tuned at its rounded mean delay (or at the delay of the
  /// beta in force while the mean is within kAdaptiveDelayHysteresis of it), then lowered to the
  /// largest beta whose spectral radius is at most kAdaptiveRadiusCeiling at every delay of
  /// positive probability. Both are cached per delay (an eigenvalue problem per trial beta), so a
  /// window costs lookups once its delays were seen. `radius` is filled for a switch only.
  BetaSwitch Choose(const MeasuredDelivery& measured);
  /// Tunes every delay 0..max_delay ahead (the source, before the start).
  void Prepare(int max_delay);
  /// Tunes every delay 0..max_delay ahead, and the ceiling of every delay up to
  /// max_ceiling_delay (real time: the delays a window's tail may show).
  void Prepare(int max_delay, int max_ceiling_delay);
  /// Real time (a --mode realtime source). A summary may count fewer than W updates, a whole
  /// number of them: an agent leaves out the inputs of its clock's late updates (a stall of its
  /// own machine, not a delay of the network; after a VM stall a 5-step window held inputs 58
  /// steps old), and a window with no update counted is missing. A window is decided on its
  /// counts merged with those of the `merged - 1` windows before it that were measured (real
  /// time's tails, a few inputs 5 to 8 steps old, come and go window by window). The delays are
  /// bounded by what Prepare did, so no window tunes mid-run (seconds of an eigenvalue problem
  /// under the source's lock): more than kAdaptiveBeyondShare of the inputs older than
  /// `ceiling_bound` chooses the standard law, beta 0 (a delay that really grew is not ignored),
  /// a smaller share is counted as lost; a mean delay over `tuned_bound` takes the largest beta
  /// under the ceiling at every delay instead of a tuned one.
  void SetRealTime(int tuned_bound, int ceiling_bound, int merged);

  const AdaptiveBetaSettings& settings() const { return settings_; }
  /// The start row and every switch announced so far.
  const BetaSchedule& schedule() const { return schedule_; }
  double announced_beta() const { return schedule_.back().beta; }
  long long dropped_summaries() const { return dropped_; }
  long long missing_windows() const { return missing_; }

  /// Why a summary is malformed ("" if it is not): wrong agent or window, negative counts, or a
  /// total other than W times the agent's inputs per update.
  std::string CheckSummary(const StalenessSummary& summary, int agent, long long window) const;

 private:
  double TunedBeta(int delay);
  /// The largest beta with a radius at most the ceiling at `delay` (bisection from 0, to 1e-6).
  double CeilingBeta(int delay);
  double RadiusAt(int delay, double beta) const;
  double WorstRadius(const BetaSwitch& choice, double beta) const;

  Eigen::MatrixXd k_;
  std::vector<std::complex<double>> eigenvalues_;
  double gamma_;
  AdaptiveBetaSettings settings_;
  std::vector<int> inputs_per_update_;
  std::map<int, double> tuned_;  // by delay
  std::map<int, double> ceiling_;  // by delay
  std::vector<int> support_;       // the delays of the last Choose (for the switch's radius)
  BetaSchedule schedule_;
  long long dropped_ = 0;
  long long missing_ = 0;
  int delay_bound_ = -1;  // real time: the largest delay with a ceiling (-1: lockstep, no bound)
  int tuned_bound_ = -1;  // real time: the largest delay tuned for
  size_t merged_ = 1;     // real time: the windows a decision merges
  std::vector<StalenessCounts> recent_;  // real time: the last measured windows, oldest first
};

}  // namespace dsr
