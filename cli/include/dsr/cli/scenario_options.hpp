#pragma once
// The scenario options, as one table: CommandLine declares them for every program, and
// ScenarioOptionTable::From reads them back typed as core's ScenarioOptions.
#include <optional>
#include <string>

#include "dsr/cli/option_table.hpp"
#include "dsr/core/scenario.hpp"

namespace dsr::cli {

/// Every scenario option, in the order of --help.
struct ScenarioOptionTable {
  Text graph;
  Maybe<std::string> write_graph;
  Maybe<double> gamma;
  Real beta;
  Number<int> dim;
  Text profile;
  Text zd;  ///< one value, or X,Y[,Z] for a vector run
  Real turn_angle;
  Real ramp_time;
  Real dt;
  Number<long long> steps;
  Number<int> delay_steps;
  Maybe<std::string> delay_dist;
  Real loss;
  Number<unsigned long long> seed;
  Flag allow_unstable;

  /// Declares every row, in the order above.
  void Declare(po::options_description& into) const;
  /// The scenario the rows read (--write-graph is BuildScenario's, not the scenario's).
  ScenarioOptions From(const CommandLine& cli) const;
};

/// The table. Its defaults are those of ScenarioOptions.
const ScenarioOptionTable& ScenarioOptionRows();

}  // namespace dsr::cli
