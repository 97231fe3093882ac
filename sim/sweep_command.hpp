#pragma once
// dsr-sim --sweep: its options, and the run of a sweep from the parsed command line.
#include "dsr/cli/options.hpp"

namespace dsr {

/// Adds --sweep, --sweep-csv, --sweep-plot, --sweep-column and --sweep-points to `cli`.
void DeclareSweepOptions(cli::CommandLine& cli);
/// Whether the command line (or its --config) asks for a sweep.
bool WantsSweep(const cli::CommandLine& cli);
/// Runs the sweep: the table on stdout, progress on stderr, the CSV and figure if asked; with
/// --sweep-points only each point's status and options. Returns the exit status.
int RunSweep(const cli::CommandLine& cli);

}  // namespace dsr
