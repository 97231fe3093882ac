#pragma once
// The benchmark's runs: one scenario through one set of programs (this build's, or another
// commit's), the one-hop DDS floor and the real-time clock floor. dsr-bench (bench_main.cpp)
// takes turns over them; table.cpp prints what they measured.
#include <filesystem>
#include <string>
#include <vector>

namespace dsr::bench {

struct Scenario {
  std::string label;
  int agents;
  std::vector<std::string> args;  // scenario options
  std::string dt;                 // real time: the clock period [s]; lockstep: empty
  bool floor = false;             // a grid's plain lockstep row: dsr-floor runs beside it
  /// The agents forked by one `dsr-agent --ids all`, as launch/run.sh starts them; false: one
  /// `dsr-agent --id I` started per agent.
  bool forked = true;
  bool realtime() const { return !dt.empty(); }
  /// The value of its --graph.
  std::string graph() const;
};

struct ClockFloorResult {
  bool ok = false;
  double late_percent = 0, worst_us = 0;
};

/// Threads of a running agent (agent 1), the source and the monitor: the most seen while it ran.
struct ThreadCounts {
  int agent = -1, source = -1, monitor = -1;
};

struct Result {
  bool ok = false;
  std::string failure;
  double steps_per_s = 0, ready_s = 0, cpu_ms_per_step = 0;
  double pss_mb = 0, rss_mb = 0;
  ThreadCounts threads;
  bool identical = false;
  std::string json;        // the monitor's metrics
  ClockFloorResult floor;  // real time: one clock thread alone right after the run
};

/// One run of dsr-floor: the same lockstep without middleware (bench/floor.cpp).
struct FloorResult {
  bool ok = false;  ///< ran to its end (identical or not)
  std::string failure;
  double steps_per_s = 0;           ///< the slowest agent's
  double cpu_us_per_agent_step = 0;  ///< the agents' CPU while stepping / (n x steps)
  int threads = -1;                  ///< of an agent process
  bool identical = false;            ///< its CSV equals dsr-sim's byte for byte
};

/// One run of an external peer, `DIR/run.sh STEPS` printing its steps/s (--peer-dir).
struct PeerResult {
  bool ok = false;
  std::string failure;
  double steps_per_s = 0;
};

/// The programs one side of a comparison runs, and its name in the table.
struct ProgramSet {
  std::string label;
  std::string agent, source, monitor, sim;
  std::string run_suffix;  // of its runs' directories and run ids: "" for this build
  bool has_ids = true;     // its dsr-agent has --ids (an earlier commit's may not)
};

/// The program `name` beside dsr-bench: in bin/ once installed; in the build tree bench/
/// (bench/CMakeLists.txt links this build's programs there). No path is compiled in, so an
/// installed dsr-bench never refers to the build tree.
std::string Beside(const std::string& name);
/// This build's programs.
ProgramSet ThisBuild(const std::string& label);
/// dsr-agent, dsr-source, dsr-monitor and dsr-sim in `dir`, built from another commit; without a
/// dsr-sim there, this build's, and `note` says so. Throws std::invalid_argument naming
/// --baseline-bin and the program missing.
ProgramSet FromDirectory(const std::string& dir, const std::string& label, std::string& note);

/// The number after "key": in the monitor's JSON, -1 if absent.
double JsonNumber(const std::string& json, const std::string& key);
std::string Fixed(double v, int digits);
/// A real-time run's late updates, "12.34%", or "failed".
std::string LatePercent(const Result& r);

class Bench {
 public:
  /// The ping-pong runs in DDS domain domains[0], scenario i in domains[1 + i]; runs
  /// write their logs under `dir`, removed when they succeed.
  Bench(std::filesystem::path dir, std::vector<int> domains);

  /// Scenario `index` (its DDS domain) with `programs`, repetition `round` (its directory, kept
  /// if it fails). A lockstep run is checked bit for bit against `programs.sim`.
  Result RunScenario(const Scenario& s, const ProgramSet& programs, int index, int round);
  /// "" if every program of `programs` accepts the options scenario `index` gives it (asked with
  /// --help, which parses them first), else the first refusal as the program printed it.
  std::string Refusal(const Scenario& s, const ProgramSet& programs, int index);
  /// Scenario `index`'s network through dsr-floor, repetition `round` (its directory kept if it
  /// fails), its CSV checked byte for byte against this build's dsr-sim.
  FloorResult RunFloor(const Scenario& s, int index, int round);
  /// `dir`/run.sh `steps`, repetition `round`: its last line is its steps/s.
  PeerResult RunPeer(const std::string& dir, const std::string& steps, int round);
  /// One-hop latency floor: p50 and p99 round trip between two processes, in microseconds.
  bool PingPong(const std::vector<std::string>& qos, double& p50, double& p99);
  /// The real-time floor: the late wake-ups of one clock thread alone at `dt` over `periods`.
  ClockFloorResult ClockFloor(const std::string& dt, const std::string& periods,
                              const std::vector<std::string>& extra);

 private:
  std::vector<std::string> CommonOptions(const Scenario& s, const ProgramSet& programs, int index) const;
  Result RunNetwork(const Scenario& s, const ProgramSet& programs, int index, const std::filesystem::path& run);
  bool MatchesSim(const Scenario& s, const std::string& sim, const std::filesystem::path& run,
                  const std::string& csv = "run.csv");
  std::filesystem::path dir_;
  std::vector<int> domains_;
};

}  // namespace dsr::bench
