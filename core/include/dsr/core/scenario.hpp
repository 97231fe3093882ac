#pragma once
// One run's parameters, shared by dsr-sim and every process of a distributed run.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dsr/core/adaptive_beta.hpp"
#include "dsr/core/delivery.hpp"
#include "dsr/core/dsr_law.hpp"
#include "dsr/core/graph.hpp"
#include "dsr/core/laplacian.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/profile.hpp"
#include "dsr/core/trajectory.hpp"

namespace dsr {

/// The paper's sampling time: dt = T_s / k_Ts = 1 s / 1331.
inline constexpr double kPaperDt = 7.5131e-4;
inline constexpr double kPaperZd = 0.02;
inline constexpr double kPaperBeta = 0.95;

/// What a user asks for, before validation.
struct ScenarioOptions {
  std::string graph = "grid:5x5";
  std::optional<double> gamma;  ///< default gamma_bar / 2
  double beta = kPaperBeta;
  bool adaptive_beta = false;  ///< --beta adaptive: `beta` is ignored, the run starts at 0
  AdaptiveBetaSettings adaptive;  ///< --beta-window, --beta-lead
  std::string profile = "step";
  double zd = kPaperZd;
  /// --zd X,Y[,Z]: one value per component of a vector run (empty: `zd` alone was given).
  std::vector<double> zd_components;
  int dim = 1;               ///< components of each state: 1 is the scalar run, 2 or 3 a vector run
  double turn_angle = 90.0;  ///< degrees the turn profile's heading turns (vector runs)
  double ramp_time = 0.25;  ///< seconds
  double dt = kPaperDt;
  long long steps = 2000;
  int delay_steps = 0;     ///< neighbours' states and Zs arrive this many steps late
  std::string delay_dist;  ///< a file of delay probabilities instead (DeliveryModel)
  double loss = 0.0;       ///< probability that a neighbour's (or the source's) sample is lost
  unsigned long long seed = 1;  ///< of the loss and delay draws
  bool allow_unstable = false;  ///< accept gamma >= gamma_bar and a spectral radius >= 1
};

/// A validated scenario: the graph, the gains, the source profile and the horizon.
struct Scenario {
  Graph graph;
  double gamma_bar = 0.0;
  DsrGains gains;
  SourceProfile profile;
  double dt = 0.0;
  long long steps = 0;
  DeliveryModel delivery;  ///< immediate unless --delay-steps, --delay-dist or --loss
  /// --beta adaptive: the rule's settings (gains.beta is its start beta, 0).
  std::optional<AdaptiveBetaSettings> adaptive_beta;
  /// dsr-sim --beta-schedule: the betas from their steps on (gains.beta before the first row).
  BetaSchedule beta_schedule;

  /// Validates the options; throws std::invalid_argument naming the option or file. A scalar
  /// scenario: --dim 2 or 3, --zd X,Y and --profile turn are VectorScenario::Build's. Refuses
  /// gains whose (delayed) recursion has a spectral radius >= 1 unless allow_unstable.
  /// `eigenvalues_of` gives the eigenvalues of the pinned Laplacian, exactly as Eigenvalues does
  /// (CachedEigenvalues shares them between the processes of a host).
  static Scenario Build(const ScenarioOptions& options,
                        const std::function<std::vector<std::complex<double>>(const Eigen::MatrixXd&)>&
                            eigenvalues_of = Eigenvalues);
  /// A hash of everything that decides the trajectory: processes of one run compare it.
  std::uint64_t Fingerprint() const;
  double zd() const { return profile.Final(); }
};

/// The reference simulator: every agent steps through DsrAgentLaw from the same Z[k], or under a
/// delivery model from what each agent has received of its in-neighbours (DelayLine). With
/// adaptive_beta, the AdaptiveBetaRule chooses from the staleness each agent counts; the
/// schedule it ran (or beta_schedule, replayed) goes to `schedule` when given.
Trajectory Simulate(const Scenario& scenario, BetaSchedule* schedule = nullptr);
/// The same run handing each step to `each_step` (k, Zs[k], Z[k]) instead of keeping it.
void Simulate(const Scenario& scenario,
              const std::function<void(long long k, double zs, const std::vector<double>& z)>& each_step,
              BetaSchedule* schedule = nullptr);
/// The inputs agent `row` uses per update: its in-neighbours, and the source if it feeds it.
int InputsPerUpdate(const AgentRow& row);
/// The rule an adaptive scenario runs (its gamma, graph and settings; start beta gains.beta).
AdaptiveBetaRule MakeAdaptiveBetaRule(const Scenario& scenario);
/// Refuses (std::invalid_argument naming `file`) a schedule with a beta whose recursion is
/// unstable at a delay of the scenario's model, as Build refuses --beta.
void CheckScheduleStable(const Scenario& scenario, const BetaSchedule& schedule, const std::string& file);
/// The metrics of the simulated run, Simulate and ComputeMetrics without keeping the trajectory.
TransitionMetrics SimulateMetrics(const Scenario& scenario);

}  // namespace dsr
