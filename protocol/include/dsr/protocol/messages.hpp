#pragma once
// The samples of a distributed run as plain values: what the protocol machines take in and put
// out. The DDS adapters (node/) convert them to and from the IDL types (idl/dsr_messages.idl)
// field by field, so the machines need no middleware to be built or tested.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dsr/core/custody.hpp"
#include "dsr/protocol/staleness.hpp"

namespace dsr::protocol {

/// The step of a "leaving" sample: a process stopping after a fault sends one on each of its
/// streams (state, source value, record) before it goes, because the discovery server that
/// would announce its deleted writers may be the process that died.
constexpr std::int64_t kLeavingStep = -1;

/// Values per record sample: the IDL bound of Record.values.
constexpr size_t kRecordBatch = 64;

/// Components y[, z] of a vector run (--dim 2|3) beside the scalar fields, which carry x: fixed
/// storage, so the hot path allocates nothing; `count` = D - 1 (0 in a scalar run).
constexpr size_t kMaxMoreComponents = 2;
struct MoreComponents {
  std::uint32_t count = 0;
  std::array<double, kMaxMoreComponents> values{};
};

/// Z_agent[step], with Z[step-1] and v[step-1] (a listener recovers a lost sample from them).
/// A vector run: z, z_prev, v_prev are component x, the `*_more` components y[, z].
struct StateMsg {
  std::uint64_t run = 0;
  std::uint32_t agent = 0;
  std::int64_t step = 0;
  double z = 0.0;
  double z_prev = 0.0;
  double v_prev = 0.0;
  MoreComponents z_more, z_prev_more, v_prev_more;
};

/// Zs[step] (a vector run: zs is x, zs_more y[, z]).
struct SourceMsg {
  std::uint64_t run = 0;
  std::int64_t step = 0;
  double zs = 0.0;
  MoreComponents zs_more;
};

/// values[m] is column `agent`'s value at first_step + m (column 0: the source's Zs).
struct RecordMsg {
  std::uint64_t run = 0;
  std::uint32_t agent = 0;
  std::int64_t first_step = 0;
  std::vector<double> values;
  std::uint32_t component = 0;  ///< a vector run: 0 x, 1 y, 2 z
};

/// What a listener holds of a lost agent, answering pause number `pause` (--on-fault wait).
struct CustodyMsg {
  std::uint64_t run = 0;
  std::uint32_t pause = 0;
  std::uint32_t agent = 0;
  HeldState held;  ///< held.holder: an agent id, 0 the source
};

/// A real-time agent's account of its clock, sent to the monitor at the end.
struct ReportMsg {
  std::uint64_t run = 0;
  std::uint32_t agent = 0;
  std::int64_t updates = 0;
  std::int64_t late = 0;          ///< updates that ran more than one period after their time
  std::int64_t stale_sum = 0;     ///< sum over updates and inputs of (k - step of the input used)
  std::int64_t stale_max = 0;
  std::int64_t stale_inputs = 0;  ///< inputs counted in stale_sum
  std::int64_t fresh_inputs = 0;  ///< inputs whose step was k (what lockstep would use)
  /// The inputs of stale_inputs per staleness (StalenessHistogram's buckets).
  StalenessHistogram::Counts stale_counts{};
};

/// The same sample marked as its sender's last: it is leaving the run after a fault.
StateMsg Leaving(StateMsg last);
SourceMsg Leaving(SourceMsg last);
RecordMsg Leaving(RecordMsg last);

/// "the source" for 0, else "agent I": who sent a sample, for messages.
std::string PeerLabel(int sender);

}  // namespace dsr::protocol
