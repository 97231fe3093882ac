#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "temp_dir.hpp"

extern char** environ;

namespace dsr::test {

namespace {

// Owns the posix_spawn file actions.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;

  void RedirectToFile(int fd, const std::string& path) {
    if (posix_spawn_file_actions_addopen(&actions_, fd, path.c_str(),
                                         O_WRONLY | O_CREAT | O_TRUNC, 0644) != 0)
      throw std::runtime_error("posix_spawn_file_actions_addopen failed for " + path);
  }
  const posix_spawn_file_actions_t* get() const { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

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
  FileActions actions;
  actions.RedirectToFile(STDOUT_FILENO, out_path);
  actions.RedirectToFile(STDERR_FILENO, err_path);

  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, args[0], actions.get(), nullptr, args.data(), environ);
  if (error != 0)
    throw std::runtime_error("posix_spawn " + argv.at(0) + ": " + std::strerror(error));

  ChildResult result = Wait(pid, timeout);
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

}  // namespace dsr::test
