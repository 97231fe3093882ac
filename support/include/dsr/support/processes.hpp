#pragma once
// Child processes for multi-process tests: posix_spawn (no fork in a threaded test binary),
// output to files (a full pipe would deadlock), every wait bounded, cleanup by PID only.
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace dsr::support {

/// Starts argv[0] (a path) with `argv`: stdin from /dev/null, stdout to `out_path`, stderr to
/// `err_path` (with stdout when empty), both truncated. The one way this project's tests and
/// benchmark start a program. Throws std::runtime_error naming the program and the reason.
pid_t SpawnProgram(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path = "");

struct Child {
  std::string name;
  pid_t pid = -1;
  std::string log;  // stdout and stderr
  int status = -1;  // exit status once ended; 128+signal if killed
  double cpu_seconds = 0.0;  // user + system, once ended
  std::chrono::steady_clock::time_point ended_at;  // when it was reaped
  bool running() const { return pid > 0 && status < 0; }
};

class ProcessGroup {
 public:
  ~ProcessGroup();  // SIGKILLs whatever is still running
  Child& Spawn(const std::string& name, const std::vector<std::string>& argv, const std::string& log);
  /// Reaps children until all have ended or `timeout` passes; `while_running` is called on every
  /// poll while all children are alive. Then SIGTERM, and SIGKILL 3 s later, for the rest.
  /// Returns true if every child ended by itself in time.
  bool WaitAll(std::chrono::milliseconds timeout, const std::function<void()>& while_running = {});
  std::vector<Child>& children() { return children_; }
  const std::vector<Child>& children() const { return children_; }
  const Child& at(const std::string& name) const;
  /// Every child any ProcessGroup of this process has spawned, oldest first: the processes of a
  /// test are those spawned since it began.
  static std::vector<pid_t> SpawnedPids();

 private:
  bool Reap(bool block);
  std::vector<Child> children_;
};

/// The three programs of a distributed run.
struct NetworkPrograms {
  std::string agent, source, monitor;
};
/// Starts agents 1..n ("agent I", log agent-I.log), the source ("source") and the monitor
/// ("monitor", writing run.csv and run.json, its ready_s counted from before the first spawn;
/// --quiet unless `readout`; plus `monitor_options`),
/// all with `common` options, logs in `dir`. With `forked_agents`, one child "agents" instead of
/// the n first, `dsr-agent --ids all --log-dir dir` (log agents.log), forks the agents, as
/// launch/run.sh starts them.
void SpawnNetwork(ProcessGroup& group, const NetworkPrograms& programs, int agents,
                  const std::vector<std::string>& common, const std::string& dir, bool readout = false,
                  const std::vector<std::string>& monitor_options = {}, bool forked_agents = false);
/// The live processes whose parent is `parent` (from /proc), in no particular order.
std::vector<pid_t> ChildrenOf(pid_t parent);
/// The fields of /proc/PID/stat after the command name: [0] is field 3 (the state), [1] field 4
/// (the parent), [11] and [12] fields 14 and 15 (utime, stime). Empty if the process is gone.
std::vector<std::string> StatFields(pid_t pid);
/// The CPU time a live process has spent, all its threads' (ended ones too), in seconds to the
/// nanosecond: its process CPU clock, on the same count as wait4's rusage at its end. 0 if it is
/// gone. (/proc/PID/stat's utime and stime are whole clock ticks, each rounded down.)
double ProcessCpuSeconds(pid_t pid);

std::string ReadFile(const std::string& path);
/// Polls `path` until it contains `text` or `timeout` passes; returns whether it did.
bool WaitForText(const std::string& path, const std::string& text, std::chrono::milliseconds timeout);
/// Entries of /dev/shm.
std::vector<std::string> SharedMemoryEntries();
/// Entries of /dev/shm that are not in `before` (sorted) and that no process maps or holds open:
/// what dead processes left. Segments of runs going on beside a test are not counted, nor the
/// temporary sem.XXXXXX that glibc's sem_open makes and removes in passing.
std::vector<std::string> SharedMemoryLeftBehind(const std::vector<std::string>& before);
/// The /dev/shm entries a live process maps or holds open (sorted): what it leaves if SIGKILLed.
std::vector<std::string> SharedMemoryHeldBy(pid_t pid);
/// Whether `entry` is in `held` (sorted), a port's semaphore "sem.<port>_mutex" counting as held
/// with its port (Fast DDS opens it only while it uses the port).
bool SharedMemoryHeld(const std::string& entry, const std::vector<std::string>& held);

/// The runs a test owns: its DDS domains, its run ids and the processes it started.
struct SharedMemoryOwners {
  std::vector<int> domains;
  std::vector<std::string> run_ids;
  std::vector<pid_t> pids;
};
/// Whether the name of a Fast DDS /dev/shm entry proves it is none of `owners`': a port's files
/// (fastrtps_port<P>..., sem.fastrtps_port<P>_mutex) of another domain than theirs; a data-sharing
/// pool (fast_datasharing_<writer's GUID prefix>_...) of another process (prefix 01.0f.<host>.<pid,
/// low 16 bits>...) or of another run's source (prefix "DSRs" and the run id's hash, as
/// dds/src/participant.cpp makes the discovery server's). A participant's segment
/// (fastrtps_<random>) tells nobody: it is never foreign.
bool ForeignSharedMemory(const std::string& entry, const SharedMemoryOwners& owners);
/// SharedMemoryLeftBehind(before) without what is foreign to `owners`: what the test's own
/// processes left, not what a run beside it (in another domain) left meanwhile.
std::vector<std::string> SharedMemoryLeftBy(const SharedMemoryOwners& owners, const std::vector<std::string>& before);

/// Local and remote IPv4 addresses ("a.b.c.d") of every inet socket the process holds,
/// and the multicast groups joined in its network namespace.
struct SocketReport {
  std::vector<std::string> local_addresses;
  std::vector<std::string> remote_addresses;
  std::vector<std::string> multicast_groups;  // besides 224.0.0.1, which every interface joins
  int sockets = 0;
};
SocketReport InspectSockets(pid_t pid);

/// Proportional and resident set sizes of a process, in KiB (from /proc/PID/smaps_rollup).
struct MemoryUsage {
  long pss_kib = 0;
  long rss_kib = 0;
};
MemoryUsage ReadMemory(pid_t pid);

}  // namespace dsr::support
