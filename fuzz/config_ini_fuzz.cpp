// libFuzzer target: the INI text of --config FILE, read by dsr::cli::CommandLine with dsr-sim's
// options. A rejection must be one line naming file and line; an accepted file gives a scenario.
#include <stdexcept>
#include <string>

#include "dsr/cli/option_table.hpp"
#include "dsr/cli/options.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // Options of every kind a program's table has: a path, a number, a switch.
  static const dsr::cli::Maybe<std::string> csv{"csv", "a path"};
  static const dsr::cli::Maybe<int> id{"id", "an agent id"};
  static const dsr::cli::Flag tune{"tune", "a switch"};
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.ini";
  dsr::cli::CommandLine cli("dsr-fuzz", "fuzzing the INI options");
  csv.Declare(cli.own());
  id.Declare(cli.own());
  tune.Declare(cli.own());
  try {
    cli.ParseConfig(text, file);
    const dsr::ScenarioOptions options = cli.scenario();
    (void)options;
    (void)csv.From(cli);
    (void)id.From(cli);
    (void)tune.From(cli);
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
