#pragma once
// Runs a program as a child process (support::SpawnProgram), its stdout and stderr captured in files.
#include <chrono>
#include <string>
#include <vector>

namespace dsr::test {

struct ChildResult {
  bool timed_out = false;  ///< killed at the deadline
  int exit_status = -1;    ///< the exit status, -1 if it did not exit normally
  int signal = 0;          ///< the signal that ended it, 0 if none
  std::string out;
  std::string err;
};

/// Runs argv[0] (a path) with `argv`, stdout and stderr redirected to files in `scratch_dir`,
/// waits polling waitpid until `timeout`, then kills it. Throws std::runtime_error if it cannot
/// be started.
ChildResult RunChild(const std::vector<std::string>& argv, const std::string& scratch_dir,
                     std::chrono::milliseconds timeout = std::chrono::seconds(30));

}  // namespace dsr::test
