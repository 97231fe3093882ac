#pragma once
// The edge between the DDS programs and the protocol machines: the machines' plain messages to
// and from the IDL types, field by field; their timing from the options; their view of the
// run-control topics.
#include <chrono>

#include "dsr/dds/run_control.hpp"
#include "dsr/node/node_options.hpp"
#include "dsr/protocol/control.hpp"
#include "dsr/protocol/effects.hpp"
#include "dsr/protocol/messages.hpp"
#include "dsr/protocol/timing.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::node {

protocol::StateMsg FromDds(const dsr_msgs::AgentState& s);
protocol::SourceMsg FromDds(const dsr_msgs::SourceValue& s);
protocol::RecordMsg FromDds(const dsr_msgs::Record& r);
protocol::CustodyMsg FromDds(const dsr_msgs::Custody& c);
protocol::ReportMsg FromDds(const dsr_msgs::AgentReport& r);

/// Into `out`, a sample kept by the caller so that the hot path allocates nothing.
void ToDds(const protocol::StateMsg& s, dsr_msgs::AgentState& out);
void ToDds(const protocol::SourceMsg& s, dsr_msgs::SourceValue& out);
void ToDds(const protocol::RecordMsg& r, dsr_msgs::Record& out);
void ToDds(const protocol::CustodyMsg& c, dsr_msgs::Custody& out);
void ToDds(const protocol::ReportMsg& r, dsr_msgs::AgentReport& out);

/// --timeout, --ready-timeout, --liveliness and --wait-timeout as the machines take them.
protocol::Timing TimingOf(const NodeOptions& options);
/// What every role's machine takes from the options, for the run of hash `run`.
protocol::RunMode RunModeOf(const NodeOptions& options, std::uint64_t run);
/// For node::KeepAlive and the DDS waits, which take milliseconds.
inline std::chrono::milliseconds Millis(protocol::Duration d) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(d);
}

/// What came down the control topics, as of now; the pauses only `with_pauses` (--on-fault wait).
protocol::ControlView ViewOf(const dds::RunControl& control, bool with_pauses);
/// A machine's log line, on stdout or stderr.
void Print(const protocol::LogLine& line);

}  // namespace dsr::node
