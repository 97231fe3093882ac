#include "bench.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <regex>
#include <stdexcept>

#include "dsr/support/processes.hpp"

namespace dsr::bench {

namespace fs = std::filesystem;
using dsr::support::Child;
using dsr::support::ProcessCpuSeconds;
using dsr::support::ProcessGroup;
using dsr::support::ReadFile;

namespace {

// The last non-empty line of a log, cut to a readable length: what a program that stopped at
// once said about why.
std::string LastLine(const std::string& path) {
  std::string text = ReadFile(path);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const std::string line = text.substr(text.rfind('\n') + 1);
  return line.size() > 200 ? line.substr(0, 200) + "..." : line;
}

// Threads: of /proc/PID/status, -1 if the process is gone.
int ThreadsOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
  return -1;
}

// The first number of `text` after `prefix` (at a line's start), -1 if none.
double NumberAfter(const std::string& text, const std::string& prefix) {
  std::smatch m;
  const std::regex pattern("(^|\\n)" + prefix + "([-0-9.eE+]+)");
  return std::regex_search(text, m, pattern) ? std::stod(m[2]) : -1.0;
}

// The CPU spent before the first step (discovery, not a step's cost) and, from GO on every
// 250 ms, the agents' memory and the threads of an agent, the source and the monitor.
class RunSampler {
 public:
  RunSampler(ProcessGroup& group, std::string source_log, int agents, bool forked)
      : group_(group), source_log_(std::move(source_log)), agents_(agents), forked_(forked) {}

  void operator()() {
    const auto now = std::chrono::steady_clock::now();
    // GO is looked for at every poll and sampled at once: a small grid's whole run can take less
    // than one sampling period. Each process's CPU clock, on the count of wait4's total at its
    // end, from which it is subtracted: /proc/PID/stat's utime and stime, whole clock ticks
    // rounded down each, read 8-18 ms low a process (2026-12-25, the project's 2-core VM), and
    // that CPU spent before GO was counted as spent after it (about 2.6 us per agent-step of a
    // 5000-step grid:5x5 row).
    if (cpu_at_go < 0) {
      if (ReadFile(source_log_).find(" GO ") == std::string::npos) return;
      cpu_at_go = 0;
      for (const Child& c : group_.children()) cpu_at_go += ProcessCpuSeconds(c.pid);
      if (forked_)  // a live child's CPU is not yet in its parent's
        for (pid_t agent : AgentPids()) cpu_at_go += ProcessCpuSeconds(agent);
    } else if (now - last_sample_ < std::chrono::milliseconds(250)) {
      return;
    }
    last_sample_ = now;
    const std::vector<pid_t> agents = AgentPids();
    for (pid_t agent : agents) {
      const auto m = dsr::support::ReadMemory(agent);
      pss_sum += m.pss_kib;
      rss_sum += m.rss_kib;
      ++samples;
    }
    const auto& children = group_.children();
    const size_t source = forked_ ? 1 : static_cast<size_t>(agents_);
    if (!agents.empty()) threads.agent = std::max(threads.agent, ThreadsOf(agents.front()));
    threads.source = std::max(threads.source, ThreadsOf(children[source].pid));
    threads.monitor = std::max(threads.monitor, ThreadsOf(children[source + 1].pid));
  }

  double cpu_at_go = -1;
  long pss_sum = 0, rss_sum = 0, samples = 0;
  ThreadCounts threads;

 private:
  // SpawnNetwork's order: agents 1..n, the source, the monitor; forked, the agents' parent
  // instead of the n agents.
  std::vector<pid_t> AgentPids() const {
    const auto& children = group_.children();
    if (forked_) return dsr::support::ChildrenOf(children.front().pid);
    std::vector<pid_t> pids;
    for (int i = 0; i < agents_; ++i) pids.push_back(children[static_cast<size_t>(i)].pid);
    return pids;
  }

  ProcessGroup& group_;
  std::string source_log_;
  int agents_;
  bool forked_;
  std::chrono::steady_clock::time_point last_sample_ = std::chrono::steady_clock::now();
};

std::string Executable(const fs::path& path) {
  return access(path.c_str(), X_OK) == 0 && fs::is_regular_file(path) ? path.string() : std::string();
}

}  // namespace

std::string Scenario::graph() const {
  for (size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--graph") return args[i + 1];
  return "";
}

double JsonNumber(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  return std::regex_search(json, m, pattern) ? std::stod(m[1]) : -1.0;
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

std::string LatePercent(const Result& r) {
  const double late = JsonNumber(r.json, "late_fraction");
  return r.ok && late >= 0 ? Fixed(100.0 * late, 2) + "%" : std::string("failed");
}

std::string Beside(const std::string& name) {
  static const fs::path dir = fs::read_symlink("/proc/self/exe").parent_path();
  return (dir / name).string();
}

ProgramSet ThisBuild(const std::string& label) {
  return {label, Beside("dsr-agent"), Beside("dsr-source"), Beside("dsr-monitor"), Beside("dsr-sim"), ""};
}

// Whether `agent --help` offers --ids (an earlier commit's dsr-agent may not).
bool OffersIds(const std::string& agent) {
  std::string quoted = "'";
  for (char c : agent) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  FILE* help = popen((quoted + "' --help 2>/dev/null").c_str(), "r");
  if (!help) return false;
  std::string text;
  char chunk[4096];
  for (std::size_t got; (got = fread(chunk, 1, sizeof chunk, help)) > 0;) text.append(chunk, got);
  pclose(help);
  return text.find("--ids") != std::string::npos;
}

ProgramSet FromDirectory(const std::string& dir, const std::string& label, std::string& note) {
  if (!fs::is_directory(dir)) throw std::invalid_argument("--baseline-bin: " + dir + " is not a directory");
  ProgramSet set{label, "", "", "", "", "-baseline", false};
  const std::pair<std::string*, std::string> programs[] = {
      {&set.agent, "dsr-agent"}, {&set.source, "dsr-source"}, {&set.monitor, "dsr-monitor"}, {&set.sim, "dsr-sim"}};
  for (const auto& [program, name] : programs) {
    *program = Executable(fs::path(dir) / name);
    if (!program->empty() || name == "dsr-sim") continue;
    throw std::invalid_argument("--baseline-bin: no executable " + name + " in " + dir);
  }
  // Agents forked as this build's are, or, by a dsr-agent without --ids, started one by one.
  set.has_ids = OffersIds(set.agent);
  if (!set.has_ids) note = label + ": its dsr-agent has no --ids, its agents are started one by one";
  if (set.sim.empty()) {
    if (!note.empty()) note += "; ";
    set.sim = Beside("dsr-sim");
    note += label + ": no dsr-sim in " + dir + ", its lockstep runs are checked against this build's";
  }
  return set;
}

Bench::Bench(fs::path dir, std::vector<int> domains) : dir_(std::move(dir)), domains_(std::move(domains)) {
  fs::create_directories(dir_);
}

std::vector<std::string> Bench::CommonOptions(const Scenario& s, const ProgramSet& programs, int index) const {
  std::vector<std::string> common = s.args;
  common.insert(common.end(), {"--domain", std::to_string(domains_.at(static_cast<size_t>(1 + index))), "--run-id",
                               "bench-" + std::to_string(getpid()) + "-" + std::to_string(index) +
                                   programs.run_suffix});
  return common;
}

Result Bench::RunScenario(const Scenario& s, const ProgramSet& programs, int index, int round) {
  const fs::path run =
      dir_ / ("s" + std::to_string(index) + "-" + std::to_string(round) + programs.run_suffix);
  fs::create_directories(run);
  Result r = RunNetwork(s, programs, index, run);
  // Real time is not meant to equal the lockstep bits.
  if (!s.realtime()) r.identical = MatchesSim(s, programs.sim, run);
  if (r.ok) fs::remove_all(run);
  return r;
}

Result Bench::RunNetwork(const Scenario& s, const ProgramSet& programs, int index, const fs::path& run) {
  ProcessGroup group;
  const bool forked = s.forked && programs.has_ids;
  dsr::support::SpawnNetwork(group, {programs.agent, programs.source, programs.monitor}, s.agents,
                             CommonOptions(s, programs, index), run.string(), false, {}, forked);
  RunSampler sampler(group, (run / "source.log").string(), s.agents, forked);
  const bool in_time = group.WaitAll(std::chrono::seconds(600), std::ref(sampler));
  Result r;
  double cpu_total = 0;
  for (const Child& c : group.children()) {
    cpu_total += c.cpu_seconds;
    if (c.status != 0 && r.failure.empty())
      r.failure = c.name + " exited with " + std::to_string(c.status) + " (" + LastLine(c.log) +
                  "), logs in " + run.string();
  }
  if (!in_time && r.failure.empty()) r.failure = "timed out, logs in " + run.string();
  r.json = ReadFile((run / "run.json").string());
  const double steps = JsonNumber(r.json, "steps");
  r.steps_per_s = JsonNumber(r.json, "steps_per_s");
  r.ready_s = JsonNumber(r.json, "ready_s");
  if (sampler.cpu_at_go >= 0 && steps > 0) r.cpu_ms_per_step = 1000.0 * (cpu_total - sampler.cpu_at_go) / steps;
  if (sampler.samples > 0) {
    const auto samples = static_cast<double>(sampler.samples);
    r.pss_mb = static_cast<double>(sampler.pss_sum) / samples / 1024.0;
    r.rss_mb = static_cast<double>(sampler.rss_sum) / samples / 1024.0;
  }
  r.threads = sampler.threads;
  r.ok = r.failure.empty();
  return r;
}

// The same scenario through the reference simulator: the bits must agree.
bool Bench::MatchesSim(const Scenario& s, const std::string& program, const fs::path& run, const std::string& csv_name) {
  const std::string reference = (run / "reference.csv").string();
  std::vector<std::string> sim{program, "--csv", reference};
  sim.insert(sim.end(), s.args.begin(), s.args.end());
  ProcessGroup group;
  group.Spawn("dsr-sim", sim, (run / "sim.log").string());
  group.WaitAll(std::chrono::seconds(120));
  const std::string csv = ReadFile((run / csv_name).string());
  return !csv.empty() && csv == ReadFile(reference);
}

FloorResult Bench::RunFloor(const Scenario& s, int index, int round) {
  const fs::path run = dir_ / ("s" + std::to_string(index) + "-" + std::to_string(round) + "-floor");
  fs::create_directories(run);
  const std::string log = (run / "floor.log").string();
  std::vector<std::string> argv{Beside("dsr-floor"), "--csv", (run / "floor.csv").string()};
  argv.insert(argv.end(), s.args.begin(), s.args.end());
  ProcessGroup group;
  group.Spawn("dsr-floor", argv, log);
  const bool in_time = group.WaitAll(std::chrono::seconds(600));
  const Child& c = group.children().front();
  const std::string out = ReadFile(log);
  FloorResult r;
  r.steps_per_s = NumberAfter(out, "floor steps/s: ");
  r.cpu_us_per_agent_step = NumberAfter(out, "floor CPU per agent-step: ");
  r.threads = static_cast<int>(NumberAfter(out, "floor threads per agent process: "));
  if (!in_time) r.failure = "dsr-floor timed out, log in " + log;
  else if (r.steps_per_s <= 0)
    r.failure = "dsr-floor exited with " + std::to_string(c.status) + " (" + LastLine(log) + "), log in " + log;
  r.ok = r.failure.empty();
  r.identical = r.ok && c.status == 0 && MatchesSim(s, Beside("dsr-sim"), run, "floor.csv");
  if (r.ok && r.identical) fs::remove_all(run);
  return r;
}

PeerResult Bench::RunPeer(const std::string& dir, const std::string& steps, int round) {
  const std::string log = (dir_ / ("peer-" + std::to_string(round) + ".log")).string();
  ProcessGroup group;
  group.Spawn("peer", {"/bin/bash", (fs::path(dir) / "run.sh").string(), steps}, log);
  const bool in_time = group.WaitAll(std::chrono::seconds(600));
  PeerResult r;
  const std::string last = LastLine(log);
  std::smatch m;
  if (!in_time) r.failure = "the peer timed out, log in " + log;
  else if (group.children().front().status != 0 || !std::regex_match(last, m, std::regex("([0-9.]+)")))
    r.failure = "the peer exited with " + std::to_string(group.children().front().status) + " (" + last + "), log in " + log;
  else r.steps_per_s = std::stod(m[1]);
  r.ok = r.failure.empty() && r.steps_per_s > 0;
  if (r.ok) fs::remove(log);
  return r;
}

std::string Bench::Refusal(const Scenario& s, const ProgramSet& programs, int index) {
  const fs::path dir = dir_ / ("options" + programs.run_suffix);
  fs::create_directories(dir);
  std::vector<std::string> common = CommonOptions(s, programs, index);
  common.push_back("--help");
  ProcessGroup group;
  // One agent, the source and the monitor with the very options a run gives them, and the sim.
  dsr::support::SpawnNetwork(group, {programs.agent, programs.source, programs.monitor}, 1, common, dir.string());
  std::vector<std::string> sim{programs.sim, "--csv", (dir / "reference.csv").string()};
  sim.insert(sim.end(), s.args.begin(), s.args.end());
  sim.push_back("--help");
  group.Spawn("dsr-sim", sim, (dir / "sim.log").string());
  const bool in_time = group.WaitAll(std::chrono::seconds(60));
  std::string refusal;
  for (const Child& c : group.children()) {
    if (c.status == 0 || !refusal.empty()) continue;
    refusal = in_time ? LastLine(c.log) : c.name + " did not answer --help within 60 s";
  }
  fs::remove_all(dir);
  return refusal;
}

bool Bench::PingPong(const std::vector<std::string>& qos, double& p50, double& p99) {
  const fs::path run = dir_ / "pingpong";
  fs::create_directories(run);
  std::vector<std::string> common{"--domain", std::to_string(domains_.at(0)), "--run-id", "pingpong-" + std::to_string(getpid())};
  common.insert(common.end(), qos.begin(), qos.end());
  common.insert(common.end(), {"--discovery", "simple"});  // no source: no discovery server
  ProcessGroup group;
  std::vector<std::string> pong{Beside("dsr-pingpong"), "--role", "pong"},
      ping{Beside("dsr-pingpong"), "--role", "ping"};
  pong.insert(pong.end(), common.begin(), common.end());
  ping.insert(ping.end(), common.begin(), common.end());
  group.Spawn("pong", pong, (run / "pong.log").string());
  group.Spawn("ping", ping, (run / "ping.log").string());
  group.WaitAll(std::chrono::seconds(120));
  const std::string out = ReadFile((run / "ping.log").string());
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("p50 ([0-9.]+) p90 [0-9.]+ p99 ([0-9.]+)"))) return false;
  p50 = std::stod(m[1]);
  p99 = std::stod(m[2]);
  fs::remove_all(run);
  return true;
}

ClockFloorResult Bench::ClockFloor(const std::string& dt, const std::string& periods,
                                   const std::vector<std::string>& extra) {
  const std::string log = (dir_ / "clock-floor.log").string();
  std::vector<std::string> argv{Beside("dsr-clock-floor"), "--dt", dt, "--periods", periods};
  argv.insert(argv.end(), extra.begin(), extra.end());
  ProcessGroup group;
  group.Spawn("clock floor", argv, log);
  group.WaitAll(std::chrono::seconds(120));
  std::smatch m;
  const std::string out = ReadFile(log);
  if (!std::regex_search(out, m, std::regex("late \\(([0-9.e+-]+)%\\), worst ([0-9.e+-]+) us"))) return {};
  fs::remove(log);
  return {true, std::stod(m[1]), std::stod(m[2])};
}

}  // namespace dsr::bench
