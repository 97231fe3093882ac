#pragma once
// Command-line and INI options shared by every program (Boost.Program_options).
#include <boost/program_options.hpp>
#include <functional>
#include <map>
#include <string>

#include "dsr/config/run_settings.hpp"
#include "dsr/core/scenario.hpp"
#include "dsr/core/vector_scenario.hpp"

namespace dsr::cli {

namespace po = boost::program_options;

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary);

  /// The program's own options, added by its main before Parse.
  po::options_description& own() { return own_; }
  /// What --version prints after the program's name: the project's version unless set (the DDS
  /// programs add the Fast DDS they run on).
  void set_version(std::string version) { version_ = std::move(version); }
  /// Parses argv and, with --config FILE, an INI file (command line wins). Returns false when
  /// --help or --version was printed. Throws std::invalid_argument naming the option, file and line.
  bool Parse(int argc, char** argv);
  /// Parses INI text as --config FILE does, `file_name` naming it in errors (tests, fuzzing).
  void ParseConfig(const std::string& text, const std::string& file_name);

  /// The scenario options, read by their rows (dsr/cli/scenario_options.hpp).
  ScenarioOptions scenario() const;
  /// The distributed-run options, read by their rows (dsr/cli/run_options.hpp).
  config::RunSettings run() const;
  /// Scenario::Build(scenario()), then, with --write-graph FILE, its graph written to FILE
  /// (atomically: all or nothing), after the whole scenario is valid.
  Scenario BuildScenario() const;
  /// The same from options the caller adjusted (dsr-sim --beta-schedule: the schedule's first beta).
  Scenario BuildScenario(const ScenarioOptions& options) const;
  /// VectorScenario::Build(scenario()) for --dim 2 or 3, with --write-graph as BuildScenario.
  VectorScenario BuildVectorScenario() const;
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  /// True when `name` has its default value: given neither on the command line nor in --config.
  bool defaulted(const std::string& name) const { return !has(name) || values_[name].defaulted(); }
  template <typename T>
  T get(const std::string& name) const {
    return values_[name].as<T>();
  }
  const std::string& program() const { return program_; }
  /// "FILE:LINE: " when the value of `name` came from a --config file, else "": the start of an
  /// error about that value, so that it names the line to fix.
  std::string OriginOf(const std::string& name) const;

 private:
  void CheckConfigKey(const std::string& key, const std::string& where) const;
  void StoreConfig(const std::string& text, const std::string& path);
  std::string program_;
  std::string summary_;
  std::string version_;
  po::options_description own_;
  po::options_description scenario_;
  po::options_description distributed_;
  po::options_description general_;
  po::variables_map values_;
  std::map<std::string, std::string> config_origin_;  ///< option -> "FILE:LINE" that set it
};

/// Runs `body`, turning any exception into one line "program: message" and exit status 2.
int RunMain(const std::string& program, const std::function<int()>& body);

}  // namespace dsr::cli
