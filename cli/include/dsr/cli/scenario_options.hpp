#pragma once
// The scenario options, as one table: CommandLine declares them for every program, and
// ScenarioOptionTable::From reads them back typed as core's ScenarioOptions.
#include <optional>
#include <string>
#include <vector>

#include "dsr/cli/option_table.hpp"
#include "dsr/core/scenario.hpp"

namespace dsr::cli {

/// --beta B or --beta adaptive (AdaptiveBetaRule), checked as Boost parses it (validate below),
/// so a bad one is refused with its --config file and line.
struct BetaValue {
  double beta = 0.0;
  bool adaptive = false;
};
/// Boost.Program_options' hook for BetaValue: "the argument ('WORD') for option '--beta' is
/// invalid: expected a number or adaptive".
void validate(boost::any& value, const std::vector<std::string>& tokens, BetaValue*, int);

/// The --beta row: its default shown as written.
struct BetaRow {
  const char* name;
  double fallback;
  const char* shown;
  const char* help;

  using Value = BetaValue;
  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<BetaValue>()->default_value(BetaValue{fallback, false}, shown), help);
  }
  Value From(const CommandLine& cli) const { return cli.get<BetaValue>(name); }
};

/// --zd V or --zd X,Y[,Z]: its numbers, checked as Boost parses them (validate below), so a bad
/// one is refused in Boost's words, with the file and line when it comes from --config.
struct ZdValue {
  std::vector<double> values;
};
/// Boost.Program_options' hook for ZdValue (found by argument-dependent lookup).
void validate(boost::any& value, const std::vector<std::string>& tokens, ZdValue*, int);

/// The --zd row: its default shown as written.
struct ZdRow {
  const char* name;
  double fallback;
  const char* shown;
  const char* help;

  void Declare(po::options_description& into) const {
    into.add_options()(name, po::value<ZdValue>()->default_value(ZdValue{{fallback}}, shown), help);
  }
  std::vector<double> From(const CommandLine& cli) const { return cli.get<ZdValue>(name).values; }
};

/// Every scenario option, in the order of --help.
struct ScenarioOptionTable {
  Text graph;
  Maybe<std::string> write_graph;
  Maybe<double> gamma;
  BetaRow beta;
  Number<long long> beta_window;
  Number<long long> beta_lead;
  Number<int> dim;
  Text profile;
  ZdRow zd;  ///< one value, or X,Y[,Z] for a vector run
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
