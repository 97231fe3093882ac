#pragma once
// A grid:3x3 network of real processes for fault tests: its own directory, domain and run id,
// a helper to SIGKILL one of its processes mid-run, and a TearDown that removes what the killed
// processes left in /dev/shm (never a segment a live process, of a run beside, still holds).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"

namespace dsr::test {

class KilledNetwork : public ::testing::Test {
 protected:
  /// `tag` names the test's directory; `steps` is the run's length.
  KilledNetwork(std::string tag, std::string steps) : tag_(std::move(tag)), steps_(std::move(steps)) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("dsr-" + tag_ + "-" + std::to_string(getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    shm_before_ = support::SharedMemoryEntries();
    common_ = {"--graph", "grid:3x3", "--steps", steps_, "--domain", std::to_string(1 + getpid() % 200),
               "--run-id", tag_ + "-" + std::to_string(getpid())};
  }
  void TearDown() override {
    group_.WaitAll(std::chrono::seconds(10));
    for (const std::string& entry : support::SharedMemoryLeftBehind(shm_before_))
      std::filesystem::remove(std::filesystem::path("/dev/shm") / entry);
    EXPECT_EQ(support::SharedMemoryLeftBehind(shm_before_), std::vector<std::string>{});
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  /// Agents 1..9, the source and the monitor (with its readout), with common_ and `extra`.
  void Start(const std::vector<std::string>& extra = {}) {
    common_.insert(common_.end(), extra.begin(), extra.end());
    support::SpawnNetwork(group_, {DSR_AGENT, DSR_SOURCE, DSR_MONITOR}, 9, common_, dir_.string(), true);
  }
  std::string Path(const std::string& f) const { return (dir_ / f).string(); }
  support::Child& ChildNamed(const std::string& name) {
    for (support::Child& c : group_.children())
      if (c.name == name) return c;
    throw std::out_of_range(name);
  }
  // Kills `victim` once the run is under way; returns when it was killed.
  std::chrono::steady_clock::time_point KillMidRun(const std::string& victim) {
    EXPECT_TRUE(support::WaitForText(Path("agent-1.log"), ": GO ", std::chrono::seconds(60)))
        << support::ReadFile(Path("agent-1.log"));
    // The monitor's readout says so once the network is in the band: records are flowing.
    EXPECT_TRUE(support::WaitForText(Path("monitor.log"), "within 2%", std::chrono::seconds(30)))
        << support::ReadFile(Path("monitor.log"));
    kill(ChildNamed(victim).pid, SIGKILL);
    return std::chrono::steady_clock::now();
  }

  /// What the processes other than `victim` left: each must have ended non-zero (a fault stops
  /// the run); `last_exit_s` is when the last of them ended, after `killed_at`.
  struct Survivors {
    double last_exit_s = 0;
    std::string logs;
  };
  Survivors ExpectTheOthersStopped(const std::string& victim, std::chrono::steady_clock::time_point killed_at) {
    Survivors survivors;
    for (const support::Child& c : group_.children()) {
      if (c.name == victim) continue;
      EXPECT_NE(c.status, 0) << c.name << " exited 0 after a fault";
      survivors.last_exit_s =
          std::max(survivors.last_exit_s, std::chrono::duration<double>(c.ended_at - killed_at).count());
      survivors.logs += support::ReadFile(c.log);
    }
    return survivors;
  }

  const std::string tag_, steps_;
  std::filesystem::path dir_;
  std::vector<std::string> shm_before_, common_;
  support::ProcessGroup group_;
};

}  // namespace dsr::test
