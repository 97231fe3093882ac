#pragma once
// Each program's own options, as one table per program: the rows declare them (their names,
// defaults, help texts and checks, once) and read them back typed, so a main receives a struct
// and never names an option.
#include <optional>
#include <string>
#include <vector>

#include "dsr/cli/option_table.hpp"

namespace dsr::cli {

// --- dsr-sim --------------------------------------------------------------------------------

/// --sweep-steps.
enum class SweepSteps {
  kFixed,  ///< every point runs --steps
  kAuto,   ///< each point's horizon from its spectral radius
};

/// dsr-sim's sweep options, read.
struct SweepOptions {
  /// --sweep as given, each a NAME=LIST or several (sweep::ParseAxes); empty when not given.
  std::vector<std::string> specs;
  std::optional<std::string> csv;     ///< --sweep-csv
  std::optional<std::string> plot;    ///< --sweep-plot
  std::optional<std::string> column;  ///< --sweep-column NAME=FILE
  SweepSteps steps = SweepSteps::kFixed;
  bool points = false;  ///< --sweep-points
  /// A sweep asked for: `--sweep none` on the command line turns off a sweep of --config
  /// (launch/run.sh's points).
  bool wanted() const { return !specs.empty() && specs != std::vector<std::string>{"none"}; }
};

/// dsr-sim's options, read.
struct SimOptions {
  std::optional<std::string> csv;
  std::optional<std::string> metrics_json;
  std::optional<std::string> swarm_csv;  ///< --dim 2 or 3: per step the distortion, headings, positions
  std::optional<std::string> swarm_from;  ///< --dim 2 or 3: the rows of this vector CSV, not simulated ones
  std::optional<std::string> dot;
  std::optional<std::string> beta_schedule;        ///< replay this schedule CSV
  std::optional<std::string> write_beta_schedule;  ///< write the schedule that ran
  bool tune = false;
  bool paper = false;
  bool print_agents = false;
  bool print_neighbours = false;
  bool print_dim = false;
  SweepOptions sweep;
};

struct SimOptionTable {
  Maybe<std::string> csv;
  Maybe<std::string> metrics_json;
  Maybe<std::string> swarm_csv;
  Maybe<std::string> swarm_from;
  Maybe<std::string> dot;
  Maybe<std::string> beta_schedule;
  Maybe<std::string> write_beta_schedule;
  Flag tune;
  Flag paper;
  Flag print_agents;
  Flag print_neighbours;
  Flag print_dim;
  Words sweep;
  Maybe<std::string> sweep_csv;
  Maybe<std::string> sweep_plot;
  Choice<SweepSteps> sweep_steps;
  Maybe<std::string> sweep_column;
  Flag sweep_points;

  void Declare(CommandLine& cli) const;
  /// Every row read; a bad --sweep-steps as "--sweep-steps WORD: expected fixed or auto".
  SimOptions From(const CommandLine& cli) const;
};
const SimOptionTable& SimOptionRows();

// --- dsr-agent ------------------------------------------------------------------------------

struct AgentProgramOptions {
  std::optional<int> id;
  std::optional<std::string> ids;
  std::optional<std::string> log_dir;
  bool resume = false;
};

struct AgentOptionTable {
  Maybe<int> id;
  Maybe<std::string> ids;
  Maybe<std::string> log_dir;
  Flag resume;

  void Declare(CommandLine& cli) const;
  AgentProgramOptions From(const CommandLine& cli) const;
};
const AgentOptionTable& AgentOptionRows();

// --- dsr-monitor ----------------------------------------------------------------------------

struct MonitorProgramOptions {
  std::optional<std::string> csv;
  std::optional<std::string> metrics_json;
  bool quiet = false;
  bool json = false;
  std::optional<double> launch_time;
  bool join = false;
};

struct MonitorOptionTable {
  Maybe<std::string> csv;
  Maybe<std::string> metrics_json;
  Flag quiet;
  Flag json;
  Maybe<double> launch_time;
  Flag join;

  void Declare(CommandLine& cli) const;
  MonitorProgramOptions From(const CommandLine& cli) const;
};
const MonitorOptionTable& MonitorOptionRows();

// --- dsr-bench ------------------------------------------------------------------------------

struct BenchOptions {
  std::string grids;
  long long bench_steps = 0;
  std::optional<int> first_domain;
  int repeat = 0;
  std::string work_dir;
  std::string extra;
  std::string realtime_dts;
  std::string secure_grids;
  std::string secure_streams;
  std::string baseline_bin;
  std::string baseline_label;
  std::string peer_dir;
  std::string label;
};

struct BenchOptionTable {
  Text grids;
  Number<long long> bench_steps;
  Maybe<int> first_domain;
  Number<int> repeat;
  Text work_dir;
  Text extra;
  Text realtime_dts;
  Text secure_grids;
  Text secure_streams;
  Text baseline_bin;
  Text baseline_label;
  Text peer_dir;
  Text label;

  void Declare(CommandLine& cli) const;
  BenchOptions From(const CommandLine& cli) const;
};
const BenchOptionTable& BenchOptionRows();

// --- dsr-clock-floor, dsr-pingpong, dsr-floor -----------------------------------------------

struct ClockFloorOptionTable {
  Number<long long> periods;

  void Declare(CommandLine& cli) const;
};
const ClockFloorOptionTable& ClockFloorOptionRows();

/// dsr-pingpong --role.
enum class PingRole { kPing, kPong };

struct PingPongOptions {
  PingRole role = PingRole::kPing;
  int count = 0;
};

struct PingPongOptionTable {
  Choice<PingRole> role;
  Number<int> count;

  void Declare(CommandLine& cli) const;
  PingPongOptions From(const CommandLine& cli) const;
};
const PingPongOptionTable& PingPongOptionRows();

struct FloorProgramOptionTable {
  Maybe<std::string> csv;

  void Declare(CommandLine& cli) const;
};
const FloorProgramOptionTable& FloorProgramOptionRows();

}  // namespace dsr::cli
