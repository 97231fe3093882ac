// dsr-agent --ids: the ids it accepts, and the forked processes it waits for (node::RunForked).
#include "dsr/node/forked.hpp"

#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dsr/support/processes.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

std::string IdsError(const std::string& spec, int agents) {
  try {
    node::ParseAgentIds(spec, agents);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(AgentIds, AreAllOrAListOfIdsAndRanges) {
  EXPECT_EQ(node::ParseAgentIds("all", 4), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(node::ParseAgentIds("3", 4), (std::vector<int>{3}));
  EXPECT_EQ(node::ParseAgentIds("1-3,7,9-10", 10), (std::vector<int>{1, 2, 3, 7, 9, 10}));
}

TEST(AgentIds, RefuseWhatNamesNoAgentOrOneTwice) {
  EXPECT_EQ(IdsError("0-3", 25), "--ids 0-3: agent 0 out of range 1..25");
  EXPECT_EQ(IdsError("20-26", 25), "--ids 20-26: agent 26 out of range 1..25");
  EXPECT_EQ(IdsError("5-2", 25), "--ids 5-2: range 5-2 runs backwards");
  EXPECT_EQ(IdsError("1-3,2", 25), "--ids 1-3,2: agent 2 given twice");
  EXPECT_EQ(IdsError("1,,2", 25), "--ids 1,,2: '' is not an agent id");
  EXPECT_EQ(IdsError("x", 25), "--ids x: 'x' is not an agent id");
  EXPECT_EQ(IdsError("3a", 25), "--ids 3a: '3a' is not an agent id");
  EXPECT_EQ(IdsError("", 25), "--ids : '' is not an agent id");
}

// RunForked returns in each child too: a child ends right there, with what it returned.
int RunForkedHere(const std::vector<int>& ids, const std::string& log_dir, const std::function<int(int)>& agent) {
  const pid_t test_process = getpid();
  const int status = node::RunForked(ids, log_dir, agent);
  if (getpid() != test_process) {
    std::cout.flush();
    std::_Exit(status);
  }
  return status;
}

TEST(RunForked, RunsEachAgentInItsOwnProcessAndNamesTheOnesThatFailed) {
  TempDir logs;
  const pid_t test_process = getpid();
  ::testing::internal::CaptureStderr();
  const int status = RunForkedHere({1, 2, 3}, logs.path(), [&](int id) {
    std::cout << "agent " << id << " ran in a process of its own: " << (getpid() != test_process) << std::endl;
    return id == 2 ? 3 : 0;
  });
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 3);
  EXPECT_EQ(said, "dsr-agent: agent 2 ended with status 3\n");
  for (int id : {1, 2, 3}) {
    const std::string log = ReadFile(logs.File("agent-" + std::to_string(id) + ".log"));
    EXPECT_NE(log.find("agent " + std::to_string(id) + ": pid "), std::string::npos) << log;
    EXPECT_NE(log.find("agent " + std::to_string(id) + " ran in a process of its own: 1"), std::string::npos) << log;
  }
}

TEST(RunForked, PassesAStopSignalOnToEveryAgent) {
  TempDir logs;
  ::testing::internal::CaptureStderr();
  // Agent 1 asks the parent to stop, as run.sh's cleanup or a terminal would; both agents wait for
  // the signal the parent passes on, and end by it (128 + SIGTERM).
  const int status = RunForkedHere({1, 2}, logs.path(), [](int id) {
    if (id == 1) kill(getppid(), SIGTERM);
    for (;;) pause();
    return 0;
  });
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 128 + SIGTERM);
  EXPECT_EQ(said, "dsr-agent: agent 1 ended with status 143\ndsr-agent: agent 2 ended with status 143\n");
}

TEST(RunForked, NoAgentStartsBeforeTheLastOneIsForked) {
  // Each child counts its parent's children as its agent starts and tells a thread of this process,
  // then stays until every child has counted: one that had already ended and been reaped would
  // lower the others' counts.
  constexpr int kAgents = 12;
  int counts[2], release[2];
  ASSERT_EQ(pipe(counts), 0);
  ASSERT_EQ(pipe(release), 0);
  std::vector<int> seen;
  std::thread collector([&] {
    for (pollfd in{counts[0], POLLIN, 0}; static_cast<int>(seen.size()) < kAgents && poll(&in, 1, 20000) > 0;) {
      unsigned char count = 0;
      if (read(counts[0], &count, 1) != 1) break;
      seen.push_back(count);
    }
    close(release[1]);  // with every child's copy closed too: the children may end
  });
  std::vector<int> ids;
  for (int id = 1; id <= kAgents; ++id) ids.push_back(id);
  const int status = RunForkedHere(ids, "", [&](int) {
    close(release[1]);
    const auto count = static_cast<unsigned char>(support::ChildrenOf(getppid()).size());
    if (write(counts[1], &count, 1) != 1) return 1;
    pollfd until{release[0], POLLIN, 0};
    return poll(&until, 1, 20000) > 0 ? 0 : 2;
  });
  collector.join();
  for (int end : {counts[0], counts[1], release[0]}) close(end);
  EXPECT_EQ(status, 0);
  EXPECT_EQ(seen, std::vector<int>(kAgents, kAgents));
}

}  // namespace
}  // namespace dsr::test
