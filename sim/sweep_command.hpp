#pragma once
// dsr-sim --sweep: the run of a sweep from its options, read by dsr-sim's table
// (dsr/cli/program_options.hpp).
#include "dsr/cli/program_options.hpp"
#include "dsr/core/scenario.hpp"

namespace dsr {

/// Runs the sweep of `sweep` around `base`: the table on stdout, progress on stderr, the CSV and
/// figure if asked; with --sweep-points only each point's status and options. Returns the exit
/// status.
int RunSweep(const ScenarioOptions& base, const cli::SweepOptions& sweep);

}  // namespace dsr
