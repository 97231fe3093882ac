#include "dsr/cli/options.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <vector>

#include "dsr/cli/run_options.hpp"
#include "dsr/cli/scenario_options.hpp"
#include "dsr/core/exit_status.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/core/spectrum_cache.hpp"
#include "dsr/core/trajectory.hpp"
#include "dsr/core/version.hpp"

namespace dsr::cli {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)),
      summary_(std::move(summary)),
      version_(kVersion),
      own_("Options of " + program_),
      scenario_("Scenario (shared by dsr-sim, dsr-agent, dsr-source and dsr-monitor)"),
      distributed_("Distributed run (dsr-agent, dsr-source, dsr-monitor; accepted and ignored by "
                   "dsr-sim, so one INI file serves every program)"),
      general_("General") {
  ScenarioOptionRows().Declare(scenario_);
  // clang-format off
  general_.add_options()
    ("config", po::value<std::string>(), "INI file with any of these options (key = value)")
    ("help,h", "print this help")
    ("version", "print the program's version (and the Fast DDS it runs on)");
  // clang-format on
  RunOptions().Declare(distributed_);
}

namespace {

// One "key = value" line of an INI file.
struct ConfigEntry {
  int line = 0;
  std::string key;  ///< with its "[section]" as a "section." prefix
  std::string value;
};

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return {};
  return text.substr(begin, text.find_last_not_of(" \t\r") - begin + 1);
}

// The INI syntax Boost's parse_config_file reads, plus ';' comment lines: '#' starts a comment
// anywhere, "[section]" prefixes the keys after it, every other line is "key = value".
std::vector<ConfigEntry> ScanConfig(const std::string& text, const std::string& path) {
  std::vector<ConfigEntry> entries;
  std::istringstream in(text);
  std::string raw, section;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string where = path + ":" + std::to_string(line);
    if (Trim(raw).rfind(';', 0) == 0) continue;
    const std::string content = Trim(raw.substr(0, raw.find('#')));
    if (content.empty()) continue;
    if (content.front() == '[') {
      const std::string name =
          content.back() == ']' ? Trim(content.substr(1, content.size() - 2)) : std::string();
      if (name.empty()) throw std::invalid_argument(where + ": malformed section, expected [name]");
      section = name + ".";
      continue;
    }
    const size_t eq = content.find('=');
    if (eq == std::string::npos) throw std::invalid_argument(where + ": expected key = value");
    const std::string key = Trim(content.substr(0, eq));
    if (key.empty()) throw std::invalid_argument(where + ": expected key = value, got no key");
    entries.push_back({line, section + key, Trim(content.substr(eq + 1))});
  }
  return entries;
}

// Boost's what() substitutes the option and the value into its message until no placeholder is
// left, so a value such as "%value%" makes it loop for ever: with a '%' in the input, the message
// names the option alone.
std::string Describe(const po::error& e, bool input_has_percent) {
  const auto* named = dynamic_cast<const po::error_with_option_name*>(&e);
  if (named == nullptr || !input_has_percent) return Printable(e.what());
  return "invalid use of option '" + Printable(named->get_option_name()) + "'";
}

// Keys of one program that the others accept and ignore in a --config file, since launch/run.sh
// hands one file to every program: dsr-sim's sweep (run.sh runs each point).
bool KeyOfAnotherProgram(const std::string& key) { return key == "sweep" || key == "sweep-steps"; }

}  // namespace

void CommandLine::CheckConfigKey(const std::string& key, const std::string& where) const {
  bool known = false;
  try {
    known = own_.find_nothrow(key, false) || scenario_.find_nothrow(key, false) ||
            distributed_.find_nothrow(key, false);
  } catch (const po::error&) {  // ambiguous_option: a key that matches several options
  }
  if (!known || key == "config" || key == "help" || key == "version")
    throw std::invalid_argument(where + ": unknown option '" + Printable(key) + "' for " + program_);
}

bool CommandLine::Parse(int argc, char** argv) {
  po::options_description all;
  all.add(own_).add(scenario_).add(distributed_).add(general_);
  try {
    po::store(po::command_line_parser(argc, argv).options(all).run(), values_);
  } catch (const po::error& e) {
    bool percent = false;
    for (int i = 0; i < argc; ++i) percent = percent || std::strchr(argv[i], '%') != nullptr;
    throw std::invalid_argument(Describe(e, percent));
  }
  if (values_.count("help")) {
    std::cout << program_ << ": " << summary_ << "\n\n" << all << "\n";
    return false;
  }
  if (values_.count("version")) {
    std::cout << program_ << " " << version_ << "\n";
    return false;
  }
  if (values_.count("config")) {
    const std::string path = values_["config"].as<std::string>();
    std::ifstream file(path);
    if (!file) throw std::invalid_argument(path + ": cannot open config file");
    std::ostringstream text;
    text << file.rdbuf();
    StoreConfig(text.str(), path);
  }
  try {
    po::notify(values_);
  } catch (const po::error& e) {
    throw std::invalid_argument(e.what());
  }
  return true;
}

void CommandLine::ParseConfig(const std::string& text, const std::string& file_name) {
  StoreConfig(text, file_name);
  try {
    po::notify(values_);
  } catch (const po::error& e) {
    throw std::invalid_argument(e.what());
  }
}

void CommandLine::StoreConfig(const std::string& text, const std::string& path) {
  // Read here, not by po::parse_config_file, so that every error names its line.
  po::options_description from_file;
  from_file.add(own_).add(scenario_).add(distributed_);
  po::parsed_options parsed(&from_file);
  const std::vector<ConfigEntry> entries = ScanConfig(text, path);
  std::map<std::string, const ConfigEntry*> entry_of;
  for (const ConfigEntry& entry : entries) {
    const std::string where = path + ":" + std::to_string(entry.line);
    if (KeyOfAnotherProgram(entry.key) && !own_.find_nothrow(entry.key, false)) continue;
    CheckConfigKey(entry.key, where);
    const auto [first, inserted] = entry_of.emplace(entry.key, &entry);
    if (!inserted)
      throw std::invalid_argument(where + ": option '" + entry.key + "' set twice (first on line " +
                                  std::to_string(first->second->line) + ")");
    // The command line wins: a value it gave is not this entry's, and its errors are not this line's.
    if (defaulted(entry.key)) config_origin_[entry.key] = where;
    po::option option(entry.key, {entry.value});
    option.original_tokens = {entry.key, entry.value};
    parsed.options.push_back(option);
  }
  try {
    po::store(parsed, values_);
  } catch (const po::error_with_option_name& e) {
    // Every key is known and set once by now: the error is a value Boost cannot read.
    std::string name = e.get_option_name();
    name.erase(0, name.find_first_not_of('-'));
    const auto found = entry_of.find(name);
    if (found == entry_of.end()) throw std::invalid_argument(path + ": " + Describe(e, true));
    const ConfigEntry& entry = *found->second;
    throw std::invalid_argument(path + ":" + std::to_string(entry.line) + ": " +
                                Describe(e, entry.value.find('%') != std::string::npos));
  } catch (const po::error& e) {
    throw std::invalid_argument(path + ": " + Printable(e.what()));
  }
}

std::string CommandLine::OriginOf(const std::string& name) const {
  const auto found = config_origin_.find(name);
  return found == config_origin_.end() ? std::string() : found->second + ": ";
}

ScenarioOptions CommandLine::scenario() const { return ScenarioOptionRows().From(*this); }

config::RunSettings CommandLine::run() const { return RunOptions().From(*this); }

Scenario CommandLine::BuildScenario() const { return BuildScenario(scenario()); }

Scenario CommandLine::BuildScenario(const ScenarioOptions& options) const {
  Scenario s = Scenario::Build(options, [](const Eigen::MatrixXd& k) { return CachedEigenvalues(k); });
  if (const std::optional<std::string> file = ScenarioOptionRows().write_graph.From(*this)) {
    const std::string text = s.graph.ToText();
    WriteFileAtomically(*file, [&](std::ostream& o) { o << text; });
  }
  return s;
}

VectorScenario CommandLine::BuildVectorScenario() const {
  VectorScenario s = VectorScenario::Build(scenario(), [](const Eigen::MatrixXd& k) { return CachedEigenvalues(k); });
  if (const std::optional<std::string> file = ScenarioOptionRows().write_graph.From(*this)) {
    const std::string text = s.shared().graph.ToText();
    WriteFileAtomically(*file, [&](std::ostream& o) { o << text; });
  }
  return s;
}

namespace {
const char* terminating_program = "dsr";

// An exception escaping a thread this program does not own ends the process through
// std::terminate. Fast DDS 2.9 throws from its threads when a shared-memory lock stays held by a
// SIGKILLed peer ("Interprocess mutex timeout"): say so in one line, status 6, no core dump.
[[noreturn]] void OnTerminate() {
  std::string what = "no exception";
  if (const std::exception_ptr current = std::current_exception()) {
    try {
      std::rethrow_exception(current);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
      what = "an exception of unknown type";
    }
  }
  std::fprintf(stderr, "%s: fatal: an exception escaped one of its threads: %s\n", terminating_program, what.c_str());
  std::_Exit(ExitCode(ExitStatus::kFatal));
}
}  // namespace

int RunMain(const std::string& program, const std::function<int()>& body) {
  static const std::string name = program;  // OnTerminate may run after `program` is gone
  terminating_program = name.c_str();
  std::set_terminate(OnTerminate);
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << std::endl;
    return ExitCode(ExitStatus::kBadInput);
  }
}

}  // namespace dsr::cli
