// libFuzzer target: the INI text of --config FILE, read by dsr::cli::CommandLine with dsr-sim's
// options. A rejection must be one line naming file and line; an accepted file gives a scenario.
#include <stdexcept>
#include <string>

#include "dsr/cli/options.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace po = dsr::cli::po;
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.ini";
  dsr::cli::CommandLine cli("dsr-fuzz", "fuzzing the INI options");
  // clang-format off
  cli.own().add_options()
    ("csv", po::value<std::string>(), "a path")
    ("id", po::value<int>(), "an agent id")
    ("tune", po::bool_switch(), "a switch");
  // clang-format on
  try {
    cli.ParseConfig(text, file);
    const dsr::ScenarioOptions options = cli.scenario();
    (void)options;
    if (cli.has("id")) (void)cli.get<int>("id");
    (void)cli.get<bool>("tune");
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
