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

#include "dsr/core/number_format.hpp"

namespace dsr::cli {

CommandLine::CommandLine(std::string program, std::string summary)
    : program_(std::move(program)),
      summary_(std::move(summary)),
      own_("Options of " + program_),
      scenario_("Scenario (shared by dsr-sim, dsr-agent, dsr-source and dsr-monitor)"),
      distributed_("Distributed run (dsr-agent, dsr-source, dsr-monitor; accepted and ignored by "
                   "dsr-sim, so one INI file serves every program)"),
      general_("General") {
  const ScenarioOptions d;
  // clang-format off
  scenario_.add_options()
    ("graph", po::value<std::string>()->default_value(d.graph),
        "network: a graph file or grid:RxC (row-major ids, source on the last agent)")
    ("gamma", po::value<double>(), "update gain gamma (default gamma_bar / 2, Lemma 1)")
    ("beta", po::value<double>()->default_value(d.beta, "0.95"),
        "DSR gain beta (0 = standard consensus)")
    ("profile", po::value<std::string>()->default_value(d.profile),
        "source profile: step, ramp or csv:FILE (time,value rows in seconds)")
    ("zd", po::value<double>()->default_value(d.zd, "0.02"), "desired consensus value Zd")
    ("ramp-time", po::value<double>()->default_value(d.ramp_time, "0.25"),
        "ramp duration Tr of the ramp profile [s]")
    ("dt", po::value<double>()->default_value(d.dt, "7.5131e-4"), "time step dt [s]")
    ("steps", po::value<long long>()->default_value(d.steps), "number of steps N (rows k = 0..N)")
    ("allow-unstable", po::bool_switch(), "accept gamma >= gamma_bar");
  distributed_.add_options()
    ("domain", po::value<int>()->default_value(0), "DDS domain id (0..232)")
    ("run-id", po::value<std::string>()->default_value("dsr"),
        "run name: part of every topic name and sample, so concurrent runs never mix")
    ("dds-profile", po::value<std::string>(),
        "Fast DDS XML file; its participant profile 'dsr_participant' (or default profile) "
        "replaces the loopback-only default")
    ("transport", po::value<std::string>()->default_value("shm+udp"),
        "default transports: shm+udp (shared memory + UDPv4 on 127.0.0.1), shm, or udp")
    ("discovery", po::value<std::string>()->default_value("server"),
        "server (the source is the run's discovery server on 127.0.0.1, the others its clients: "
        "discovery grows with n) or simple (everyone announces to everyone over loopback unicast)")
    ("discovery-port", po::value<int>()->default_value(0),
        "UDP port of the discovery server on 127.0.0.1 (0: derived from domain and run id, 6800..7299)")
    ("topics", po::value<std::string>()->default_value("auto"),
        "where agent states travel: per-receiver (agent I writes its state to inbox/J of each "
        "listener J and reads only inbox/I: one receive thread per agent, 20-50% faster; not with "
        "--secure), per-sender (agent I writes state/I, read by its listeners) or auto "
        "(per-receiver, but per-sender with --secure or --on-fault wait)")
    ("reliable", po::bool_switch(), "reliable agent-state and source topics (default best-effort, "
        "a lost sample is recovered from the next one or a republish)")
    ("timeout", po::value<double>()->default_value(5.0), "longest wait for any one sample [s]")
    ("liveliness", po::value<double>()->default_value(0.8),
        "a process whose streams are silent this long is reported lost [s]")
    ("on-fault", po::value<std::string>()->default_value("stop"),
        "an agent lost mid-run: stop (every process ends, non-zero, the record kept up to the fault) "
        "or wait (lockstep only: the run pauses until `dsr-agent --id I --resume` takes its place, "
        "then finishes as if nothing happened; a lost source still stops the run)")
    ("wait-timeout", po::value<double>()->default_value(120.0),
        "--on-fault wait: longest pause for a lost agent to resume before the run stops [s]")
    ("ready-timeout", po::value<double>()->default_value(30.0),
        "longest wait for the start barrier [s]")
    ("no-monitor", po::bool_switch(), "run without a monitor process")
    ("require-monitor", po::bool_switch(), "the monitor lost (killed, or silent for --liveliness) is a "
        "fault that stops the run, like a lost agent; by default the run goes on without it")
    ("delivery", po::value<std::string>()->default_value("data-sharing"),
        "how agent states travel on one host: data-sharing (Fast DDS zero-copy pools) or "
        "transport (shared-memory/UDP messages)")
    ("mode", po::value<std::string>()->default_value("lockstep"),
        "lockstep (step k+1 once every input of step k is in: bit-identical to dsr-sim) or "
        "realtime (every agent updates on its own clock every dt with the latest inputs it has)")
    ("rt-priority", po::value<int>()->default_value(20),
        "real-time mode: SCHED_FIFO priority of the clock thread (1..99, 0 = normal scheduling; "
        "without the privilege it warns and runs normally)")
    ("rt-write", po::value<std::string>()->default_value("thread"),
        "real-time mode: who writes an agent's new state: thread (a writer thread of normal "
        "scheduling, so the clocks of a tick are not held up by each other's writes) or clock "
        "(the clock thread itself)")
    ("secure", po::value<std::string>()->default_value(""),
        "DDS Security from DIR, made by security/make-security.sh: only processes with a certificate "
        "of its CA join, data and discovery are encrypted, each process may use only its own topics. "
        "Implies --delivery transport (Fast DDS refuses data sharing on protected topics) and "
        "--discovery simple (Fast DDS 2.9 has no secure discovery server)")
    ("scheduling", po::value<std::string>()->default_value("batch"),
        "batch (every thread of the process SCHED_BATCH: a receive thread woken by a sample does not "
        "preempt the thread that wrote it, so a writer finishes its step's writes and a reader takes "
        "several samples per wake-up) or normal; the real-time clock thread is SCHED_FIFO either way")
    ("cpu-affinity", po::value<std::string>()->default_value("none"),
        "none, auto (agents on the cores of a breadth-first split of the graph, the source "
        "with its pinned agent) or a CPU list like 0,1");
  general_.add_options()
    ("config", po::value<std::string>(), "INI file with any of these options (key = value)")
    ("help,h", "print this help");
  // clang-format on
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

}  // namespace

void CommandLine::CheckConfigKey(const std::string& key, const std::string& where) const {
  bool known = false;
  try {
    known = own_.find_nothrow(key, false) || scenario_.find_nothrow(key, false) ||
            distributed_.find_nothrow(key, false);
  } catch (const po::error&) {  // ambiguous_option: a key that matches several options
  }
  if (!known || key == "config" || key == "help")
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
    CheckConfigKey(entry.key, where);
    const auto [first, inserted] = entry_of.emplace(entry.key, &entry);
    if (!inserted)
      throw std::invalid_argument(where + ": option '" + entry.key + "' set twice (first on line " +
                                  std::to_string(first->second->line) + ")");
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

ScenarioOptions CommandLine::scenario() const {
  ScenarioOptions o;
  o.graph = get<std::string>("graph");
  if (has("gamma")) o.gamma = get<double>("gamma");
  o.beta = get<double>("beta");
  o.profile = get<std::string>("profile");
  o.zd = get<double>("zd");
  o.ramp_time = get<double>("ramp-time");
  o.dt = get<double>("dt");
  o.steps = get<long long>("steps");
  o.allow_unstable = get<bool>("allow-unstable");
  return o;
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
  std::_Exit(6);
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
    return 2;
  }
}

}  // namespace dsr::cli
