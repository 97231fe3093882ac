#pragma once
// DDS domains for concurrent runs on one machine: every multi-process test and the benchmark takes
// its domain here, so two of them (ctest -j, a benchmark beside a test, two people's test runs)
// never share one. A domain is held by an exclusive flock(2) on DIR/<domain>.lock for the lifetime
// of the lease; the kernel releases it when the holder dies, so nothing is ever left stale.
#include <string>

namespace dsr::support {

class DomainLease {
 public:
  static constexpr int kFirstDomain = 1;  ///< 0 is the programs' default, left to manual runs
  static constexpr int kLastDomain = 232;  ///< the highest domain Fast DDS's port mapping allows
  static constexpr const char* kDirectory = "/tmp/dsr-domains";

  /// Takes the lowest free domain of kFirstDomain..kLastDomain in `directory` (made if missing,
  /// writable by everyone like /tmp). Throws std::runtime_error naming the directory if it cannot
  /// be used or every domain is taken.
  explicit DomainLease(const std::string& directory = kDirectory);
  ~DomainLease();
  DomainLease(DomainLease&& other) noexcept;
  DomainLease& operator=(DomainLease&& other) noexcept;
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;

  int domain() const { return domain_; }
  /// Unique to this lease on this machine: "<pid>-<counter>-<domain>" (digits and dashes only).
  const std::string& run_id() const { return run_id_; }
  /// `prefix` + "-" + run_id(), e.g. "wire-4711-2-17".
  std::string RunId(const std::string& prefix) const { return prefix + "-" + run_id_; }
  /// Frees the domain now (the destructor does it otherwise); domain() is 0 after.
  void Release();

 private:
  int fd_ = -1;  // the open lock file; inherited by children spawned while held (see .cpp)
  int domain_ = 0;
  std::string run_id_;
};

}  // namespace dsr::support
