#include "dsr/node/forked.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>

#include "dsr/core/exit_status.hpp"
#include "dsr/support/fork.hpp"

namespace dsr::node {

namespace {

int ParseId(const std::string& word, int agents, const std::string& spec) {
  std::size_t used = 0;
  int id = 0;
  try {
    id = std::stoi(word, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (word.empty() || used != word.size())
    throw std::invalid_argument("--ids " + spec + ": '" + word + "' is not an agent id");
  if (id < 1 || id > agents)
    throw std::invalid_argument("--ids " + spec + ": agent " + word + " out of range 1.." + std::to_string(agents));
  return id;
}

// What the parent waits for: a child's end, a stop signal to pass on, the end of the grace.
sigset_t ParentSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (int signal : {SIGCHLD, SIGINT, SIGTERM, SIGALRM}) sigaddset(&set, signal);
  return set;
}

// The child's side, once forked (tied to its parent by ForkTiedToParent): its log.
void BecomeAgent(int id, const std::string& log_dir, pid_t parent) {
  if (!log_dir.empty()) {
    const std::string path = log_dir + "/agent-" + std::to_string(id) + ".log";
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      std::cerr << "dsr-agent: --log-dir: cannot write " << path << std::endl;
      std::_Exit(ExitCode(ExitStatus::kBadInput));
    }
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  // Every child has its parent's command line: this says which process is which agent.
  std::cout << "agent " << id << ": pid " << getpid() << ", forked by dsr-agent --ids (pid " << parent << ")"
            << std::endl;
}

int StatusOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return ExitCode(ExitStatus::kSignal) + WTERMSIG(wait_status);
  return ExitCode(ExitStatus::kFailed);
}

// The children wait at a gate until the parent has forked the last of them. Started as they were
// forked, the first ones' discovery kept the two cores busy, the parent forking them got a share
// of 1 / (children + 1) of them, and the forks of grid:20x20 spread over 20 s in which every agent
// already started answered heartbeats and announcements. The gate is a pipe whose write end only
// the parent holds: its close, or the parent's end, opens it.
class StartGate {
 public:
  StartGate() {
    if (pipe2(ends_, O_CLOEXEC) != 0) ends_[0] = ends_[1] = -1;  // no gate: each child starts at once
  }
  /// In the parent, once every child is forked.
  void Open() { Close(); }
  /// In a child: waits for Open, at most `limit_ms` (the gate orders the start, never stops it).
  void Pass(int limit_ms) {
    CloseEnd(1);
    if (ends_[0] < 0) return;
    pollfd gate{ends_[0], POLLIN, 0};
    while (poll(&gate, 1, limit_ms) < 0 && errno == EINTR) {
    }
    CloseEnd(0);
  }
  ~StartGate() { Close(); }

 private:
  void Close() {
    CloseEnd(0);
    CloseEnd(1);
  }
  void CloseEnd(int end) {
    if (ends_[end] >= 0) close(ends_[end]);
    ends_[end] = -1;
  }
  int ends_[2];
};

}  // namespace

std::vector<int> ParseAgentIds(const std::string& spec, int agents) {
  std::vector<int> ids;
  if (spec == "all") {
    for (int id = 1; id <= agents; ++id) ids.push_back(id);
    return ids;
  }
  std::set<int> seen;
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', start), spec.size());
    const std::string item = spec.substr(start, comma - start);
    const std::size_t dash = item.find('-');
    const int first = ParseId(item.substr(0, dash), agents, spec);
    const int last = dash == std::string::npos ? first : ParseId(item.substr(dash + 1), agents, spec);
    if (last < first) throw std::invalid_argument("--ids " + spec + ": range " + item + " runs backwards");
    for (int id = first; id <= last; ++id) {
      if (!seen.insert(id).second)
        throw std::invalid_argument("--ids " + spec + ": agent " + std::to_string(id) + " given twice");
      ids.push_back(id);
    }
    start = comma + 1;
  }
  return ids;
}

int RunForked(const std::vector<int>& ids, const std::string& log_dir, const std::function<int(int)>& agent) {
  const pid_t parent = getpid();
  // Blocked, and taken one at a time by sigwaitinfo: no signal is lost between two waits.
  const sigset_t set = ParentSignals();
  sigset_t before;
  sigprocmask(SIG_BLOCK, &set, &before);
  std::cout.flush();
  std::cerr.flush();
  std::map<pid_t, int> children;  // pid -> agent id
  bool stopping = false, all_started = true;
  auto pass_on = [&](int signal, const std::map<int, int>& ended) {
    for (const auto& [pid, id] : children)
      if (!ended.count(id)) kill(pid, signal);
  };
  StartGate gate;
  for (int id : ids) {
    const pid_t pid = support::ForkTiedToParent(set, SIGTERM);
    if (pid < 0) {
      std::cerr << "dsr-agent: cannot start agent " << id << " (fork failed); stopping the others" << std::endl;
      stopping = true;
      all_started = false;
      break;
    }
    if (pid == 0) {
      BecomeAgent(id, log_dir, parent);
      gate.Pass(30000);
      return agent(id);
    }
    children[pid] = id;
  }
  gate.Open();
  std::map<int, int> status_of;  // agent id -> exit code
  if (stopping) {
    pass_on(SIGTERM, status_of);
    alarm(10);
  }
  while (status_of.size() < children.size()) {
    siginfo_t info{};
    const int signal = sigwaitinfo(&set, &info);
    if (signal == SIGINT || signal == SIGTERM) {
      if (!stopping) alarm(10);  // children get 10 s to end cleanly, then SIGKILL
      stopping = true;
      pass_on(signal, status_of);
    } else if (signal == SIGALRM) {
      pass_on(SIGKILL, status_of);
    }
    // SIGCHLD, or anything else: reap every child that ended.
    for (int wait_status = 0;;) {
      const pid_t pid = waitpid(-1, &wait_status, WNOHANG);
      if (pid <= 0) break;
      const auto child = children.find(pid);
      if (child != children.end()) status_of[child->second] = StatusOf(wait_status);
    }
  }
  alarm(0);
  sigprocmask(SIG_SETMASK, &before, nullptr);
  int first_failure = all_started ? 0 : ExitCode(ExitStatus::kFailed);
  for (const auto& [id, status] : status_of) {
    if (status == 0) continue;
    std::cerr << "dsr-agent: agent " << id << " ended with status " << status << std::endl;
    if (first_failure == 0) first_failure = status;
  }
  return first_failure;
}

}  // namespace dsr::node
