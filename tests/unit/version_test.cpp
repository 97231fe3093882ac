// --version: "<program> <version>", the version the project() call sets (through the generated
// dsr/core/version.hpp), or what the program sets in its place (the DDS programs add Fast DDS).
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/core/version.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

// What Parse prints on stdout for `args`, and what it returns.
std::string PrintedBy(cli::CommandLine& cli, std::vector<std::string> args, bool& parsed) {
  args.insert(args.begin(), cli.program());
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  std::ostringstream out;
  std::streambuf* const saved = std::cout.rdbuf(out.rdbuf());
  parsed = cli.Parse(static_cast<int>(argv.size()), argv.data());
  std::cout.rdbuf(saved);
  return out.str();
}

TEST(Version, IsTheProjectVersion) {
  EXPECT_STREQ(kVersion, DSR_PROJECT_VERSION);
  EXPECT_EQ(std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                std::to_string(kVersionPatch),
            DSR_PROJECT_VERSION);
}

TEST(Version, PrintsTheProgramAndItsVersionAndStops) {
  cli::CommandLine cli("dsr-test", "a program under test");
  bool parsed = true;
  EXPECT_EQ(PrintedBy(cli, {"--version"}, parsed), std::string("dsr-test ") + DSR_PROJECT_VERSION + "\n");
  EXPECT_FALSE(parsed);  // the program returns 0 at once, as after --help
}

TEST(Version, TheProgramsTextInstead) {
  cli::CommandLine cli("dsr-test", "a program under test");
  cli.set_version("1.2.3 (Fast DDS 9.9.9)");
  bool parsed = true;
  EXPECT_EQ(PrintedBy(cli, {"--version", "--steps", "5"}, parsed), "dsr-test 1.2.3 (Fast DDS 9.9.9)\n");
  EXPECT_FALSE(parsed);
}

TEST(Version, WithoutItTheProgramRuns) {
  cli::CommandLine cli("dsr-test", "a program under test");
  bool parsed = false;
  EXPECT_EQ(PrintedBy(cli, {"--steps", "5"}, parsed), "");
  EXPECT_TRUE(parsed);
}

TEST(Version, NotAnIniKey) {
  cli::CommandLine cli("dsr-test", "a program under test");
  try {
    cli.ParseConfig("version = 1\n", "run.ini");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "run.ini:1: unknown option 'version' for dsr-test");
  }
}

}  // namespace
}  // namespace dsr::test
