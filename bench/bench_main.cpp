// dsr-bench: the distributed network's speed, start-up time and memory on this machine, with the
// one-hop DDS latency measured in the same run, as one Markdown table: every row run --repeat times,
// the rows taking turns, the median shown beside each run. Lockstep results are
// checked bit for bit against dsr-sim.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/support/domain_lease.hpp"
#include "dsr/support/processes.hpp"

namespace {

namespace fs = std::filesystem;
using dsr::support::Child;
using dsr::support::ProcessGroup;
using dsr::support::ReadFile;

struct Scenario {
  std::string label;
  int agents;
  std::vector<std::string> args;  // scenario options
  std::string dt;                 // real time: the clock period [s]; lockstep: empty
};

struct ClockFloorResult {
  bool ok = false;
  double late_percent = 0, worst_us = 0;
};

struct Result {
  bool ok = false;
  std::string failure;
  double steps_per_s = 0, ready_s = 0, cpu_ms_per_step = 0;
  double pss_mb = 0, rss_mb = 0;
  bool identical = false;
  std::string json;  // the monitor's metrics
};

double JsonNumber(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  return std::regex_search(json, m, pattern) ? std::stod(m[1]) : -1.0;
}

// utime + stime of a live process, in seconds.
double CpuSecondsOf(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream fields(text.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; fields >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

std::string Fixed(double v, int digits);  // below

class Bench {
 public:
  // The ping-pong runs in DDS domain domains[0], scenario i in domains[1 + i].
  Bench(fs::path dir, std::vector<int> domains) : dir_(std::move(dir)), domains_(std::move(domains)) {
    fs::create_directories(dir_);
  }

  // Scenario `index` (its DDS domain), repetition `round` (its directory, kept if it fails).
  Result RunScenario(const Scenario& s, int index, int round) {
    const fs::path run = dir_ / ("s" + std::to_string(index) + "-" + std::to_string(round));
    fs::create_directories(run);
    auto path = [&](const std::string& f) { return (run / f).string(); };
    std::vector<std::string> common = s.args;
    common.insert(common.end(), {"--domain", std::to_string(domains_.at(static_cast<size_t>(1 + index))), "--run-id",
                                 "bench-" + std::to_string(getpid()) + "-" + std::to_string(index)});
    ProcessGroup group;
    dsr::support::SpawnNetwork(group, {DSR_AGENT, DSR_SOURCE, DSR_MONITOR}, s.agents, common, run.string());

    Result r;
    double cpu_at_go = -1;
    long pss_sum = 0, rss_sum = 0, samples = 0;
    auto last_sample = std::chrono::steady_clock::now();
    const bool in_time = group.WaitAll(std::chrono::seconds(600), [&] {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_sample < std::chrono::milliseconds(250)) return;
      last_sample = now;
      if (cpu_at_go < 0 && ReadFile(path("source.log")).find(" GO ") != std::string::npos) {
        cpu_at_go = 0;  // CPU spent before the first step (discovery) is not a step's cost
        for (const Child& c : group.children()) cpu_at_go += CpuSecondsOf(c.pid);
      }
      if (cpu_at_go < 0) return;
      for (int i = 0; i < s.agents; ++i) {
        const auto m = dsr::support::ReadMemory(group.children()[static_cast<size_t>(i)].pid);
        pss_sum += m.pss_kib;
        rss_sum += m.rss_kib;
        ++samples;
      }
    });
    double cpu_total = 0;
    for (const Child& c : group.children()) {
      cpu_total += c.cpu_seconds;
      if (c.status != 0 && r.failure.empty())
        r.failure = c.name + " exited with " + std::to_string(c.status) + ", logs in " + run.string();
    }
    if (!in_time && r.failure.empty()) r.failure = "timed out, logs in " + run.string();
    const std::string json = ReadFile(path("run.json"));
    const double steps = JsonNumber(json, "steps");
    r.steps_per_s = JsonNumber(json, "steps_per_s");
    r.ready_s = JsonNumber(json, "ready_s");
    if (cpu_at_go >= 0 && steps > 0) r.cpu_ms_per_step = 1000.0 * (cpu_total - cpu_at_go) / steps;
    if (samples > 0) {
      r.pss_mb = static_cast<double>(pss_sum) / static_cast<double>(samples) / 1024.0;
      r.rss_mb = static_cast<double>(rss_sum) / static_cast<double>(samples) / 1024.0;
    }
    r.json = json;
    r.ok = r.failure.empty();
    if (!s.dt.empty()) {  // real time is not meant to equal the lockstep bits
      if (r.ok) fs::remove_all(run);
      return r;
    }
    // The same scenario through the reference simulator: the bits must agree.
    std::vector<std::string> sim{DSR_SIM, "--csv", path("reference.csv")};
    sim.insert(sim.end(), s.args.begin(), s.args.end());
    ProcessGroup reference;
    reference.Spawn("dsr-sim", sim, path("sim.log"));
    reference.WaitAll(std::chrono::seconds(120));
    const std::string csv = ReadFile(path("run.csv"));
    r.identical = !csv.empty() && csv == ReadFile(path("reference.csv"));
    if (r.ok) fs::remove_all(run);
    return r;
  }

  // One-hop latency floor: p50 and p99 round trip between two processes, in microseconds.
  bool PingPong(const std::vector<std::string>& qos, double& p50, double& p99) {
    const fs::path run = dir_ / "pingpong";
    fs::create_directories(run);
    std::vector<std::string> common{"--domain", std::to_string(domains_.at(0)), "--run-id", "pingpong-" + std::to_string(getpid())};
    common.insert(common.end(), qos.begin(), qos.end());
    common.insert(common.end(), {"--discovery", "simple"});  // no source: no discovery server
    ProcessGroup group;
    std::vector<std::string> pong{DSR_PINGPONG, "--role", "pong"}, ping{DSR_PINGPONG, "--role", "ping"};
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

  // The real-time floor: the late wake-ups of one clock thread alone at `dt` over `periods`.
  ClockFloorResult ClockFloor(const std::string& dt, const std::string& periods, const std::vector<std::string>& extra) {
    const std::string log = (dir_ / "clock-floor.log").string();
    std::vector<std::string> argv{DSR_CLOCK_FLOOR, "--dt", dt, "--periods", periods};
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

 private:
  fs::path dir_;
  std::vector<int> domains_;
};

// The DDS domains of the ping-pong and of each of `rows` rows: first..first + rows with
// --first-domain, else leased like every test's (support/domain_lease.hpp, held in `leases` for
// the whole benchmark), so a benchmark never shares a domain with a test or another benchmark.
std::vector<int> BenchDomains(const dsr::cli::CommandLine& cli, size_t rows,
                              std::vector<dsr::support::DomainLease>& leases) {
  std::vector<int> domains;
  if (cli.has("first-domain")) {
    const int first_domain = cli.get<int>("first-domain");
    if (first_domain < 0 || first_domain + rows > 232)
      throw std::invalid_argument("--first-domain: " + std::to_string(first_domain) + " leaves no room for " +
                                  std::to_string(rows) + " rows in DDS domains 0..232");
    for (size_t i = 0; i <= rows; ++i) domains.push_back(first_domain + static_cast<int>(i));
    return domains;
  }
  for (size_t i = 0; i <= rows; ++i) {
    leases.emplace_back();
    domains.push_back(leases.back().domain());
  }
  return domains;
}

// The DDS Security files of grid:`g` in `dir`, made by security/make-security.sh. Returns "" on
// success, else why not: the secure rows are then left out, the rest of the table is not.
std::string MakeCertificates(const std::string& g, const fs::path& dir) {
  const std::string log = (dir.parent_path() / ("certificates-" + g + ".log")).string();
  ProcessGroup group;
  group.Spawn("make-security.sh", {DSR_MAKE_SECURITY, "--graph", "grid:" + g, "--out", dir.string(),
                                   "--dsr-sim", DSR_SIM, "--force"}, log);
  if (!group.WaitAll(std::chrono::seconds(300))) return "make-security.sh timed out";
  if (group.at("make-security.sh").status == 0) return "";
  std::string text = ReadFile(log);
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text.substr(text.rfind('\n') + 1);
}

// The certificate directories made for the secure rows, removed with their logs when it goes.
struct CertificateDirs {
  std::vector<fs::path> dirs;
  CertificateDirs() = default;
  CertificateDirs(const CertificateDirs&) = delete;
  CertificateDirs& operator=(const CertificateDirs&) = delete;
  ~CertificateDirs() {
    std::error_code ignored;
    for (const fs::path& dir : dirs) {
      fs::remove_all(dir, ignored);
      fs::remove(dir.string() + ".log", ignored);
    }
  }
};

bool Contains(const std::vector<std::string>& args, const std::string& option) {
  return std::find(args.begin(), args.end(), option) != args.end();
}

// Beside a grid's plain row: the same grid with --secure, and without security but with the two
// settings --secure implies (transport delivery, simple discovery), which cost something alone.
void AddSecureRows(const Scenario& plain, const std::string& certificates, std::vector<Scenario>& scenarios) {
  Scenario transport = plain;
  transport.label += ", --delivery transport --discovery simple";
  if (!Contains(transport.args, "--delivery")) transport.args.insert(transport.args.end(), {"--delivery", "transport"});
  if (!Contains(transport.args, "--discovery")) transport.args.insert(transport.args.end(), {"--discovery", "simple"});
  scenarios.push_back(transport);
  Scenario secure = plain;
  secure.label += ", --secure";
  secure.args.insert(secure.args.end(), {"--secure", certificates});
  // Measured: the security handshakes alone have held the start barrier for 15-19 s on a busy
  // 2-core machine (1.8-3.5 s when it was quiet); the default 30 s wait is too close.
  if (!Contains(secure.args, "--ready-timeout")) secure.args.insert(secure.args.end(), {"--ready-timeout", "120"});
  scenarios.push_back(secure);
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

// The median of `field` over the runs that succeeded (the lower middle one of an even count),
// 0 if none did.
double MedianOfGood(const std::vector<Result>& runs, double Result::*field) {
  std::vector<double> values;
  for (const Result& r : runs)
    if (r.ok) values.push_back(r.*field);
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[(values.size() - 1) / 2];
}

// The index of the run whose `key` is the median (the lower middle one of an even count).
template <typename Key>
size_t MedianIndex(const std::vector<Result>& runs, Key key) {
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key(runs[a]) < key(runs[b]); });
  return order[(order.size() - 1) / 2];
}

std::string LatePercent(const Result& r) {
  const double late = JsonNumber(r.json, "late_fraction");
  return r.ok && late >= 0 ? Fixed(100.0 * late, 2) + "%" : std::string("failed");
}

std::string FloorText(const ClockFloorResult& f, bool with_worst) {
  if (!f.ok) return "-";
  return Fixed(f.late_percent, 2) + "%" + (with_worst ? " (worst " + Fixed(f.worst_us, 0) + " us)" : "");
}

// The default's levers, each turned alone in a row beside it, so their effect is measured in the
// same run: the topic layout, the scheduling policy and, in real time, who writes the clock's
// state. A lever the caller set is left alone.
void AddLeverRows(const Scenario& s, const std::vector<std::string>& extra, std::vector<Scenario>& rows) {
  std::vector<std::pair<std::string, std::string>> levers{{"--topics", "per-sender"}, {"--scheduling", "normal"}};
  if (!s.dt.empty()) levers.emplace_back("--rt-write", "clock");
  for (const auto& [option, value] : levers) {
    if (Contains(extra, option)) continue;
    Scenario lever = s;
    lever.label += ", " + option + " " + value;
    lever.args.insert(lever.args.end(), {option, value});
    rows.push_back(lever);
  }
}

int Run(int argc, char** argv) {
  namespace po = dsr::cli::po;
  dsr::cli::CommandLine cli("dsr-bench", "benchmark of the distributed DSR network");
  // clang-format off
  cli.own().add_options()
    ("grids", po::value<std::string>()->default_value("3x3,5x5,7x7,10x10"), "square grids to run")
    ("bench-steps", po::value<long long>()->default_value(5000), "lockstep steps per scenario")
    ("first-domain", po::value<int>(),
        "DDS domain of the ping-pong, the rows taking the next ones (default: free domains, leased in /tmp/dsr-domains)")
    ("repeat", po::value<int>()->default_value(3), "runs of every row, taking turns; the table shows the median and each run")
    ("work-dir", po::value<std::string>()->default_value("/tmp/dsr-bench"), "logs of failed runs")
    ("extra", po::value<std::string>()->default_value(""), "more options for every process, e.g. \"--timeout 10\"")
    ("realtime-dts", po::value<std::string>()->default_value("0.00075131,0.0015"),
        "dt values [s] of the real-time runs on grid:5x5 (empty: none)")
    ("secure-grids", po::value<std::string>()->default_value("3x3"),
        "grids also run with DDS Security (--secure), beside their plain row (empty: none)");
  // clang-format on
  if (!cli.Parse(argc, argv)) return 0;
  const int repeat = cli.get<int>("repeat");
  if (repeat < 1) throw std::invalid_argument("--repeat: must be at least 1, got " + std::to_string(repeat));
  const std::string steps = std::to_string(cli.get<long long>("bench-steps"));
  // The distributed-run options given to dsr-bench itself go to every process it starts.
  std::vector<std::string> extra{"--cpu-affinity", cli.get<std::string>("cpu-affinity"),
                                 "--transport", cli.get<std::string>("transport")};
  if (cli.get<bool>("reliable")) extra.push_back("--reliable");
  {
    std::istringstream words(cli.get<std::string>("extra"));
    for (std::string w; words >> w;) extra.push_back(w);
  }
  std::vector<Scenario> scenarios;
  const fs::path work = cli.get<std::string>("work-dir") + "/" + std::to_string(getpid());
  const std::string secure_grids = "," + cli.get<std::string>("secure-grids") + ",";
  std::vector<std::string> notes;
  CertificateDirs certificate_dirs;  // removed at the end, also on an error: they hold a CA's private key
  std::stringstream grids(cli.get<std::string>("grids"));
  for (std::string g; std::getline(grids, g, ',');) {
    const size_t x = g.find('x');
    if (x == std::string::npos) throw std::invalid_argument("--grids: expected RxC items, got '" + g + "'");
    const int agents = std::stoi(g.substr(0, x)) * std::stoi(g.substr(x + 1));
    Scenario s{"grid:" + g + " lockstep", agents, {"--graph", "grid:" + g, "--steps", steps}, ""};
    // Past 50 processes on 2 cores, discovery alone can take longer than the default barrier wait.
    if (agents > 50) s.args.insert(s.args.end(), {"--ready-timeout", "120", "--timeout", "30"});
    s.args.insert(s.args.end(), extra.begin(), extra.end());
    scenarios.push_back(s);
    if (g == "5x5") AddLeverRows(s, extra, scenarios);
    if (secure_grids.find("," + g + ",") == std::string::npos) continue;
    const fs::path certificates = work / ("certificates-" + g);
    fs::create_directories(work);
    if (const std::string why = MakeCertificates(g, certificates); !why.empty())
      notes.push_back("grid:" + g + " --secure left out: " + why);
    else
      AddSecureRows(s, certificates.string(), scenarios);
    certificate_dirs.dirs.push_back(certificates);
  }
  std::vector<Scenario> realtime;
  std::stringstream dts(cli.get<std::string>("realtime-dts"));
  for (std::string dt; std::getline(dts, dt, ',');) {
    Scenario s{"grid:5x5 real time, dt = " + dt + " s", 25,
               {"--graph", "grid:5x5", "--steps", steps, "--mode", "realtime", "--dt", dt}, dt};
    s.args.insert(s.args.end(), extra.begin(), extra.end());
    realtime.push_back(s);
    AddLeverRows(s, extra, realtime);
  }
  std::vector<dsr::support::DomainLease> leases;  // held until the benchmark ends
  const std::vector<int> domains = BenchDomains(cli, scenarios.size() + realtime.size(), leases);
  std::cerr << "dsr-bench: DDS domains";  // for a caller's /dev/shm check (bench_smoke_test.sh)
  for (int d : domains) std::cerr << ' ' << d;
  std::cerr << std::endl;
  Bench bench(work, domains);
  double p50 = 0, p99 = 0;
  const bool have_floor = bench.PingPong(extra, p50, p99);
  const double hop_ms = p50 / 2000.0;
  std::vector<std::string> rt_priority;  // the agents' clock priority, if --extra sets it
  for (size_t i = 0; i + 1 < extra.size(); ++i)
    if (extra[i] == "--rt-priority") rt_priority = {extra[i], extra[i + 1]};
  // Every row once per round, rounds one after another: a slow phase of the machine then falls
  // on every row alike, and the rows stay comparable side by side.
  std::vector<std::vector<Result>> lockstep_runs(scenarios.size()), realtime_runs(realtime.size());
  std::vector<std::vector<ClockFloorResult>> floors(realtime.size());
  for (int round = 0; round < repeat; ++round) {
    for (size_t i = 0; i < scenarios.size(); ++i) {
      lockstep_runs[i].push_back(bench.RunScenario(scenarios[i], static_cast<int>(i), round));
      std::cerr << "dsr-bench: round " << round + 1 << " of " << repeat << ": " << scenarios[i].label << ": "
                << Fixed(lockstep_runs[i].back().steps_per_s, 0) << " steps/s" << std::endl;
    }
    for (size_t i = 0; i < realtime.size(); ++i) {
      realtime_runs[i].push_back(bench.RunScenario(realtime[i], static_cast<int>(scenarios.size() + i), round));
      // Right after the network, on the same machine state: the floor for the same dt and length.
      floors[i].push_back(bench.ClockFloor(realtime[i].dt, steps, rt_priority));
      std::cerr << "dsr-bench: round " << round + 1 << " of " << repeat << ": " << realtime[i].label << ": "
                << LatePercent(realtime_runs[i].back()) << " late" << std::endl;
    }
  }
  std::cout << "one DDS hop (2-process ping-pong, same transport and QoS): round trip p50 "
            << Fixed(p50, 1) << " us, p99 " << Fixed(p99, 1) << " us; one hop = " << Fixed(hop_ms * 1000, 1)
            << " us\n";
  std::cout << "each row: the median of " << repeat << (repeat == 1 ? " run" : " runs, the rows taking turns")
            << "\n\n";
  std::cout << "| scenario | processes | steps/s | each run's steps/s | ms/step | steps per hop-time (ms/step / hop) | ready s | PSS/agent MB | RSS/agent MB | CPU ms/step (all processes) | bit-identical to dsr-sim |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  int failures = 0;
  for (size_t i = 0; i < scenarios.size(); ++i) {
    const std::vector<Result>& runs = lockstep_runs[i];
    auto median = [&](double Result::*field) { return MedianOfGood(runs, field); };
    const double steps_per_s = median(&Result::steps_per_s);
    const double ms_per_step = steps_per_s > 0 ? 1000.0 / steps_per_s : 0.0;
    std::string each, failure;
    int identical = 0;
    for (const Result& r : runs) {
      each += (each.empty() ? "" : " / ") + (r.ok ? Fixed(r.steps_per_s, 0) : std::string("failed"));
      identical += r.ok && r.identical;
      if (!r.ok && failure.empty()) failure = " " + r.failure;
    }
    failures += static_cast<int>(runs.size()) - identical;
    std::cout << "| " << scenarios[i].label << " | " << scenarios[i].agents + 2 << " | " << Fixed(steps_per_s, 0)
              << " | " << each << " | " << Fixed(ms_per_step, 3) << " | "
              << (have_floor ? Fixed(ms_per_step / hop_ms, 1) : "-") << " | " << Fixed(median(&Result::ready_s), 2)
              << " | " << Fixed(median(&Result::pss_mb), 2) << " | " << Fixed(median(&Result::rss_mb), 1) << " | "
              << Fixed(median(&Result::cpu_ms_per_step), 3) << " | "
              << (identical == static_cast<int>(runs.size()) ? std::string("yes")
                                                             : "NO (" + std::to_string(identical) + " of " +
                                                                   std::to_string(runs.size()) + ")")
              << " |" << failure << "\n";
  }
  for (const std::string& note : notes) std::cout << "\n" << note << "\n";
  if (!realtime.empty()) {
    std::cout << "\n| real-time run | late updates | each run's late updates (late wake-ups of one clock thread alone right after it: the machine's floor) | floor beside the median run | input staleness mean / max [steps] | inputs as fresh as lockstep | T_s real time / lockstep [s] | Delta* real time / lockstep |\n"
              << "|---|---|---|---|---|---|---|---|\n";
  }
  for (size_t i = 0; i < realtime.size(); ++i) {
    const std::vector<Result>& runs = realtime_runs[i];
    std::string each, failure;
    for (size_t k = 0; k < runs.size(); ++k) {
      failures += !runs[k].ok;
      if (!runs[k].ok && failure.empty()) failure = " " + runs[k].failure;
      each += (each.empty() ? "" : " / ") + LatePercent(runs[k]) + " (" + FloorText(floors[i][k], false) + ")";
    }
    const size_t m = MedianIndex(runs, [](const Result& r) { return JsonNumber(r.json, "late_fraction"); });
    const Result& r = runs[m];
    auto num = [&](const std::string& key, int digits) {
      const double v = JsonNumber(r.json, key);
      return v < 0 ? std::string("-") : Fixed(v, digits);
    };
    std::cout << "| " << realtime[i].label << " | " << LatePercent(r) << " | " << each << " | "
              << FloorText(floors[i][m], true) << " | " << num("staleness_mean_steps", 2) << " / "
              << num("staleness_max_steps", 0) << " | " << Fixed(100.0 * JsonNumber(r.json, "fresh_input_fraction"), 1)
              << "% | " << num("settling_time", 4) << " / " << num("lockstep_settling_time", 4) << " | "
              << num("delta_star", 3) << " / " << num("lockstep_delta_star", 3) << " |" << failure << "\n";
  }
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-bench", [&] { return Run(argc, argv); });
}
