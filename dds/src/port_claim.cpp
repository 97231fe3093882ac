#include "dsr/dds/port_claim.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace dsr::dds {

namespace {

constexpr int kHighestPort = 65535;

// A claim as its file says: run `run_id` in `domain` holds participant ids first..first+ids-1.
struct Claim {
  int domain = 0;
  std::string run_id;
  int first = 0;
  int ids = 0;
  int FirstPort() const { return PortClaim::PortOf(domain, first); }
  int EndPort() const { return PortClaim::PortOf(domain, first + ids); }  // past the last
};

std::runtime_error Failure(const std::string& directory, const std::string& what) {
  return std::runtime_error("port claim in " + directory + ": " + what);
}

// Shared by every user of the machine, so made like /tmp: world-writable and sticky.
void MakeDirectory(const std::string& directory) {
  if (mkdir(directory.c_str(), 01777) == 0) {
    chmod(directory.c_str(), 01777);
    return;
  }
  struct stat info {};
  if (errno != EEXIST || stat(directory.c_str(), &info) != 0 || !S_ISDIR(info.st_mode))
    throw Failure(directory, std::string("cannot use the directory: ") + std::strerror(errno));
}

// Holds `path` (made if missing) under an exclusive flock for its scope.
class Exclusive {
 public:
  Exclusive(const std::string& path, const std::string& directory) {
    fd_ = open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 && errno == EACCES) fd_ = open(path.c_str(), O_RDONLY | O_CLOEXEC);  // another user's
    if (fd_ < 0) throw Failure(directory, "cannot open " + path + ": " + std::strerror(errno));
    fchmod(fd_, 0644);
    while (flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~Exclusive() { close(fd_); }

 private:
  int fd_;
};

std::optional<Claim> ReadClaim(int fd) {
  char text[256];
  const ssize_t length = pread(fd, text, sizeof text - 1, 0);
  if (length <= 0) return std::nullopt;
  text[length] = '\0';
  std::istringstream in(text);
  Claim claim;
  if (!(in >> claim.domain >> claim.run_id >> claim.first >> claim.ids)) return std::nullopt;
  return claim;
}

// A claim file of this directory, open, and whether a live process holds it.
struct ClaimFile {
  int fd = -1;
  std::string path;
  std::optional<Claim> claim;
  bool live = false;
};

// Every claim file, read; each left open (the caller closes them).
std::vector<ClaimFile> ClaimFiles(const std::string& directory) {
  std::vector<ClaimFile> files;
  DIR* dir = opendir(directory.c_str());
  if (!dir) throw Failure(directory, std::string("cannot list it: ") + std::strerror(errno));
  while (dirent* entry = readdir(dir)) {
    if (std::strncmp(entry->d_name, "claim-", 6) != 0) continue;
    ClaimFile file;
    file.path = directory + "/" + entry->d_name;
    file.fd = open(file.path.c_str(), O_RDONLY | O_CLOEXEC);
    if (file.fd < 0) continue;
    file.claim = ReadClaim(file.fd);
    // Live while one of its processes holds its shared lock: an exclusive one then fails.
    file.live = flock(file.fd, LOCK_EX | LOCK_NB) != 0;
    if (!file.live) flock(file.fd, LOCK_UN);
    files.push_back(std::move(file));
  }
  closedir(dir);
  return files;
}

bool Overlap(const Claim& a, const Claim& b) { return a.FirstPort() < b.EndPort() && b.FirstPort() < a.EndPort(); }

// The first port of `claim` some socket of this host holds on `address` (another DDS program's
// participant, say), or 0 if every one is free. The probe binds `address`, the one the run's
// participants will bind, never the wildcard: for its instant a wildcard socket would be a run
// listening on every interface, and it would also count ports held only on other addresses.
int FirstHeldPort(const Claim& claim, const std::string& address, const std::string& directory) {
  sockaddr_in probe{};
  probe.sin_family = AF_INET;
  if (inet_pton(AF_INET, address.c_str(), &probe.sin_addr) != 1)
    throw Failure(directory, "not an IPv4 address to bind: " + address);
  for (int port = claim.FirstPort(); port < claim.EndPort() && port <= kHighestPort; ++port) {
    const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return 0;  // cannot tell: the participants check their own ports
    probe.sin_port = htons(static_cast<std::uint16_t>(port));
    const bool taken = bind(fd, reinterpret_cast<const sockaddr*>(&probe), sizeof probe) != 0 && errno == EADDRINUSE;
    close(fd);
    if (taken) return port;
  }
  return 0;
}

std::string Describe(const Claim& c) {
  return "run " + c.run_id + " in domain " + std::to_string(c.domain) + " (UDP ports " +
         std::to_string(c.FirstPort()) + ".." + std::to_string(c.EndPort() - 1) + ")";
}

}  // namespace

PortClaim::PortClaim(int domain, const std::string& run_id, int ids, int first_id, const std::string& directory,
                     const std::string& address) {
  MakeDirectory(directory);
  Exclusive registry(directory + "/registry.lock", directory);  // one claim at a time on this host
  std::vector<ClaimFile> files = ClaimFiles(directory);
  auto close_all = [&] {
    for (ClaimFile& f : files)
      if (f.fd >= 0 && f.fd != fd_) close(f.fd);
  };
  try {
    // The run's own claim, if one of its processes holds it: join.
    for (ClaimFile& f : files) {
      if (!f.live || !f.claim || f.claim->domain != domain || f.claim->run_id != run_id) continue;
      if (f.claim->ids != ids || (first_id >= 0 && f.claim->first != first_id))
        throw std::runtime_error("another process of run " + run_id + " in domain " + std::to_string(domain) +
                                 " holds participant ids " + std::to_string(f.claim->first) + ".." +
                                 std::to_string(f.claim->first + f.claim->ids - 1) +
                                 ": it runs a different scenario or placement");
      flock(f.fd, LOCK_SH);
      fd_ = f.fd;
      first_id_ = f.claim->first;
      file_ = f.path;
      close_all();
      return;
    }
    // A block of its own: the lowest no live claim overlaps and whose ports no socket holds.
    Claim mine{domain, run_id, first_id >= 0 ? first_id : 0, ids};
    for (bool moved = true; moved && mine.EndPort() - 1 <= kHighestPort;) {
      moved = false;
      for (const ClaimFile& f : files) {
        if (!f.live || !f.claim || !Overlap(mine, *f.claim)) continue;
        if (first_id >= 0)
          throw std::runtime_error("UDP ports " + std::to_string(mine.FirstPort()) + ".." +
                                   std::to_string(mine.EndPort() - 1) + " are held by " + Describe(*f.claim) +
                                   ": give this run another --domain");
        mine.first = (f.claim->EndPort() - PortOf(domain, 0) + 1) / 2;  // just past it
        moved = true;
      }
      if (moved || first_id >= 0) continue;  // a fixed block's ports are checked by its participants
      if (const int held = FirstHeldPort(mine, address, directory)) {
        mine.first = (held - PortOf(domain, 0)) / 2 + 1;  // past the participant id that port belongs to
        moved = true;
      }
    }
    if (mine.EndPort() - 1 > kHighestPort)
      throw std::runtime_error("no UDP ports left for " + std::to_string(ids) + " participants in domain " +
                               std::to_string(domain) + ": give this run a lower --domain, or end other runs");
    const std::string path = directory + "/claim-" + std::to_string(mine.FirstPort());
    const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw Failure(directory, "cannot write " + path + ": " + std::strerror(errno));
    fchmod(fd, 0644);
    flock(fd, LOCK_EX);  // a stale claim of this name is ours to rewrite (the registry lock is held)
    const std::string text = std::to_string(domain) + " " + run_id + " " + std::to_string(mine.first) + " " +
                             std::to_string(ids) + "\n";
    if (ftruncate(fd, 0) != 0 || pwrite(fd, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
      close(fd);
      throw Failure(directory, "cannot write " + path + ": " + std::strerror(errno));
    }
    flock(fd, LOCK_SH);  // held shared: the run's other processes join it
    fd_ = fd;
    first_id_ = mine.first;
    file_ = path;
    close_all();
  } catch (...) {
    close_all();
    throw;
  }
}

PortClaim::~PortClaim() {
  if (fd_ >= 0) close(fd_);  // the lock goes with the last descriptor of this open file
}

}  // namespace dsr::dds
