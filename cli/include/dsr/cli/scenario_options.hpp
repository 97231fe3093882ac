#pragma once
// The scenario options, as one table: CommandLine declares them for every program, and
// ScenarioOptionTable::From reads them back typed as core's ScenarioOptions.
#include <optional>
#include <string>

#include "dsr/cli/option_table.hpp"
#include "dsr/core/scenario.hpp"

namespace dsr::cli {

/// --beta: a number, or the word `adaptive` (AdaptiveBetaRule). Declared as text so that the
/// word gets through Boost; the help shows the default as written.
struct BetaRow {
  const char* name;
  double fallback;
  const char* shown;
  const char* help;

  struct Value {
    double beta = 0.0;
    bool adaptive = false;
  };
  void Declare(po::options_description& into) const;
  /// The number or the word; else "--beta: expected a number or adaptive, got 'WORD'".
  Value From(const CommandLine& cli) const;
};

/// Every scenario option, in the order of --help.
struct ScenarioOptionTable {
  Text graph;
  Maybe<std::string> write_graph;
  Maybe<double> gamma;
  BetaRow beta;
  Number<long long> beta_window;
  Number<long long> beta_lead;
  Text profile;
  Real zd;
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
