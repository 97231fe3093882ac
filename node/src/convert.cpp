#include "dsr/node/convert.hpp"

#include <algorithm>
#include <iostream>
#include <tuple>
#include <type_traits>

namespace dsr::node {

namespace {

// The IDL bounds the sequences by kMaxMoreComponents; a longer one is refused by the reader's
// deserialisation, so the copy never overruns.
protocol::MoreComponents MoreFrom(const std::vector<double>& values) {
  protocol::MoreComponents more;
  more.count = static_cast<std::uint32_t>(std::min(values.size(), protocol::kMaxMoreComponents));
  std::copy_n(values.begin(), more.count, more.values.begin());
  return more;
}

void MoreTo(const protocol::MoreComponents& more, std::vector<double>& out) {
  out.assign(more.values.begin(), more.values.begin() + more.count);
}

}  // namespace

protocol::StateMsg FromDds(const dsr_msgs::AgentState& s) {
  return {s.run_id(),           s.agent(),    s.step(), s.z(), s.z_prev(), s.v_prev(), MoreFrom(s.z_more()),
          MoreFrom(s.z_prev_more()), MoreFrom(s.v_prev_more())};
}

protocol::SourceMsg FromDds(const dsr_msgs::SourceValue& s) {
  return {s.run_id(), s.step(), s.zs(), MoreFrom(s.zs_more())};
}

protocol::RecordMsg FromDds(const dsr_msgs::Record& r) {
  return {r.run_id(), r.agent(), r.first_step(), std::vector<double>(r.values().begin(), r.values().end()),
          r.axis()};
}

protocol::CustodyMsg FromDds(const dsr_msgs::Custody& c) {
  protocol::CustodyMsg m;
  m.run = c.run_id();
  m.pause = c.pause();
  m.agent = c.agent();
  m.held.holder = static_cast<int>(c.holder());
  m.held.any = c.held();
  m.held.state = DsrState{c.step(), c.z(), c.z_prev(), c.v_prev()};
  m.held.first = c.first();
  m.held.values.assign(c.values().begin(), c.values().end());
  return m;
}

static_assert(std::tuple_size_v<std::decay_t<decltype(dsr_msgs::AgentReport().stale_counts())>> ==
                  protocol::StalenessHistogram::kBuckets,
              "AgentReport.stale_counts in idl/dsr_messages.idl: one count per StalenessHistogram bucket");

protocol::ReportMsg FromDds(const dsr_msgs::AgentReport& r) {
  protocol::ReportMsg m;
  m.run = r.run_id();
  m.agent = r.agent();
  m.updates = r.updates();
  m.late = r.late();
  m.stale_sum = r.stale_sum();
  m.stale_max = r.stale_max();
  m.stale_inputs = r.stale_inputs();
  m.fresh_inputs = r.fresh_inputs();
  std::copy(r.stale_counts().begin(), r.stale_counts().end(), m.stale_counts.begin());
  return m;
}

void ToDds(const protocol::StateMsg& s, dsr_msgs::AgentState& out) {
  out.run_id(s.run);
  out.agent(s.agent);
  out.step(s.step);
  out.z(s.z);
  out.z_prev(s.z_prev);
  out.v_prev(s.v_prev);
  MoreTo(s.z_more, out.z_more());
  MoreTo(s.z_prev_more, out.z_prev_more());
  MoreTo(s.v_prev_more, out.v_prev_more());
}

void ToDds(const protocol::SourceMsg& s, dsr_msgs::SourceValue& out) {
  out.run_id(s.run);
  out.step(s.step);
  out.zs(s.zs);
  MoreTo(s.zs_more, out.zs_more());
}

void ToDds(const protocol::RecordMsg& r, dsr_msgs::Record& out) {
  out.run_id(r.run);
  out.agent(r.agent);
  out.first_step(r.first_step);
  out.values().assign(r.values.begin(), r.values.end());
  out.axis(r.component);  // "component" is an IDL keyword
}

void ToDds(const protocol::CustodyMsg& c, dsr_msgs::Custody& out) {
  out.run_id(c.run);
  out.pause(c.pause);
  out.agent(c.agent);
  out.holder(static_cast<std::uint32_t>(c.held.holder));
  out.held(c.held.any);
  out.step(c.held.state.k);
  out.z(c.held.state.z);
  out.z_prev(c.held.state.z_prev);
  out.v_prev(c.held.state.v_prev);
  out.first(c.held.first);
  out.values().assign(c.held.values.begin(), c.held.values.end());
}

void ToDds(const protocol::ReportMsg& r, dsr_msgs::AgentReport& out) {
  out.run_id(r.run);
  out.agent(r.agent);
  out.updates(r.updates);
  out.late(r.late);
  out.stale_sum(r.stale_sum);
  out.stale_max(r.stale_max);
  out.stale_inputs(r.stale_inputs);
  out.fresh_inputs(r.fresh_inputs);
  std::copy(r.stale_counts.begin(), r.stale_counts.end(), out.stale_counts().begin());
}

protocol::Timing TimingOf(const NodeOptions& options) {
  protocol::Timing t;
  t.timeout = options.timeout;
  t.ready_timeout = options.ready_timeout;
  t.liveliness = std::chrono::round<protocol::Duration>(std::chrono::duration<double>(options.stream.liveliness_s));
  t.wait_timeout = options.wait_timeout;
  // A start stands still for longer the more processes share the machine (the hubs discover the
  // agents in turn): ten livelinesses, which grow with the participants, and at least 30 s.
  t.start_stall = std::max(t.start_stall, 10 * t.liveliness);
  if (options.ready_timeout_given) t.start_stall = protocol::Duration::zero();
  // Between the processes of one host nothing is lost: data sharing, and UDP on loopback, whose
  // receive buffers (4 MiB) hold far more than the few samples a step brings. --impair and a
  // profile's other hosts may lose samples.
  const bool lossless = !options.dds.impairment && options.dds.profile_file.empty();
  if (lossless) t.republish_after = t.liveliness / 4;
  return t;
}

protocol::RunMode RunModeOf(const NodeOptions& options, std::uint64_t run) {
  protocol::RunMode m;
  m.run = run;
  m.timing = TimingOf(options);
  m.realtime = options.realtime;
  m.wait_on_fault = options.wait_on_fault;
  m.expect_monitor = options.expect_monitor;
  m.require_monitor = options.require_monitor;
  m.per_receiver = options.per_receiver;
  return m;
}

protocol::ControlView ViewOf(const dds::RunControl& control, bool with_pauses) {
  protocol::ControlView v;
  v.matched = control.Matched();
  v.go = control.go();
  v.start_ns = control.start_ns();
  v.shutdown = control.shutdown();
  v.abort = control.abort_reason();
  v.refused = control.refused();
  if (with_pauses)
    v.pauses = control.pauses();
  v.resumed = control.resumed();
  v.beta_decided_through = control.beta_decided_through();
  if (v.beta_decided_through >= 0) v.beta_schedule_words = control.beta_schedule_words();
  return v;
}

void Print(const protocol::LogLine& line) {
  (line.stream == protocol::LogLine::Stream::kOut ? std::cout : std::cerr) << line.text << std::endl;
}

}  // namespace dsr::node
