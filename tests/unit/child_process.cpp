#include "child_process.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "dsr/support/processes.hpp"
#include "temp_dir.hpp"

namespace dsr::test {

namespace {

// Waits for `pid` until the deadline; kills it if it is still running then.
ChildResult Wait(pid_t pid, std::chrono::milliseconds timeout) {
  ChildResult result;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR)
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid, SIGKILL);
      while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      result.timed_out = true;
      break;
    }
    // The polling interval of the deadline check, not a wait for an event.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (WIFEXITED(status)) result.exit_status = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  return result;
}

}  // namespace

ChildResult RunChild(const std::vector<std::string>& argv, const std::string& scratch_dir,
                     std::chrono::milliseconds timeout) {
  static int counter = 0;
  const std::string stem = scratch_dir + "/child" + std::to_string(++counter);
  const std::string out_path = stem + ".stdout", err_path = stem + ".stderr";
  const pid_t pid = support::SpawnProgram(argv, out_path, err_path);  // throws naming the program

  ChildResult result = Wait(pid, timeout);
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

}  // namespace dsr::test
