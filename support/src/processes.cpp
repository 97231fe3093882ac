#include "dsr/support/processes.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace dsr::support {

namespace {

// Every process /proc lists now.
std::vector<pid_t> LivePids() {
  std::vector<pid_t> pids;
  if (DIR* proc = opendir("/proc")) {
    while (dirent* e = readdir(proc))
      if (e->d_name[0] >= '0' && e->d_name[0] <= '9') pids.push_back(static_cast<pid_t>(std::stol(e->d_name)));
    closedir(proc);
  }
  return pids;
}

std::mutex spawned_mutex;
std::vector<pid_t> spawned;  // guarded by spawned_mutex

}  // namespace

std::vector<pid_t> ProcessGroup::SpawnedPids() {
  std::lock_guard<std::mutex> lock(spawned_mutex);
  return spawned;
}

ProcessGroup::~ProcessGroup() {
  for (Child& c : children_)
    if (c.running()) kill(c.pid, SIGKILL);
  Reap(true);
}

pid_t SpawnProgram(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
  if (argv.empty()) throw std::runtime_error("SpawnProgram: no program");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err_path.empty())
    posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  else
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) throw std::runtime_error("cannot spawn " + argv[0] + ": " + std::strerror(error));
  return pid;
}

Child& ProcessGroup::Spawn(const std::string& name, const std::vector<std::string>& argv,
                           const std::string& log) {
  const pid_t pid = SpawnProgram(argv, log);
  {
    std::lock_guard<std::mutex> lock(spawned_mutex);
    spawned.push_back(pid);
  }
  Child child;
  child.name = name;
  child.pid = pid;
  child.log = log;
  children_.push_back(child);
  return children_.back();
}

bool ProcessGroup::Reap(bool block) {
  bool any = false;
  for (Child& c : children_) {
    if (!c.running()) continue;
    int status = 0;
    rusage usage{};
    const pid_t r = wait4(c.pid, &status, block ? 0 : WNOHANG, &usage);
    if (r == c.pid) {
      c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      c.ended_at = std::chrono::steady_clock::now();
      c.cpu_seconds = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                      1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
      any = true;
    }
  }
  return any;
}

bool ProcessGroup::WaitAll(std::chrono::milliseconds timeout, const std::function<void()>& while_running) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto all_ended = [&] {
    return std::none_of(children_.begin(), children_.end(), [](const Child& c) { return c.running(); });
  };
  while (!all_ended() && std::chrono::steady_clock::now() < deadline) {
    Reap(false);
    const bool all_alive =
        std::all_of(children_.begin(), children_.end(), [](const Child& c) { return c.running(); });
    if (all_alive && while_running) while_running();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling interval, not a sync
  }
  if (all_ended()) return true;
  for (Child& c : children_)
    if (c.running()) kill(c.pid, SIGTERM);
  const auto kill_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (!all_ended() && std::chrono::steady_clock::now() < kill_deadline) {
    Reap(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (Child& c : children_)
    if (c.running()) kill(c.pid, SIGKILL);
  Reap(true);
  return false;
}

const Child& ProcessGroup::at(const std::string& name) const {
  for (const Child& c : children_)
    if (c.name == name) return c;
  throw std::out_of_range("no child " + name);
}

void SpawnNetwork(ProcessGroup& group, const NetworkPrograms& programs, int agents,
                  const std::vector<std::string>& common, const std::string& dir, bool readout,
                  const std::vector<std::string>& monitor_options, bool forked_agents) {
  auto spawn = [&](const std::string& name, std::vector<std::string> argv, const std::string& log) {
    argv.insert(argv.end(), common.begin(), common.end());
    group.Spawn(name, argv, dir + "/" + log);
  };
  // The monitor's ready_s counts from here, as launch/run.sh's does: from its own start it would
  // leave out the agents started one by one before it, not the forked ones' start.
  const double launch_wall_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  if (forked_agents)
    spawn("agents", {programs.agent, "--ids", "all", "--log-dir", dir}, "agents.log");
  else
    for (int id = 1; id <= agents; ++id)
      spawn("agent " + std::to_string(id), {programs.agent, "--id", std::to_string(id)},
            "agent-" + std::to_string(id) + ".log");
  spawn("source", {programs.source}, "source.log");
  std::vector<std::string> monitor{programs.monitor, "--csv", dir + "/run.csv", "--metrics-json",
                                   dir + "/run.json", "--launch-time", std::to_string(launch_wall_s)};
  if (!readout) monitor.push_back("--quiet");
  monitor.insert(monitor.end(), monitor_options.begin(), monitor_options.end());
  spawn("monitor", monitor, "monitor.log");
}

std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> children;
  for (pid_t pid : LivePids()) {
    const std::vector<std::string> fields = StatFields(pid);
    if (fields.size() > 1 && std::stol(fields[1]) == parent) children.push_back(pid);  // field 4, ppid
  }
  return children;
}

std::vector<std::string> StatFields(pid_t pid) {
  const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const size_t close = stat.rfind(')');  // the name may hold spaces and parentheses
  std::vector<std::string> fields;
  if (close == std::string::npos || close + 2 > stat.size()) return fields;
  std::istringstream words(stat.substr(close + 2));
  for (std::string word; words >> word;) fields.push_back(word);
  return fields;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool WaitForText(const std::string& path, const std::string& text, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (ReadFile(path).find(text) == std::string::npos) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // polling interval, not a sync
  }
  return true;
}

std::vector<std::string> SharedMemoryEntries() {
  std::vector<std::string> entries;
  if (DIR* dir = opendir("/dev/shm")) {
    while (dirent* e = readdir(dir))
      if (e->d_name[0] != '.') entries.emplace_back(e->d_name);
    closedir(dir);
  }
  std::sort(entries.begin(), entries.end());
  return entries;
}

namespace {

// The /dev/shm entries the process under `base` (/proc/PID) maps or holds open, into `used`.
void SharedMemoryOf(const std::string& base, std::set<std::string>& used) {
  const std::string prefix = "/dev/shm/";
  {
    std::ifstream maps(base + "/maps");
    for (std::string line; std::getline(maps, line);)
      if (const size_t at = line.find(prefix); at != std::string::npos)
        used.insert(line.substr(at + prefix.size(), line.find(' ', at) - at - prefix.size()));
    if (DIR* fds = opendir((base + "/fd").c_str())) {
      while (dirent* e = readdir(fds)) {
        char target[512];
        const ssize_t len = readlink((base + "/fd/" + e->d_name).c_str(), target, sizeof target - 1);
        if (len <= 0) continue;
        target[len] = 0;
        if (std::string(target).rfind(prefix, 0) == 0) used.insert(target + prefix.size());
      }
      closedir(fds);
    }
  }
}

// Every /dev/shm entry some readable process maps (a segment) or holds open (a lock file).
std::set<std::string> SharedMemoryInUse() {
  std::set<std::string> used;
  for (pid_t pid : LivePids()) SharedMemoryOf("/proc/" + std::to_string(pid), used);
  return used;
}

}  // namespace

std::vector<std::string> SharedMemoryHeldBy(pid_t pid) {
  std::set<std::string> used;
  SharedMemoryOf("/proc/" + std::to_string(pid), used);
  return {used.begin(), used.end()};
}

bool SharedMemoryHeld(const std::string& entry, const std::vector<std::string>& held) {
  auto in = [&](const std::string& e) { return std::binary_search(held.begin(), held.end(), e); };
  const std::string sem = "sem.", mutex = "_mutex";
  if (entry.rfind(sem, 0) == 0 && entry.size() > sem.size() + mutex.size() &&
      entry.compare(entry.size() - mutex.size(), mutex.size(), mutex) == 0)
    return in(entry) || in(entry.substr(sem.size(), entry.size() - sem.size() - mutex.size()));
  return in(entry);
}

namespace {

// glibc's sem_open makes a "sem.XXXXXX" (6 random letters and digits), links it to its real name
// and removes it at once: seen in passing beside a run, never left.
bool SemaphoreInTheMaking(const std::string& entry) {
  return entry.size() == 10 && entry.rfind("sem.", 0) == 0 &&
         std::all_of(entry.begin() + 4, entry.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)); });
}

}  // namespace

std::vector<std::string> SharedMemoryLeftBehind(const std::vector<std::string>& before) {
  const std::set<std::string> in_use_set = SharedMemoryInUse();
  const std::vector<std::string> in_use(in_use_set.begin(), in_use_set.end());
  std::vector<std::string> left;
  for (const std::string& entry : SharedMemoryEntries())
    if (!std::binary_search(before.begin(), before.end(), entry) && !SharedMemoryHeld(entry, in_use) &&
        !SemaphoreInTheMaking(entry))
      left.push_back(entry);
  return left;
}

namespace {

// The number after `prefix` at the start of `text` (digits only), or -1.
long NumberAfter(const std::string& text, const std::string& prefix) {
  if (text.rfind(prefix, 0) != 0) return -1;
  const size_t end = text.find_first_not_of("0123456789", prefix.size());
  const std::string digits = text.substr(prefix.size(), end == std::string::npos ? std::string::npos : end - prefix.size());
  return digits.empty() || digits.size() > 6 ? -1 : std::stol(digits);
}

// The low 16 bits of the creator's pid in a data-sharing pool's name: Fast DDS 2.9's GUID prefix
// is vendor 01.0f, host id (2 bytes), pid (2 bytes, little endian), then random and participant.
long PoolPid(const std::string& entry) {
  const std::string prefix = "fast_datasharing_01.0f.";
  if (entry.rfind(prefix, 0) != 0 || entry.size() < prefix.size() + 12) return -1;
  const std::string bytes = entry.substr(prefix.size() + 6, 5);  // after "hh.hh.": "lo.hi"
  if (bytes[2] != '.') return -1;
  char* end = nullptr;
  const std::string hex = bytes.substr(3, 2) + bytes.substr(0, 2);
  const long pid = std::strtol(hex.c_str(), &end, 16);
  return end == hex.c_str() + 4 ? pid : -1;
}

// The data-sharing pools of a run's source, its discovery server, are named by its fixed GUID
// prefix: "DSRs" then the FNV-1a hash of "<run id>/discovery", little endian (ServerPrefix in
// dds/src/participant.cpp).
std::string ServerPoolPrefix(const std::string& run_id) {
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : run_id + "/discovery") hash = (hash ^ c) * 1099511628211ull;
  std::string prefix = "fast_datasharing_44.53.52.73";
  char byte[4];
  for (int i = 0; i < 8; ++i) {
    std::snprintf(byte, sizeof byte, ".%02x", static_cast<unsigned>((hash >> (8 * i)) & 0xff));
    prefix += byte;
  }
  return prefix + "_";
}

}  // namespace

bool ForeignSharedMemory(const std::string& entry, const SharedMemoryOwners& owners) {
  const std::string name = entry.rfind("sem.", 0) == 0 ? entry.substr(4) : entry;
  // RTPS ports are 7400 + 250 * domain + an offset below 250 (participant ids up to 119).
  if (const long port = NumberAfter(name, "fastrtps_port"); port >= 7400) {
    const int domain = static_cast<int>((port - 7400) / 250);
    return std::find(owners.domains.begin(), owners.domains.end(), domain) == owners.domains.end();
  }
  if (const long pid = PoolPid(entry); pid >= 0)
    return std::none_of(owners.pids.begin(), owners.pids.end(), [&](pid_t p) { return (p & 0xffff) == pid; });
  if (entry.rfind("fast_datasharing_44.53.52.73.", 0) == 0)
    return std::none_of(owners.run_ids.begin(), owners.run_ids.end(),
                        [&](const std::string& id) { return entry.rfind(ServerPoolPrefix(id), 0) == 0; });
  return false;
}

std::vector<std::string> SharedMemoryLeftBy(const SharedMemoryOwners& owners, const std::vector<std::string>& before) {
  std::vector<std::string> left = SharedMemoryLeftBehind(before);
  left.erase(std::remove_if(left.begin(), left.end(),
                            [&](const std::string& entry) { return ForeignSharedMemory(entry, owners); }),
             left.end());
  return left;
}

namespace {

// "0100007F:1CE9" -> "127.0.0.1" (the kernel prints the address in host byte order, little endian)
std::string Ipv4FromProc(const std::string& hex) {
  const unsigned long value = std::stoul(hex.substr(0, 8), nullptr, 16);
  std::ostringstream out;
  out << (value & 0xff) << '.' << ((value >> 8) & 0xff) << '.' << ((value >> 16) & 0xff) << '.'
      << ((value >> 24) & 0xff);
  return out.str();
}

std::set<std::string> SocketInodes(pid_t pid) {
  std::set<std::string> inodes;
  const std::string fd_dir = "/proc/" + std::to_string(pid) + "/fd";
  if (DIR* dir = opendir(fd_dir.c_str())) {
    while (dirent* e = readdir(dir)) {
      char target[256];
      const ssize_t len = readlink((fd_dir + "/" + e->d_name).c_str(), target, sizeof target - 1);
      if (len <= 0) continue;
      target[len] = 0;
      const std::string t = target;
      if (t.rfind("socket:[", 0) == 0) inodes.insert(t.substr(8, t.size() - 9));
    }
    closedir(dir);
  }
  return inodes;
}

}  // namespace

SocketReport InspectSockets(pid_t pid) {
  SocketReport report;
  const std::set<std::string> inodes = SocketInodes(pid);
  const std::string net = "/proc/" + std::to_string(pid) + "/net/";
  for (const char* table : {"udp", "tcp", "udp6", "tcp6", "raw"}) {
    std::ifstream in(net + table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      std::istringstream f(line);
      std::string slot, local, remote, state, queues, timer, retr, uid, timeout, inode;
      f >> slot >> local >> remote >> state >> queues >> timer >> retr >> uid >> timeout >> inode;
      if (!inodes.count(inode)) continue;
      ++report.sockets;
      const bool v6 = std::string(table).find('6') != std::string::npos;
      report.local_addresses.push_back(v6 ? "ipv6:" + local : Ipv4FromProc(local));
      report.remote_addresses.push_back(v6 ? "ipv6:" + remote : Ipv4FromProc(remote));
    }
  }
  std::ifstream igmp(net + "igmp");  // group lines start with a tab; interface lines do not
  std::string line;
  while (std::getline(igmp, line)) {
    if (line.empty() || line[0] != '\t') continue;
    std::istringstream f(line);
    std::string group;
    f >> group;
    if (group != "010000E0") report.multicast_groups.push_back(Ipv4FromProc(group));
  }
  return report;
}

double ProcessCpuSeconds(pid_t pid) {
  clockid_t clock{};
  timespec spent{};
  if (clock_getcpuclockid(pid, &clock) != 0 || clock_gettime(clock, &spent) != 0) return 0.0;
  return static_cast<double>(spent.tv_sec) + 1e-9 * static_cast<double>(spent.tv_nsec);
}

MemoryUsage ReadMemory(pid_t pid) {
  MemoryUsage usage;
  std::ifstream in("/proc/" + std::to_string(pid) + "/smaps_rollup");
  std::string line;
  while (std::getline(in, line)) {  // the first line is an address range, then "Key: value kB"
    std::istringstream fields(line);
    std::string key;
    long value = 0;
    if (!(fields >> key >> value)) continue;
    if (key == "Pss:") usage.pss_kib = value;
    if (key == "Rss:") usage.rss_kib = value;
  }
  return usage;
}

}  // namespace dsr::support
