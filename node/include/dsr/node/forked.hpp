#pragma once
// dsr-agent --ids: several agents started by one command, each its own process, forked from the
// command's process before any DDS work. The children then share the pages of the libraries the
// parent loaded and relocated, where each exec'd agent keeps private copies of them: lockstep
// grid:5x5 ran about 25% faster, grid:10x10 about 40% (docs/performance.md).
#include <functional>
#include <string>
#include <vector>

namespace dsr::node {

/// The agent ids of `--ids`: "all", or a comma-separated list of ids and ranges ("1-12,20").
/// Each must be in 1..agents, none twice; otherwise std::invalid_argument naming --ids.
std::vector<int> ParseAgentIds(const std::string& spec, int agents);

/// Forks one process per id. In each child: stdout and stderr go to `log_dir`/agent-<id>.log
/// (unless `log_dir` is empty), the child gets SIGTERM if this process dies, it waits (30 s at
/// most) until the last child is forked, and RunForked returns `agent(id)`, the child's exit
/// code. In this process: SIGINT and SIGTERM are passed on to every child (SIGKILL after a
/// further 10 s), each child's end that is not 0 is reported on stderr as "dsr-agent: agent <id>
/// ended with status <s>" (128 + the signal for a signal), and RunForked returns, once every
/// child ended, the first of them in id order (0 if all were 0). If a fork fails, the children
/// started are stopped as on SIGTERM and the status is 3 (ExitStatus::kFailed).
int RunForked(const std::vector<int>& ids, const std::string& log_dir, const std::function<int(int)>& agent);

}  // namespace dsr::node
