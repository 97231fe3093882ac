#pragma once
// The fixture of every multi-process test: a directory, a DDS domain and run id of the test alone
// (support/domain_lease.hpp: tests in other ctest runs, the benchmark or another person's tests
// never share it), the network's processes started with the common options, a process killed
// mid-run, the /dev/shm check of what the test's own processes left, and dsr-sim's trajectory for
// the byte-for-byte comparison. The programs are DSR_AGENT, DSR_SOURCE, DSR_MONITOR and DSR_SIM,
// defined by the dsr_process_test target.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <list>
#include <string>
#include <vector>

#include "dsr/support/domain_lease.hpp"
#include "dsr/support/processes.hpp"

namespace dsr::test {

using Time = std::chrono::steady_clock::time_point;

/// How ProcessTest::StartNetwork starts a network, where the defaults do not do.
struct NetworkStart {
  bool readout = false;                      ///< the monitor's live readout (KillMidRun waits on it)
  std::vector<std::string> monitor_options;  ///< for the monitor alone, after its own
  std::string dir;                           ///< logs, run.csv and run.json; the test directory if empty
  std::vector<std::string> run_options;      ///< instead of RunOptions(), for a network beside
};

class ProcessTest : public ::testing::Test {
 public:
  /// What TearDown asserts about the /dev/shm entries the test's processes left. It removes them
  /// in every case (a test fails if one cannot be removed).
  enum class SharedMemoryCheck {
    kNotChecked,           ///< the test checks where it means to, or may kill processes anywhere
    kNothingLeft,          ///< any entry left is a failure
    kOnlyWhatKilledHeld,   ///< an entry not held by a process killed with Kill() is a failure
  };

 protected:
  /// `tag` begins the run id (<tag>-<pid>-<n>-<domain>) and the directory (/tmp/dsr-<run id>-<test>).
  explicit ProcessTest(std::string tag, SharedMemoryCheck check = SharedMemoryCheck::kNotChecked);
  void SetUp() override;
  /// Waits up to 10 s for group_ to end (then ends the rest), checks and removes what the test's
  /// processes left in /dev/shm, and removes the directory, or keeps it and says where.
  void TearDown() override;

  // The directory.
  std::string Path(const std::string& file) const { return (dir_ / file).string(); }
  const std::filesystem::path& dir() const { return dir_; }

  // The domain and run id.
  int domain() const { return leases_.front().domain(); }
  const std::string& run_id() const { return run_id_; }
  /// {"--domain", D, "--run-id", ID}: what every process of the test's network is given.
  std::vector<std::string> RunOptions() const;
  /// `options` followed by RunOptions().
  std::vector<std::string> WithRun(std::vector<std::string> options) const;
  /// Another domain, for a second network beside the first; held until the test ends.
  const support::DomainLease& LeaseAnotherDomain();

  // Processes.
  /// Agents 1..`agents` ("agent I", agent-I.log), the source ("source") and the monitor
  /// ("monitor", writing run.csv and run.json) in `group`, each with `options` then the run options.
  void StartNetwork(support::ProcessGroup& group, int agents, const std::vector<std::string>& options,
                    const NetworkStart& start = {});
  /// The same in group_.
  void StartNetwork(int agents, const std::vector<std::string>& options, const NetworkStart& start = {}) {
    StartNetwork(group_, agents, options, start);
  }
  /// The child of group_ named `name`; throws std::out_of_range if there is none.
  support::Child& ChildNamed(const std::string& name);
  /// SIGKILLs `name` of group_ now, noting the /dev/shm entries it holds (it cannot remove them).
  Time Kill(const std::string& name);
  /// Waits until the run is under way (GO in agent-1.log, then the monitor's readout in the 2%
  /// band: records are flowing), then Kill(name). Needs NetworkStart::readout.
  Time KillMidRun(const std::string& name);
  /// Every log of group_, each after a "--- name" line.
  std::string AllLogs() const;

  // /dev/shm.
  /// What the processes of this test left in /dev/shm so far (support::SharedMemoryLeftBy for
  /// its domains, its networks' run ids and the processes spawned since SetUp).
  std::vector<std::string> SharedMemoryLeft() const;

  // The reference.
  /// Runs dsr-sim with `scenario`, writing `file` in the directory, and returns that CSV; a test
  /// failure (naming dsr-sim's output) and "" if dsr-sim did not end with status 0 in 60 s.
  std::string ReferenceCsv(const std::vector<std::string>& scenario, const std::string& file = "reference.csv");

  support::ProcessGroup group_;  ///< the test's network, if it uses StartNetwork(agents, ...)

 private:
  const std::string tag_;
  const SharedMemoryCheck check_;
  std::list<support::DomainLease> leases_;  // the first is the test's own; a list keeps references valid
  std::string run_id_;
  std::vector<std::string> run_ids_;  // run_id_ and those of networks started beside it
  std::filesystem::path dir_;
  std::vector<std::string> shm_before_, killed_held_;
  size_t first_spawned_ = 0;  // index in ProcessGroup::SpawnedPids() of the test's first child
};

/// `actual` equals `expected` byte for byte; if not, the failure says where they first differ.
::testing::AssertionResult SameBytes(const std::string& actual, const std::string& expected);
/// The header line of a trajectory CSV, then its rows for the steps `from`..N.
std::string RowsFrom(const std::string& csv, long from);

}  // namespace dsr::test
