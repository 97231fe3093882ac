#pragma once
// A grid:3x3 network of real processes for fault tests (on ProcessTest: its own directory, domain
// and run id), with the scenario's options in common_ and a check of what the processes other
// than a killed one did. TearDown removes what the killed processes left in /dev/shm.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "dsr/support/processes.hpp"
#include "process_test.hpp"

namespace dsr::test {

class KilledNetwork : public ProcessTest {
 protected:
  /// `tag` begins the test's run id and directory; `steps` is the run's length.
  KilledNetwork(std::string tag, std::string steps) : ProcessTest(std::move(tag)), steps_(std::move(steps)) {}

  void SetUp() override {
    ProcessTest::SetUp();
    common_ = {"--graph", "grid:3x3", "--steps", steps_};
  }
  /// Agents 1..9, the source and the monitor (with its readout), with common_ and `extra`, then
  /// the run options.
  void Start(const std::vector<std::string>& extra = {}) {
    common_.insert(common_.end(), extra.begin(), extra.end());
    NetworkStart start;
    start.readout = true;
    StartNetwork(9, common_, start);
  }

  /// What the processes other than `victim` left: each must have ended non-zero (a fault stops
  /// the run); `last_exit_s` is when the last of them ended, after `killed_at`.
  struct Survivors {
    double last_exit_s = 0;
    std::string logs;
  };
  Survivors ExpectTheOthersStopped(const std::string& victim, Time killed_at) {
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

  const std::string steps_;
  std::vector<std::string> common_;  // the options of every process, before RunOptions()
};

}  // namespace dsr::test
