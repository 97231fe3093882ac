// dsr-controller: the DSR law as a robot's speed controller, from the installed DsrConsensus
// package. Each robot of a 3x3 grid knows only its own row of the network (whom it hears, with
// which weights, whether it hears the leader's desired speed) and runs its own DsrAgentLaw, once
// per control period, on the speeds it heard. Here the fleet is one loop and a robot "hears" the
// others' speeds of the period before; on real robots they come over the network (dsr-agent does
// that over DDS). At the end the fleet's speeds are checked bit for bit against the package's
// reference simulator, dsr::Simulate, and the settling against dsr::ComputeMetrics.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "dsr/core/dsr_law.hpp"
#include "dsr/core/metrics.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/version.hpp"

namespace {

// One robot: its controller and where its speed has taken it.
class Robot {
 public:
  Robot(const dsr::AgentRow& row, dsr::DsrGains gains, double speed, double x)
      : law_(row, gains, speed), speed_(speed), x_(x) {}

  int id() const { return law_.row().id; }
  double speed() const { return speed_; }
  double x() const { return x_; }
  /// The ids it listens to, in the order Control takes their speeds.
  std::vector<int> Hears() const {
    std::vector<int> ids;
    for (const dsr::InLink& link : law_.row().in) ids.push_back(link.from);
    return ids;
  }
  /// One control period of `dt` seconds: drive at the current speed, then take the next one
  /// from the neighbours' speeds and the leader's desired speed `zs`.
  void Control(const std::vector<double>& heard, double zs, double dt) {
    x_ += dt * speed_;
    speed_ = law_.Step(heard, zs);
  }

 private:
  dsr::DsrAgentLaw law_;
  double speed_;
  double x_;
};

}  // namespace

int main(int argc, char** argv) {
  dsr::ScenarioOptions options;
  options.graph = "grid:3x3";
  options.steps = argc > 1 ? std::atoll(argv[1]) : 600;
  if (options.steps < 1) {
    std::fprintf(stderr, "dsr-controller: STEPS must be a positive number of control periods\n");
    return 2;
  }
  const dsr::Scenario scenario = dsr::Scenario::Build(options);
  const dsr::Graph& graph = scenario.graph;
  std::printf("DsrConsensus %s (package %s): %d robots of %s, gamma %.6g, beta %.6g, %lld periods of %.6g s\n",
              dsr::kVersion, DSR_PACKAGE_VERSION, graph.size(), graph.name().c_str(), scenario.gains.gamma,
              scenario.gains.beta, scenario.steps, scenario.dt);

  std::vector<Robot> fleet;
  for (const dsr::AgentRow& row : graph.rows())
    fleet.emplace_back(row, scenario.gains, graph.initial()[static_cast<size_t>(row.id - 1)], graph.PositionX(row.id));

  dsr::Trajectory record;  // what the fleet did, in the simulator's form
  record.dt = scenario.dt;
  auto keep = [&](long long k) {
    std::vector<double> speeds;
    for (const Robot& robot : fleet) speeds.push_back(robot.speed());
    record.z.push_back(speeds);
    record.zs.push_back(scenario.profile.At(k, scenario.dt));
  };
  keep(0);
  for (long long k = 0; k < scenario.steps; ++k) {
    const std::vector<double> speeds = record.z.back();  // what every robot broadcast at period k
    for (Robot& robot : fleet) {
      std::vector<double> heard;
      for (int id : robot.Hears()) heard.push_back(speeds[static_cast<size_t>(id - 1)]);
      robot.Control(heard, record.zs.back(), scenario.dt);
    }
    keep(k + 1);
    if ((k + 1) % 100 == 0 || k + 1 == scenario.steps) {
      double low = fleet[0].speed(), high = low;
      for (const Robot& robot : fleet) low = std::fmin(low, robot.speed()), high = std::fmax(high, robot.speed());
      std::printf("k = %lld: speeds %.6f .. %.6f m/s, robot 1 at x = %.6f m\n", k + 1, low, high, fleet[0].x());
    }
  }

  const dsr::TransitionMetrics metrics = dsr::ComputeMetrics(record, scenario.zd());
  if (metrics.settled)
    std::printf("settled within 2%% of Zd = %g m/s at k = %lld (T_s = %.6g s)\n", scenario.zd(),
                metrics.settling_steps, metrics.settling_time);
  else
    std::printf("not settled within 2%% of Zd = %g m/s in %lld periods\n", scenario.zd(), scenario.steps);
  const dsr::Trajectory reference = dsr::Simulate(scenario);
  const bool identical = reference.z == record.z && reference.zs == record.zs;
  std::printf("the robots' speeds are %s dsr::Simulate's\n", identical ? "bit-identical to" : "DIFFERENT from");
  return identical && metrics.settled ? 0 : 1;
}
