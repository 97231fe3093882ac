#include "dsr/support/domain_lease.hpp"

#include <errno.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <stdexcept>

namespace dsr::support {

namespace {

// The directory is shared by every user of the machine, so it is made like /tmp: world-writable
// and sticky (mkdir's mode is masked by the umask, hence the chmod).
void MakeDirectory(const std::string& directory) {
  if (mkdir(directory.c_str(), 01777) == 0) {
    chmod(directory.c_str(), 01777);
    return;
  }
  struct stat info {};
  if (errno != EEXIST || stat(directory.c_str(), &info) != 0 || !S_ISDIR(info.st_mode))
    throw std::runtime_error("domain lease: cannot use the directory " + directory + ": " + std::strerror(errno));
}

// The lock file of one domain, opened read-only (flock needs no write access). Another user's
// file cannot be opened with O_CREAT in a sticky directory (fs.protected_regular), so an existing
// file is opened without it. Returns -1 if the file cannot be opened: that domain is skipped.
int OpenLockFile(const std::string& path) {
  // Not O_CLOEXEC: the processes a test or the benchmark starts inherit the lock, so the domain
  // stays taken until the last of them has gone, even if the test itself was killed first.
  int fd = open(path.c_str(), O_RDONLY);
  if (fd < 0 && errno == ENOENT) {
    fd = open(path.c_str(), O_RDONLY | O_CREAT, 0644);
    if (fd >= 0) fchmod(fd, 0644);  // readable by every user whatever the umask
    else if (errno == EACCES || errno == EEXIST) fd = open(path.c_str(), O_RDONLY);  // made meanwhile
  }
  return fd;
}

std::atomic<unsigned> lease_counter{0};

}  // namespace

DomainLease::DomainLease(const std::string& directory) {
  MakeDirectory(directory);
  for (int domain = kFirstDomain; domain <= kLastDomain; ++domain) {
    const int fd = OpenLockFile(directory + "/" + std::to_string(domain) + ".lock");
    if (fd < 0) continue;
    if (flock(fd, LOCK_EX | LOCK_NB) == 0) {
      fd_ = fd;
      domain_ = domain;
      run_id_ = std::to_string(getpid()) + "-" + std::to_string(++lease_counter) + "-" + std::to_string(domain);
      return;
    }
    close(fd);
  }
  throw std::runtime_error("domain lease: every DDS domain " + std::to_string(kFirstDomain) + ".." +
                           std::to_string(kLastDomain) + " is taken (lock files in " + directory + ")");
}

DomainLease::~DomainLease() { Release(); }

DomainLease::DomainLease(DomainLease&& other) noexcept
    : fd_(other.fd_), domain_(other.domain_), run_id_(std::move(other.run_id_)) {
  other.fd_ = -1;
  other.domain_ = 0;
}

DomainLease& DomainLease::operator=(DomainLease&& other) noexcept {
  if (this != &other) {
    Release();
    fd_ = other.fd_;
    domain_ = other.domain_;
    run_id_ = std::move(other.run_id_);
    other.fd_ = -1;
    other.domain_ = 0;
  }
  return *this;
}

void DomainLease::Release() {
  if (fd_ >= 0) close(fd_);  // the lock goes with the last descriptor of this open file
  fd_ = -1;
  domain_ = 0;
}

}  // namespace dsr::support
