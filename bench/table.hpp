#pragma once
// dsr-bench's two Markdown tables, lockstep and real time: every row's median beside each of its
// runs and, when another commit's programs ran beside this build's, both rows side by side with
// the ratio this / baseline.
#include <string>
#include <vector>

#include "bench.hpp"

namespace dsr::bench {

/// One scenario's runs by every program set (runs[k] by set k, in round order) and why a set
/// could not run it (refusals[k], "" if it could).
struct Row {
  Scenario scenario;
  std::vector<std::vector<Result>> runs;
  std::vector<std::string> refusals;
  std::vector<FloorResult> floor;  ///< a grid's plain row (scenario.floor): dsr-floor's runs
  const Row* floor_row = nullptr;  ///< the row of the same graph holding its floor, if any
};

/// The one-hop DDS latency the lockstep steps are set against.
struct HopFloor {
  bool ok = false;
  double hop_ms = 0;
};

/// The tables of `rows`, run by `sets`: this build alone, or a baseline and then this build.
/// Each returns how many runs failed or differed from dsr-sim, a refusal counting as one.
int PrintLockstepTable(const std::vector<Row>& rows, const std::vector<ProgramSet>& sets, const HopFloor& hop);
/// Below the lockstep table: the external peer's runs (--peer-dir) against `row` (grid:5x5's plain
/// row) run by the last set. Returns how many peer runs failed.
int PrintPeerLine(const std::vector<PeerResult>& peer, const std::string& command, const Row* row);
int PrintRealtimeTable(const std::vector<Row>& rows, const std::vector<ProgramSet>& sets);

}  // namespace dsr::bench
