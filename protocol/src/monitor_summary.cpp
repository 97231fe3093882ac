// The monitor's readout line and its files' account: metrics JSON and summary lines.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "dsr/core/metrics.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/protocol/monitor_machine.hpp"
#include "dsr/protocol/staleness.hpp"

namespace dsr::protocol {

void MonitorMachine::Readout(Time now, bool final_line) {
  if (config_.quiet || config_.json) return;
  const std::int64_t k = std::max<std::int64_t>(book_.CompleteThrough(), 0);
  const std::vector<double>& z = book_.Latest();  // drained through CompleteThrough() already
  const double window = SecondsOf(now - last_readout_time_);
  if (now - last_readout_time_ >= kReadoutRateWindow || final_line) {
    readout_rate_ = window > 0 ? static_cast<double>(k - last_readout_step_) / window : 0.0;
    last_readout_step_ = k;
    last_readout_time_ = now;
  }
  // A vector run's readout is of component x (its values every dim()-th, agent-major).
  const auto dim = static_cast<size_t>(config_.dim());
  double mean = 0.0, lo = z.front(), hi = z.front();
  for (size_t i = 0; i < z.size(); i += dim) {
    mean += z[i];
    lo = std::min(lo, z[i]);
    hi = std::max(hi, z[i]);
  }
  mean /= static_cast<double>(z.size() / dim);
  const double zd = config_.scenario.zd();
  const std::int64_t steps = book_.steps();
  const bool inside = std::abs(lo - zd) <= 0.02 * std::abs(zd) && std::abs(hi - zd) <= 0.02 * std::abs(zd);
  const int width = 30;
  const int filled = static_cast<int>(width * static_cast<double>(k) / static_cast<double>(steps));
  char line[256];
  std::snprintf(line, sizeof line,
                "\r[%-*s] step %lld of %lld  %7.0f steps/s  mean Z %.5g  spread %.3g  |mean-Zd| %.3g  %s", width,
                std::string(static_cast<size_t>(filled), '#').c_str(), static_cast<long long>(k),
                static_cast<long long>(steps), readout_rate_, mean, hi - lo, std::abs(mean - zd),
                inside ? "within 2%   " : "outside 2%  ");
  out_.readout = ReadoutOut{std::string(line) + (final_line ? "\n" : ""), final_line};
}

namespace {

std::string Metrics(const MonitorConfig& c, const TransitionMetrics& m, const std::vector<JsonExtra>& extra) {
  const Scenario& s = c.scenario;
  return MetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, m, extra);
}

/// A vector run's JSON: dsr-sim's swarm metrics of the rows (none recorded from step 0: the
/// scalar object of no metrics, with `dim`), then `extra`.
std::string Metrics(const MonitorConfig& c, const TransitionMetrics& m, const std::optional<SwarmMetrics>& swarm,
                    std::vector<JsonExtra> extra) {
  if (!c.vector) return Metrics(c, m, extra);
  const Scenario& s = c.scenario;
  if (swarm) return SwarmMetricsJson(s.graph.size(), s.gamma_bar, s.gains.gamma, s.gains.beta, *swarm, extra);
  extra.insert(extra.begin(), {"dim", std::to_string(c.dim())});
  return Metrics(c, TransitionMetrics{}, extra);
}

/// A human line (stdout, or stderr under --json).
LogLine Said(const MonitorConfig& c, std::string text) {
  return {c.json ? LogLine::Stream::kErr : LogLine::Stream::kOut, std::move(text)};
}

std::string SettlingTime(const TransitionMetrics& m) {
  return m.settled ? FormatShort(m.settling_time) + " s" : "not settled";
}

/// The inputs per staleness, as a JSON object of the histogram's labels: {"<=-1": 3, "0": 450, ...}.
std::string HistogramJson(const StalenessHistogram& h) {
  std::string json = "{";
  for (size_t b = 0; b < StalenessHistogram::kBuckets; ++b)
    json += (b ? ", \"" : "\"") + StalenessHistogram::Label(b) + "\": " + std::to_string(h.counts()[b]);
  return json + "}";
}

/// The buckets that hold inputs, as "0: 450, 1: 100, >=32: 2".
std::string HistogramLine(const StalenessHistogram& h) {
  std::string line;
  for (size_t b = 0; b < StalenessHistogram::kBuckets; ++b)
    if (h.counts()[b] > 0)
      line += (line.empty() ? "" : ", ") + StalenessHistogram::Label(b) + ": " + std::to_string(h.counts()[b]);
  return line.empty() ? "none" : line;
}

std::string SettlingTime(const SwarmMetrics& m) {
  return m.vector.settled ? FormatShort(m.settling_time) + " s" : "not settled";
}

std::string HeadingLag(const SwarmMetrics& m) {
  return m.aligned ? std::to_string(m.heading_lag_steps) + " steps" : "not aligned";
}

/// A vector run's real time against its lockstep run: settling of the vector, heading lag and
/// formation distortion, as lines and as the lockstep_* keys beside the swarm metrics.
std::vector<JsonExtra> SwarmAgainstLockstep(const MonitorConfig& c, const std::optional<SwarmMetrics>& realtime,
                                            std::vector<LogLine>& lines) {
  const SwarmMetrics lockstep = SimulateSwarmMetrics(*c.vector);
  lines.push_back(Said(c, "monitor:            settling time   heading lag   formation distortion max"));
  if (realtime)
    lines.push_back(Said(c, "monitor: real time  " + SettlingTime(*realtime) + "      " + HeadingLag(*realtime) +
                                "      " + FormatShort(realtime->formation_distortion_max)));
  lines.push_back(Said(c, "monitor: lockstep   " + SettlingTime(lockstep) + "      " + HeadingLag(lockstep) +
                              "      " + FormatShort(lockstep.formation_distortion_max)));
  return {{"lockstep_settling_time", lockstep.vector.settled ? JsonNumber(lockstep.settling_time) : "null"},
          {"lockstep_heading_lag_steps", lockstep.aligned ? std::to_string(lockstep.heading_lag_steps) : "null"},
          {"lockstep_formation_distortion_max", JsonNumber(lockstep.formation_distortion_max)}};
}

/// The real-time clocks' account against what the same scenario reaches in lockstep (a vector
/// run: its swarm metrics against the lockstep run's).
std::vector<JsonExtra> RealtimeSummary(const MonitorConfig& c, const std::vector<ReportMsg>& reports,
                                       const TransitionMetrics& realtime, const std::optional<SwarmMetrics>& swarm,
                                       std::vector<LogLine>& lines) {
  long long updates = 0, late = 0, stale_sum = 0, stale_max = 0, inputs = 0, fresh = 0;
  StalenessHistogram histogram;
  for (const auto& r : reports) {
    updates += r.updates;
    late += r.late;
    stale_sum += r.stale_sum;
    stale_max = std::max<long long>(stale_max, r.stale_max);
    inputs += r.stale_inputs;
    fresh += r.fresh_inputs;
    histogram.Merge(r.stale_counts);
  }
  const double late_fraction = updates ? static_cast<double>(late) / static_cast<double>(updates) : 0.0;
  const double mean_stale = inputs ? static_cast<double>(stale_sum) / static_cast<double>(inputs) : 0.0;
  const double fresh_fraction = inputs ? static_cast<double>(fresh) / static_cast<double>(inputs) : 0.0;
  // Percentiles of the merged histogram: -1 stands for newer than k, kCap for kCap or older.
  const bool counted = histogram.Total() > 0;
  auto percentile = [&](int p) { return counted ? std::to_string(histogram.Percentile(p)) : std::string("null"); };
  auto said_percentile = [&](int p) {  // as the histogram's labels: "<=-1", "3", ">=32"
    return counted ? StalenessHistogram::Label(StalenessHistogram::BucketOf(histogram.Percentile(p))) : "-";
  };
  lines.push_back(Said(c, "monitor: real time: " + std::to_string(late) + " of " + std::to_string(updates) +
                              " updates late (" + FormatShort(100.0 * late_fraction) + "%), input staleness mean " +
                              FormatShort(mean_stale) + " p50 " + said_percentile(50) + " p90 " +
                              said_percentile(90) + " p99 " + said_percentile(99) + " max " +
                              std::to_string(stale_max) + " steps (" + FormatShort(100.0 * fresh_fraction) +
                              "% as fresh as lockstep)"));
  lines.push_back(Said(c, "monitor: inputs per staleness [steps]: " + HistogramLine(histogram)));
  std::vector<JsonExtra> extra{{"mode", "\"realtime\""},
          {"updates", std::to_string(updates)},
          {"late_updates", std::to_string(late)},
          {"late_fraction", JsonNumber(late_fraction)},
          {"staleness_mean_steps", JsonNumber(mean_stale)},
          {"staleness_max_steps", std::to_string(stale_max)},
          {"staleness_p50_steps", percentile(50)},
          {"staleness_p90_steps", percentile(90)},
          {"staleness_p99_steps", percentile(99)},
          {"staleness_histogram_steps", HistogramJson(histogram)},
          {"fresh_input_fraction", JsonNumber(fresh_fraction)}};
  if (c.vector) {
    const std::vector<JsonExtra> against = SwarmAgainstLockstep(c, swarm, lines);
    extra.insert(extra.end(), against.begin(), against.end());
    return extra;
  }
  const TransitionMetrics lockstep = SimulateMetrics(c.scenario);
  auto settled = [](const TransitionMetrics& m, double v) { return m.settled ? JsonNumber(v) : "null"; };
  lines.push_back(Said(c, "monitor:            settling time   Delta*"));
  lines.push_back(Said(c, "monitor: real time  " + SettlingTime(realtime) + "      " + FormatShort(realtime.delta_star)));
  lines.push_back(Said(c, "monitor: lockstep   " + SettlingTime(lockstep) + "      " + FormatShort(lockstep.delta_star)));
  extra.push_back({"lockstep_settling_time", settled(lockstep, lockstep.settling_time)});
  extra.push_back({"lockstep_delta_star", settled(lockstep, lockstep.delta_star)});
  extra.push_back({"lockstep_delta", JsonNumber(lockstep.delta)});
  return extra;
}

// --beta adaptive: the schedule, as dsr-sim's JSON has it; nothing for a fixed beta.
void AddBetaSchedule(const MonitorFiles& f, std::vector<JsonExtra>& extra) {
  if (f.beta_schedule.empty()) return;
  extra.push_back({"beta_mode", "\"adaptive\""});
  extra.push_back({"beta_schedule", BetaScheduleJson(f.beta_schedule)});
}

MonitorSummary Complete(const MonitorConfig& c, const MonitorFiles& f) {
  MonitorSummary s;
  const auto steps = static_cast<long long>(c.scenario.steps);
  const TransitionMetrics& m = f.metrics;
  const double steps_per_s = f.run_s > 0 ? static_cast<double>(steps) / f.run_s : 0.0;
  std::vector<JsonExtra> extra{{"steps", std::to_string(steps)},
                               {"steps_per_s", FormatExact(steps_per_s)},
                               {"ready_s", FormatExact(f.ready_s)},
                               {"run_s", FormatExact(f.run_s)},
                               {"complete", "true"},
                               {"duplicate_records", std::to_string(f.duplicates)}};
  if (c.realtime) {
    const auto summary = RealtimeSummary(c, f.reports, m, f.swarm, s.before);
    extra.insert(extra.end(), summary.begin(), summary.end());
  } else {
    extra.push_back({"mode", "\"lockstep\""});
  }
  AddBetaSchedule(f, extra);
  s.json = Metrics(c, m, f.swarm, extra);
  s.after.push_back(Said(c, "monitor: " + std::to_string(c.agents()) + " agents, " + std::to_string(steps) +
                                " steps recorded in full; ready " + FormatShort(f.ready_s) + " s after launch, " +
                                FormatShort(steps_per_s) + " steps/s"));
  if (f.swarm) {
    const SwarmMetrics& w = *f.swarm;
    s.after.push_back(Said(c, w.vector.settled ? "monitor: the velocities settled at k = " +
                                                     std::to_string(w.vector.settling_steps) + " (T_s = " +
                                                     FormatShort(w.settling_time) + " s), heading lag " +
                                                     (w.aligned ? std::to_string(w.heading_lag_steps) + " steps"
                                                                : std::string("not aligned")) +
                                                     ", formation distortion max " + FormatShort(w.formation_distortion_max)
                                               : "monitor: the velocities did not settle within " +
                                                     std::to_string(steps) + " steps"));
  } else if (m.settled)
    s.after.push_back(Said(c, "monitor: settled at k = " + std::to_string(m.settling_steps) +
                                  " (T_s = " + FormatShort(m.settling_time) + " s), Delta = " + FormatShort(m.delta) +
                                  " (Zd Delta = " + FormatShort(m.delta_zd) + "), Delta* = " +
                                  FormatShort(m.delta_star)));
  else
    s.after.push_back(Said(c, "monitor: not settled within " + std::to_string(steps) + " steps"));
  return s;
}

MonitorSummary Joined(const MonitorConfig& c, const MonitorFiles& f) {
  MonitorSummary s;
  const std::string steps = std::to_string(c.scenario.steps);
  const std::vector<JsonExtra> extra{{"steps", steps},
                                     {"complete", "false"},
                                     {"complete_from", std::to_string(f.from)},
                                     {"complete_through", std::to_string(f.through)},
                                     {"duplicate_records", std::to_string(f.duplicates)}};
  s.json = Metrics(c, TransitionMetrics{}, std::nullopt, extra);
  s.after.push_back(Said(c, "monitor: " + std::to_string(c.agents()) + " agents, steps " + std::to_string(f.from) +
                                ".." + steps + " recorded (joined mid-run: steps 0.." + std::to_string(f.from - 1) +
                                " missing, marked incomplete; no metrics)"));
  return s;
}

std::string Quoted(const std::string& text) {
  std::string quoted = "\"";
  for (char ch : text) quoted += (ch == '"' || ch == '\\') ? std::string("\\") + ch : std::string(1, ch);
  return quoted + "\"";
}

MonitorSummary Incomplete(const MonitorConfig& c, const MonitorFiles& f) {
  MonitorSummary s;
  const TransitionMetrics m = f.through >= 1 && f.from == 0 ? f.metrics : TransitionMetrics{};
  std::vector<JsonExtra> extra{{"steps", std::to_string(c.scenario.steps)}, {"complete", "false"}};
  if (f.from > 0) extra.push_back({"complete_from", std::to_string(f.from)});
  extra.push_back({"complete_through", std::to_string(f.through)});
  extra.push_back({"fault", Quoted(f.fault)});
  AddBetaSchedule(f, extra);
  s.json = Metrics(c, m, f.through >= 1 && f.from == 0 ? f.swarm : std::nullopt, extra);
  if (f.through < f.from)
    s.after.push_back({LogLine::Stream::kErr,
                       "monitor: run incomplete before any complete step; only the CSV header written, marked "
                       "incomplete"});
  else
    s.after.push_back({LogLine::Stream::kErr, "monitor: run incomplete; steps " + std::to_string(f.from) + ".." +
                                                  std::to_string(f.through) +
                                                  " of every agent written, marked incomplete"});
  return s;
}

}  // namespace

MonitorSummary Summarize(const MonitorConfig& config, const MonitorFiles& files) {
  switch (files.kind) {
    case MonitorFiles::Kind::kComplete:
      return Complete(config, files);
    case MonitorFiles::Kind::kJoined:
      return Joined(config, files);
    case MonitorFiles::Kind::kIncomplete:
      break;
  }
  return Incomplete(config, files);
}

}  // namespace dsr::protocol
