#include "table.hpp"

#include <algorithm>
#include <iostream>

namespace dsr::bench {

namespace {

// The cells of one row after its label (and build), the text after its last column, and how many
// of its runs count as failures.
struct Cells {
  std::vector<std::string> cells;
  std::string failure;
  int failures = 0;
};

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

// The run whose late fraction is the median (the lower middle one of an even count).
const Result& MedianLateRun(const std::vector<Result>& runs) {
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto late = [&](size_t i) { return JsonNumber(runs[i].json, "late_fraction"); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return late(a) < late(b); });
  return runs[order[(order.size() - 1) / 2]];
}

std::string FloorText(const ClockFloorResult& f, bool with_worst) {
  if (!f.ok) return "-";
  return Fixed(f.late_percent, 2) + "%" + (with_worst ? " (worst " + Fixed(f.worst_us, 0) + " us)" : "");
}

// A fraction as "12.3%", "-" where unknown (negative).
std::string Percent(double fraction) { return fraction < 0 ? "-" : Fixed(100.0 * fraction, 1) + "%"; }

// now / before, "-" where either is unknown (negative) or `before` is 0.
std::string Ratio(double now, double before) {
  return now >= 0 && before > 0 ? Fixed(now / before, 2) : std::string("-");
}

// steps/s this / baseline: the ratio of the medians, then each round's own pair.
std::string StepsRatio(const std::vector<Result>& now, const std::vector<Result>& before) {
  auto steps = [](const Result& r) { return r.ok && r.steps_per_s > 0 ? r.steps_per_s : -1.0; };
  std::string each;
  for (size_t k = 0; k < now.size() && k < before.size(); ++k)
    each += (each.empty() ? "" : " / ") + Ratio(steps(now[k]), steps(before[k]));
  const double median_now = MedianOfGood(now, &Result::steps_per_s);
  const std::string median = Ratio(median_now > 0 ? median_now : -1.0, MedianOfGood(before, &Result::steps_per_s));
  return now.size() > 1 && before.size() > 1 ? median + " (" + each + ")" : median;
}

// Real time, this build against the baseline, of the runs each row shows: late updates as a
// difference in percentage points (a ratio of two fractions near 0 says little) and the mean input
// staleness as a ratio.
std::string RealtimeComparison(const std::vector<Result>& now, const std::vector<Result>& before) {
  if (now.empty() || before.empty()) return "-";
  const Result& a = MedianLateRun(now);
  const Result& b = MedianLateRun(before);
  const double late_now = JsonNumber(a.json, "late_fraction"), late_before = JsonNumber(b.json, "late_fraction");
  if (!a.ok || !b.ok || late_now < 0 || late_before < 0) return "-";
  const double points = 100.0 * (late_now - late_before);
  return "late " + std::string(points < 0 ? "" : "+") + Fixed(points, 2) + " points, staleness " +
         Ratio(JsonNumber(a.json, "staleness_mean_steps"), JsonNumber(b.json, "staleness_mean_steps"));
}

// The median of `field` over the floor runs that succeeded, 0 if none did.
double MedianFloor(const std::vector<FloorResult>& runs, double FloorResult::*field) {
  std::vector<double> values;
  for (const FloorResult& r : runs)
    if (r.ok) values.push_back(r.*field);
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[(values.size() - 1) / 2];
}

// The most threads seen of agent / source / monitor over the runs, "-" where never seen.
std::string ThreadsText(const std::vector<Result>& runs) {
  ThreadCounts most;
  for (const Result& r : runs) {
    most.agent = std::max(most.agent, r.threads.agent);
    most.source = std::max(most.source, r.threads.source);
    most.monitor = std::max(most.monitor, r.threads.monitor);
  }
  auto text = [](int n) { return n < 0 ? std::string("-") : std::to_string(n); };
  return text(most.agent) + " / " + text(most.source) + " / " + text(most.monitor);
}

// "yes", or "NO (k of m)" of the runs that are, with the floor's own count when it differs.
std::string IdenticalText(int identical, size_t runs, int floor_identical, size_t floor_runs) {
  const bool ours = identical == static_cast<int>(runs);
  const bool floor = floor_identical == static_cast<int>(floor_runs);
  if (ours && floor) return "yes";
  std::string text = "NO (";
  if (!ours) text += std::to_string(identical) + " of " + std::to_string(runs);
  if (!floor) text += std::string(ours ? "" : ", ") + "floor " + std::to_string(floor_identical) + " of " + std::to_string(floor_runs);
  return text + ")";
}

Cells LockstepCells(const std::vector<Result>& runs, const HopFloor& hop, const Row& row) {
  auto median = [&](double Result::*field) { return MedianOfGood(runs, field); };
  const double steps_per_s = median(&Result::steps_per_s);
  const double ms_per_step = steps_per_s > 0 ? 1000.0 / steps_per_s : 0.0;
  Cells c;
  std::string each;
  int identical = 0;
  for (const Result& r : runs) {
    each += (each.empty() ? "" : " / ") + (r.ok ? Fixed(r.steps_per_s, 0) : std::string("failed"));
    identical += r.ok && r.identical;
    if (!r.ok && c.failure.empty()) c.failure = " " + r.failure;
  }
  c.failures = static_cast<int>(runs.size()) - identical;
  // The floor's figures on its own row; ours / floor on every row of its graph.
  std::string floor_steps = "-", floor_cpu = "-", ours_over_floor = "-";
  int floor_identical = 0;
  for (const FloorResult& f : row.floor) {
    floor_identical += f.ok && f.identical;
    if (!f.ok && c.failure.empty()) c.failure = " floor: " + f.failure;
  }
  c.failures += static_cast<int>(row.floor.size()) - floor_identical;
  if (!row.floor.empty()) {
    std::string floor_each;
    for (const FloorResult& f : row.floor)
      floor_each += (floor_each.empty() ? "" : " / ") + (f.ok ? Fixed(f.steps_per_s, 0) : std::string("failed"));
    floor_steps = Fixed(MedianFloor(row.floor, &FloorResult::steps_per_s), 0) + " (" + floor_each + ")";
    floor_cpu = Fixed(MedianFloor(row.floor, &FloorResult::cpu_us_per_agent_step), 2);
  }
  if (row.floor_row) {
    const double floor_median = MedianFloor(row.floor_row->floor, &FloorResult::steps_per_s);
    ours_over_floor = steps_per_s > 0 && floor_median > 0 ? Fixed(steps_per_s / floor_median, 3) : "-";
  }
  const double cpu_us_per_agent_step = 1000.0 * median(&Result::cpu_ms_per_step) / row.scenario.agents;
  c.cells = {Fixed(steps_per_s, 0), each, Fixed(ms_per_step, 3),
             hop.ok ? Fixed(ms_per_step / hop.hop_ms, 1) : "-", Fixed(median(&Result::ready_s), 2),
             Fixed(median(&Result::pss_mb), 2), Fixed(median(&Result::rss_mb), 1),
             Fixed(median(&Result::cpu_ms_per_step), 3), Fixed(cpu_us_per_agent_step, 1), floor_steps, floor_cpu,
             ours_over_floor, ThreadsText(runs),
             IdenticalText(identical, runs.size(), floor_identical, row.floor.size())};
  return c;
}

Cells RealtimeCells(const std::vector<Result>& runs) {
  Cells c;
  std::string each;
  for (const Result& r : runs) {
    c.failures += !r.ok;
    if (!r.ok && c.failure.empty()) c.failure = " " + r.failure;
    each += (each.empty() ? "" : " / ") + LatePercent(r) + " (" + FloorText(r.floor, false) + ")";
  }
  const Result& r = MedianLateRun(runs);
  auto num = [&](const std::string& key, int digits) {
    const double v = JsonNumber(r.json, key);
    return v < 0 ? std::string("-") : Fixed(v, digits);
  };
  c.cells = {LatePercent(r),
             each,
             FloorText(r.floor, true),
             num("staleness_mean_steps", 2) + " / " + num("staleness_max_steps", 0),
             Percent(JsonNumber(r.json, "fresh_input_fraction")),
             num("settling_time", 4) + " / " + num("lockstep_settling_time", 4),
             num("delta_star", 3) + " / " + num("lockstep_delta_star", 3)};
  return c;
}

// A row a set could not run: every figure "-", the reason after it.
Cells RefusedCells(size_t columns, const std::string& refusal) {
  return {std::vector<std::string>(columns, "-"), " not run: " + refusal, 1};
}

void PrintRow(const std::vector<std::string>& cells, const std::string& failure) {
  std::string line = "|";
  for (const std::string& cell : cells) line += " " + cell + " |";
  std::cout << line << failure << "\n";
}

// Every row of `rows` by every set; with two sets, the build's label after the scenario's and
// the ratio this / baseline after the first figure (`ratio`), "-" in the baseline's row.
template <typename CellsOf, typename RatioOf>
int PrintRows(const std::vector<Row>& rows, const std::vector<ProgramSet>& sets, size_t columns,
              const std::vector<std::string>& first_cells_of_row, CellsOf cells_of, RatioOf ratio) {
  int failures = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    for (size_t k = 0; k < sets.size(); ++k) {
      const Cells c = row.refusals[k].empty() ? cells_of(row.runs[k], row) : RefusedCells(columns, row.refusals[k]);
      failures += c.failures;
      std::vector<std::string> cells{row.scenario.label};
      if (sets.size() > 1) cells.push_back(sets[k].label);
      if (!first_cells_of_row.empty()) cells.push_back(first_cells_of_row[i]);
      cells.push_back(c.cells.front());
      if (sets.size() > 1) cells.push_back(k + 1 < sets.size() ? "-" : ratio(row.runs[k], row.runs.front()));
      cells.insert(cells.end(), c.cells.begin() + 1, c.cells.end());
      PrintRow(cells, c.failure);
    }
  }
  return failures;
}

// A table's header line and its separator; with two sets, "build" after the first column and
// `ratio` after the first figure (`figure_column`).
void PrintHeader(std::vector<std::string> columns, size_t figure_column, const std::string& ratio, bool compare) {
  if (compare) {
    columns.insert(columns.begin() + static_cast<long>(figure_column) + 1, ratio);
    columns.insert(columns.begin() + 1, "build");
  }
  PrintRow(columns, "");
  std::string separator = "|";
  for (size_t i = 0; i < columns.size(); ++i) separator += "---|";
  std::cout << separator << "\n";
}

}  // namespace

int PrintLockstepTable(const std::vector<Row>& rows, const std::vector<ProgramSet>& sets, const HopFloor& hop) {
  PrintHeader({"scenario", "processes", "steps/s", "each run's steps/s", "ms/step", "steps per hop-time (ms/step / hop)",
               "ready s", "PSS/agent MB", "RSS/agent MB", "CPU ms/step (all processes)",
               "CPU us/agent-step (all processes / agents)", "floor steps/s (each run)", "floor CPU us/agent-step",
               "ours / floor steps/s", "threads agent / source / monitor", "bit-identical to dsr-sim"},
              2, "steps/s " + sets.back().label + " / " + sets.front().label + " (each round)", sets.size() > 1);
  std::vector<std::string> processes;
  for (const Row& row : rows) processes.push_back(std::to_string(row.scenario.agents + 2));
  return PrintRows(rows, sets, 14, processes,
                   [&](const std::vector<Result>& runs, const Row& row) { return LockstepCells(runs, hop, row); },
                   StepsRatio);
}

int PrintPeerLine(const std::vector<PeerResult>& peer, const std::string& command, const Row* row) {
  if (peer.empty()) return 0;
  std::vector<double> good;
  std::string each;
  int failures = 0;
  std::string failure;
  for (const PeerResult& p : peer) {
    each += (each.empty() ? "" : " / ") + (p.ok ? Fixed(p.steps_per_s, 0) : std::string("failed"));
    if (p.ok) good.push_back(p.steps_per_s);
    else if (failure.empty()) failure = "; " + p.failure;
    failures += !p.ok;
  }
  std::sort(good.begin(), good.end());
  const double median = good.empty() ? 0.0 : good[(good.size() - 1) / 2];
  std::cout << "\npeer (" << command << ": grid:5x5, 25 processes of plain Fast DDS, no source, no monitor), run in the same "
            << "rounds right before or after grid:5x5 lockstep (alternating): " << Fixed(median, 0) << " steps/s (each run: " << each << ")";
  if (row && !row->runs.empty() && median > 0) {
    const std::vector<Result>& ours = row->runs.back();
    std::string rounds;
    for (size_t k = 0; k < ours.size() && k < peer.size(); ++k)
      rounds += (rounds.empty() ? "" : " / ") +
                (ours[k].ok && peer[k].ok ? Fixed(ours[k].steps_per_s / peer[k].steps_per_s, 2) : std::string("-"));
    std::cout << "; ours / peer " << Fixed(MedianOfGood(ours, &Result::steps_per_s) / median, 2) << " (each round: " << rounds
              << ")";
    const double floor_median = row->floor.empty() ? 0.0 : MedianFloor(row->floor, &FloorResult::steps_per_s);
    if (floor_median > 0) std::cout << "; floor / peer " << Fixed(floor_median / median, 1);
  }
  std::cout << failure << "\n";
  return failures;
}

int PrintRealtimeTable(const std::vector<Row>& rows, const std::vector<ProgramSet>& sets) {
  if (rows.empty()) return 0;
  std::cout << "\n";
  PrintHeader({"real-time run", "late updates",
               "each run's late updates (late wake-ups of one clock thread alone right after it: the machine's floor)",
               "floor beside the median run", "input staleness mean / max [steps]", "inputs as fresh as lockstep",
               "T_s real time / lockstep [s]", "Delta* real time / lockstep"},
              1, sets.back().label + " against " + sets.front().label + ": late updates (difference), mean input staleness (ratio)",
              sets.size() > 1);
  return PrintRows(rows, sets, 7, {}, [](const std::vector<Result>& runs, const Row&) { return RealtimeCells(runs); },
                   RealtimeComparison);
}

}  // namespace dsr::bench
