// dsr-bench: the distributed network's speed, start-up time and memory on this machine, with the
// one-hop DDS latency measured in the same run, as one Markdown table: every row run --repeat times,
// the rows taking turns, the median shown beside each run. Lockstep results are checked bit for
// bit against dsr-sim. With --baseline-bin, every row is also run by another commit's programs,
// the two taking turns within each round, and the table shows both with the ratio between them.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench.hpp"
#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/cli/run_options.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/support/domain_lease.hpp"
#include "dsr/support/processes.hpp"
#include "table.hpp"

namespace {

namespace fs = std::filesystem;
using dsr::bench::Bench;
using dsr::bench::Fixed;
using dsr::bench::FloorResult;
using dsr::bench::ProgramSet;
using dsr::bench::Result;
using dsr::bench::Row;
using dsr::bench::Scenario;
using dsr::support::ProcessGroup;
using dsr::support::ReadFile;

// The DDS Security files of grid:`g` in `dir`, made by security/make-security.sh with the
// streams' protection `streams`. Returns "" on success, else why not: the secure rows are then
// left out, the rest of the table is not.
std::string MakeCertificates(const std::string& g, const std::string& streams, const fs::path& dir) {
  const std::string log = (dir.parent_path() / (dir.filename().string() + ".log")).string();
  ProcessGroup group;
  group.Spawn("make-security.sh", {dsr::bench::Beside("dsr-make-security"), "--graph", "grid:" + g, "--out",
                                   dir.string(), "--stream-protection", streams, "--dsr-sim",
                                   dsr::bench::Beside("dsr-sim"), "--force"},
              log);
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

// Beside a grid's plain row: the same grid without security but with the transport --secure
// defaults to (UDP), which costs something alone, then with --secure, once per
// protection of the streams in `certificates` (protection, directory).
void AddSecureRows(const Scenario& plain, const std::vector<std::pair<std::string, fs::path>>& certificates,
                   std::vector<Scenario>& scenarios) {
  Scenario implied = plain;
  implied.label += ", --transport udp";
  if (!Contains(implied.args, "--transport")) implied.args.insert(implied.args.end(), {"--transport", "udp"});
  scenarios.push_back(implied);
  for (const auto& [streams, dir] : certificates) {
    Scenario secure = plain;
    secure.label += ", --secure (streams " + streams + ")";
    secure.args.insert(secure.args.end(), {"--secure", dir.string()});
    scenarios.push_back(secure);
  }
}

// The default's levers, each turned alone in a row beside it, so their effect is measured in the
// same run: the topic layout, the scheduling policy, the placement and, in real time, who writes
// the clock's state. A lever the caller set is left alone.
void AddLeverRows(const Scenario& s, const std::vector<std::string>& extra, std::vector<Scenario>& rows) {
  std::vector<std::pair<std::string, std::string>> levers{
      {"--topics", "per-sender"}, {"--scheduling", "normal"}, {"--cpu-affinity", "none"}};
  if (s.realtime()) levers.emplace_back("--rt-write", "thread");
  for (const auto& [option, value] : levers) {
    if (Contains(extra, option)) continue;
    Scenario lever = s;
    lever.label += ", " + option + " " + value;
    lever.args.insert(lever.args.end(), {option, value});
    rows.push_back(lever);
  }
}

// The agents started one by one (dsr-agent --id I each), as a user starting the programs by
// hand does, beside the default of launch/run.sh: forked by one dsr-agent --ids. And what the
// randomized code layout costs there (forked agents share their parent's layout either way).
void AddOneByOneRows(const Scenario& s, std::vector<Scenario>& rows) {
  Scenario one_by_one = s;
  one_by_one.label += ", agents started one by one (--id)";
  one_by_one.forked = false;
  rows.push_back(one_by_one);
  one_by_one.label += ", --code-layout random";
  one_by_one.args.insert(one_by_one.args.end(), {"--code-layout", "random"});
  rows.push_back(one_by_one);
}

// What carrying a vector state costs: the same grid with --dim 2 (the turn), each sample two
// components and each agent two laws; its vector CSV must equal dsr-sim's like every row's.
void AddVectorRow(const Scenario& s, std::vector<Scenario>& rows) {
  Scenario planar = s;
  planar.label += ", --dim 2 (turn)";
  planar.args.insert(planar.args.end(), {"--dim", "2", "--profile", "turn"});
  rows.push_back(planar);
}

// What reading the run from another DDS costs: the same grid with --interop (simple discovery,
// per-sender topics, transport delivery, docs/interop.md), unless the caller set it.
void AddInteropRow(const Scenario& s, const std::vector<std::string>& extra, std::vector<Scenario>& rows) {
  if (Contains(extra, "--interop")) return;
  Scenario interop = s;
  interop.label += ", --interop";
  interop.args.push_back("--interop");
  rows.push_back(interop);
}

// The options dsr-bench gives every process it starts: the distributed-run options given to
// dsr-bench itself, then the words of --extra.
std::vector<std::string> ExtraOptions(const dsr::config::RunSettings& run, const dsr::cli::BenchOptions& o) {
  std::vector<std::string> extra;
  if (run.given.cpu_affinity) extra.insert(extra.end(), {"--cpu-affinity", run.cpu_affinity.text});
  // Given only when asked for: --secure chooses its own transport.
  if (run.given.transport)
    extra.insert(extra.end(), {"--transport", dsr::cli::RunOptions().transport.WordOf(run.transport)});
  if (run.reliable) extra.push_back("--reliable");
  std::istringstream words(o.extra);
  for (std::string w; words >> w;) extra.push_back(w);
  return extra;
}

// The agents of a grid of --grids or --secure-grids, "RxC".
int AgentsOf(const std::string& grid) {
  const size_t x = grid.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == grid.size())
    throw std::invalid_argument("--grids, --secure-grids: expected RxC items, got '" + grid + "'");
  return std::stoi(grid.substr(0, x)) * std::stoi(grid.substr(x + 1));
}

// The DDS Security files of every grid of --secure-grids, once per protection of
// --secure-streams, in `work`; a grid whose files could not be made gets a note instead.
struct SecureFiles {
  std::map<std::string, std::vector<std::pair<std::string, fs::path>>> by_grid;  // grid -> (streams, dir)
  CertificateDirs made;
};

void MakeSecureFiles(const dsr::cli::BenchOptions& o, const fs::path& work, std::vector<std::string>& notes,
                     SecureFiles& files) {
  std::stringstream grids(o.secure_grids);
  for (std::string g; std::getline(grids, g, ',');) {
    std::stringstream protections(o.secure_streams);
    bool first = true;
    for (std::string streams; std::getline(protections, streams, ','); first = false) {
      if (!first && AgentsOf(g) > 50) {  // a secure start of 100 agents alone takes a minute or more
        notes.push_back("grid:" + g + " --secure (streams " + streams +
                        ") left out: past 50 agents only the first of --secure-streams");
        continue;
      }
      const fs::path dir = work / ("certificates-" + g + "-" + streams);
      fs::create_directories(work);
      files.made.dirs.push_back(dir);
      if (const std::string why = MakeCertificates(g, streams, dir); !why.empty())
        notes.push_back("grid:" + g + " --secure (streams " + streams + ") left out: " + why);
      else
        files.by_grid[g].emplace_back(streams, dir);
    }
  }
}

// The rows of --grids: each grid in lockstep, grid:5x5 with its levers and --interop beside it,
// each grid of --secure-grids with its secure rows.
std::vector<Scenario> LockstepScenarios(const dsr::cli::BenchOptions& o, const std::string& steps,
                                        const std::vector<std::string>& extra, const SecureFiles& secure) {
  std::vector<Scenario> scenarios;
  std::stringstream grids(o.grids);
  for (std::string g; std::getline(grids, g, ',');) {
    const int agents = AgentsOf(g);
    // Every row runs the programs' defaults. Past 100 agents fewer steps, each costing n times more.
    const bool large = agents > 100;
    const std::string grid_steps = large ? std::to_string(std::max(200, std::stoi(steps) * 100 / agents)) : steps;
    Scenario s{"grid:" + g + " lockstep", agents, {"--graph", "grid:" + g, "--steps", grid_steps}, ""};
    s.args.insert(s.args.end(), extra.begin(), extra.end());
    Scenario plain = s;
    plain.floor = true;  // the lever, interop and secure rows below are the same graph: no floor of their own
    scenarios.push_back(plain);
    if (g == "5x5") {
      AddLeverRows(s, extra, scenarios);
      AddOneByOneRows(s, scenarios);
      AddVectorRow(s, scenarios);
      AddInteropRow(s, extra, scenarios);
    }
    if (const auto it = secure.by_grid.find(g); it != secure.by_grid.end()) AddSecureRows(s, it->second, scenarios);
  }
  return scenarios;
}

// The rows of --realtime-dts: grid:5x5 in real time at each dt, with its levers beside it, and
// with grid:5x5's first --secure files (signed or encrypted streams cost grid:5x5 about 7 ms of
// CPU a step: no dt near a millisecond can keep up).
std::vector<Scenario> RealtimeScenarios(const std::string& dts_text, const std::string& steps,
                                        const std::vector<std::string>& extra, const SecureFiles& secure) {
  std::vector<Scenario> realtime;
  std::stringstream dts(dts_text);
  for (std::string dt; std::getline(dts, dt, ',');) {
    Scenario s{"grid:5x5 real time, dt = " + dt + " s", 25,
               {"--graph", "grid:5x5", "--steps", steps, "--mode", "realtime", "--dt", dt}, dt};
    s.args.insert(s.args.end(), extra.begin(), extra.end());
    realtime.push_back(s);
    AddLeverRows(s, extra, realtime);
    if (const auto it = secure.by_grid.find("5x5"); it != secure.by_grid.end()) {
      const auto& [streams, dir] = it->second.front();
      Scenario secured = s;
      secured.label += ", --secure (streams " + streams + ")";
      secured.args.insert(secured.args.end(), {"--secure", dir.string()});
      realtime.push_back(secured);
    }
  }
  return realtime;
}

// This build's programs and, before them with --baseline-bin, the baseline's.
std::vector<ProgramSet> ProgramSets(const dsr::cli::BenchOptions& o, std::vector<std::string>& notes) {
  const std::string label = o.label, baseline = o.baseline_label;
  for (const auto& [option, text] : {std::pair{"--label", label}, std::pair{"--baseline-label", baseline}})
    if (text.empty() || text.find('|') != std::string::npos)
      throw std::invalid_argument(std::string(option) + ": must be a non-empty text without '|', got '" + text + "'");
  const std::string dir = o.baseline_bin;
  if (dir.empty()) return {dsr::bench::ThisBuild(label)};
  if (label == baseline) throw std::invalid_argument("--label and --baseline-label: both are '" + label + "'");
  std::string note;
  std::vector<ProgramSet> sets{dsr::bench::FromDirectory(dir, baseline, note), dsr::bench::ThisBuild(label)};
  if (!note.empty()) notes.push_back(note);
  return sets;
}

// The rows of `scenarios`, their DDS domains from `first_index` on, and whether the baseline's
// programs accept each row's options (this build's are the ones the options are written for):
// a refusal is one line here and in the table, and the row is left to this build alone.
std::vector<Row> MakeRows(Bench& bench, const std::vector<Scenario>& scenarios, size_t first_index,
                          const std::vector<ProgramSet>& sets) {
  std::vector<Row> rows;
  for (size_t i = 0; i < scenarios.size(); ++i) {
    Row row{scenarios[i], std::vector<std::vector<Result>>(sets.size()), std::vector<std::string>(sets.size()), {}, nullptr};
    for (size_t k = 0; k + 1 < sets.size(); ++k) {
      row.refusals[k] = bench.Refusal(scenarios[i], sets[k], static_cast<int>(first_index + i));
      if (!row.refusals[k].empty())
        std::cerr << "dsr-bench: " << sets[k].label << " cannot run \"" << scenarios[i].label
                  << "\": " << row.refusals[k] << std::endl;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

struct Rounds {
  int repeat;
  std::string steps;                     // a real-time run's periods, for its clock floor
  std::vector<std::string> rt_priority;  // the agents' clock priority, if --extra sets it
};

// One round of `row` (DDS domain `index`) by every set that can run it; which set goes first
// alternates from row to row and round to round, so that neither always follows the other.
void RunRow(Bench& bench, Row& row, int index, int round, const std::vector<ProgramSet>& sets, const Rounds& rounds) {
  const size_t n = sets.size();
  for (size_t turn = 0; turn < n; ++turn) {
    const size_t k = (turn + static_cast<size_t>(round + index)) % n;
    if (!row.refusals[k].empty()) continue;
    Result r = bench.RunScenario(row.scenario, sets[k], index, round);
    // Right after the network, on the same machine state: the floor for the same dt and length.
    if (row.scenario.realtime()) r.floor = bench.ClockFloor(row.scenario.dt, rounds.steps, rounds.rt_priority);
    std::cerr << "dsr-bench: round " << round + 1 << " of " << rounds.repeat << ": " << row.scenario.label
              << (n > 1 ? " (" + sets[k].label + ")" : "") << ": "
              << (!r.ok                     ? std::string("failed")
                  : row.scenario.realtime() ? dsr::bench::LatePercent(r) + " late"
                                            : Fixed(r.steps_per_s, 0) + " steps/s")
              << std::endl;
    row.runs[k].push_back(std::move(r));
  }
}

// Every row points to the floor of its graph (the plain row's): its ours / floor column.
void LinkFloors(std::vector<Row>& rows) {
  for (Row& row : rows)
    for (const Row& other : rows)
      if (other.scenario.floor && other.scenario.graph() == row.scenario.graph()) row.floor_row = &other;
}

// dsr-floor beside `row`, once a round; before or after it (alternating) as the caller says.
void RunFloor(Bench& bench, Row& row, int index, int round, const Rounds& rounds) {
  FloorResult r = bench.RunFloor(row.scenario, index, round);
  std::cerr << "dsr-bench: round " << round + 1 << " of " << rounds.repeat << ": " << row.scenario.graph()
            << " floor (dsr-floor): "
            << (!r.ok ? "failed: " + r.failure : Fixed(r.steps_per_s, 0) + " steps/s" + (r.identical ? "" : ", NOT bit-identical"))
            << std::endl;
  row.floor.push_back(std::move(r));
}

void RunPeer(Bench& bench, const std::string& dir, std::vector<dsr::bench::PeerResult>& peer, int round,
             const Rounds& rounds) {
  dsr::bench::PeerResult r = bench.RunPeer(dir, rounds.steps, round);
  std::cerr << "dsr-bench: round " << round + 1 << " of " << rounds.repeat << ": peer " << dir << "/run.sh: "
            << (r.ok ? Fixed(r.steps_per_s, 0) + " steps/s" : "failed: " + r.failure) << std::endl;
  peer.push_back(std::move(r));
}

// The peer of --peer-dir (/work/shared/peers/run.sh) runs on DDS domain 11, which it does not
// lease: unless one of the benchmark's own leases is 11, take that domain's lease too, so no test
// or other benchmark uses it meanwhile. Leases taken on the way to it are given back.
void LeasePeerDomain(std::vector<dsr::support::DomainLease>& leases, const std::vector<int>& domains,
                     std::vector<std::string>& notes) {
  constexpr int kPeerDomain = 11;
  if (std::find(domains.begin(), domains.end(), kPeerDomain) != domains.end()) return;
  std::vector<dsr::support::DomainLease> passing;
  while (true) {
    dsr::support::DomainLease lease;
    if (lease.domain() == kPeerDomain) {
      leases.push_back(std::move(lease));
      return;
    }
    if (lease.domain() > kPeerDomain) break;
    passing.push_back(std::move(lease));
  }
  notes.push_back("the peer's DDS domain 11 was leased by another run: the peer may have shared it");
}

void PrintPreamble(double p50, double p99, double hop_ms, int repeat, const std::vector<ProgramSet>& sets) {
  std::cout << "one DDS hop (2-process ping-pong, same transport and QoS): round trip p50 " << Fixed(p50, 1)
            << " us, p99 " << Fixed(p99, 1) << " us; one hop = " << Fixed(hop_ms * 1000, 1) << " us\n";
  std::cout << "each row: the median of " << repeat << (repeat == 1 ? " run" : " runs, the rows taking turns") << "\n";
  std::cout << "floor: dsr-floor, the same network and law without middleware (a process per agent, POSIX shared "
               "memory, futex wake-ups), run beside each grid's plain row in every round, its CSV checked bit for bit "
               "against dsr-sim; its CPU is the agents' while stepping, ours that of all processes from GO on, both "
               "per agent and step; ours / floor on every row of that grid\n";
  if (sets.size() > 1) {
    const std::string& before = sets.front().label;
    const std::string& now = sets.back().label;
    std::cout << before << " and " << now << ": every row run by both in every round, one right after the other "
              << "(which goes first alternates); steps/s as the ratio " << now << " / " << before << " of the medians"
              << (repeat > 1 ? ", each round's pair in brackets" : "")
              << ", real time as the late updates' difference and the mean input staleness' ratio"
              << "; each lockstep run checked bit for bit against its own build's dsr-sim\n";
  }
  std::cout << "\n";
}

// The DDS domains of the ping-pong and of each of `rows` rows: first..first + rows with
// --first-domain, else leased like every test's (support/domain_lease.hpp, held in `leases` for
// the whole benchmark), so a benchmark never shares a domain with a test or another benchmark.
std::vector<int> BenchDomains(const dsr::cli::BenchOptions& o, size_t rows,
                              std::vector<dsr::support::DomainLease>& leases) {
  std::vector<int> domains;
  if (o.first_domain) {
    const int first_domain = *o.first_domain;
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

int Run(int argc, char** argv) {
  dsr::cli::CommandLine cli("dsr-bench", "benchmark of the distributed DSR network");
  cli.set_version(dsr::dds::VersionWithFastDds());
  const dsr::cli::BenchOptionTable& table = dsr::cli::BenchOptionRows();
  table.Declare(cli);
  if (!cli.Parse(argc, argv)) return 0;
  const dsr::cli::BenchOptions o = table.From(cli);
  const int repeat = o.repeat;
  const std::string steps = std::to_string(o.bench_steps);
  const std::vector<std::string> extra = ExtraOptions(cli.run(), o);
  std::vector<std::string> notes;
  const std::vector<ProgramSet> sets = ProgramSets(o, notes);
  const fs::path work = o.work_dir + "/" + std::to_string(getpid());
  SecureFiles secure;  // removed at the end, also on an error: they hold a CA's private key
  MakeSecureFiles(o, work, notes, secure);
  const std::vector<Scenario> lockstep = LockstepScenarios(o, steps, extra, secure);
  const std::vector<Scenario> realtime = RealtimeScenarios(o.realtime_dts, steps, extra, secure);
  std::vector<dsr::support::DomainLease> leases;  // held until the benchmark ends
  const std::vector<int> domains = BenchDomains(o, lockstep.size() + realtime.size(), leases);
  std::cerr << "dsr-bench: DDS domains";  // for a caller's /dev/shm check (bench_smoke_test.sh)
  for (int d : domains) std::cerr << ' ' << d;
  std::cerr << std::endl;
  Bench bench(work, domains);
  std::vector<Row> lockstep_rows = MakeRows(bench, lockstep, 0, sets);
  std::vector<Row> realtime_rows = MakeRows(bench, realtime, lockstep.size(), sets);
  LinkFloors(lockstep_rows);
  const std::string peer_dir = o.peer_dir;
  if (!peer_dir.empty()) {
    if (access((fs::path(peer_dir) / "run.sh").c_str(), R_OK) != 0)
      throw std::invalid_argument("--peer-dir: no readable run.sh in " + peer_dir);
    LeasePeerDomain(leases, domains, notes);
  }
  const Row* peer_row = nullptr;  // grid:5x5's plain row, which the peer is set against
  for (const Row& row : lockstep_rows)
    if (row.scenario.floor && row.scenario.graph() == "grid:5x5") peer_row = &row;
  if (!peer_dir.empty() && !peer_row) throw std::invalid_argument("--peer-dir: needs grid 5x5 in --grids");
  std::vector<dsr::bench::PeerResult> peer;
  double p50 = 0, p99 = 0;
  const bool have_floor = bench.PingPong(extra, p50, p99);
  const double hop_ms = p50 / 2000.0;
  Rounds rounds{repeat, steps, {}};
  for (size_t i = 0; i + 1 < extra.size(); ++i)
    if (extra[i] == "--rt-priority") rounds.rt_priority = {extra[i], extra[i + 1]};
  // Every row once per round, rounds one after another: a slow phase of the machine then falls
  // on every row alike, and the rows stay comparable side by side.
  for (int round = 0; round < repeat; ++round) {
    for (size_t i = 0; i < lockstep_rows.size(); ++i) {
      Row& row = lockstep_rows[i];
      const int index = static_cast<int>(i);
      // The floor (and the peer) right before or right after the row, alternating.
      const bool beside_first = (round + index) % 2 == 1;
      if (beside_first && row.scenario.floor) RunFloor(bench, row, index, round, rounds);
      if (beside_first && &row == peer_row && !peer_dir.empty()) RunPeer(bench, peer_dir, peer, round, rounds);
      RunRow(bench, row, index, round, sets, rounds);
      if (!beside_first && row.scenario.floor) RunFloor(bench, row, index, round, rounds);
      if (!beside_first && &row == peer_row && !peer_dir.empty()) RunPeer(bench, peer_dir, peer, round, rounds);
    }
    for (size_t i = 0; i < realtime_rows.size(); ++i)
      RunRow(bench, realtime_rows[i], static_cast<int>(lockstep_rows.size() + i), round, sets, rounds);
  }
  PrintPreamble(p50, p99, hop_ms, repeat, sets);
  int failures = dsr::bench::PrintLockstepTable(lockstep_rows, sets, {have_floor, hop_ms});
  failures += dsr::bench::PrintPeerLine(peer, peer_dir + "/run.sh " + steps, peer_row);
  for (const std::string& note : notes) std::cout << "\n" << note << "\n";
  failures += dsr::bench::PrintRealtimeTable(realtime_rows, sets);
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-bench", [&] { return Run(argc, argv); });
}
