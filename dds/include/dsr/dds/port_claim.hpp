#pragma once
// Which participant ids a run's processes take on this host. Under --discovery graph every process
// has a fixed participant id, so fixed ports (7400 + 250 domain + 10 + 2 id), and announces itself
// to its peers' ports before they exist. Two runs in one domain would take the same ports: the
// first process of a run claims a block of ids here whose ports no live run on this host holds,
// and every later process of the same run (same domain and run id) joins that claim. A claim
// lives as long as one of its processes: each holds a shared flock(2) on its file, which the
// kernel drops when the process dies, so nothing is ever left stale. No Fast DDS header.
#include <string>

namespace dsr::dds {

class PortClaim {
 public:
  static constexpr const char* kDirectory = "/tmp/dsr-ports";
  static constexpr const char* kLoopback = "127.0.0.1";

  /// Joins run `run_id`'s claim in `domain`, or claims the lowest block of `ids` participant ids
  /// whose ports no other live claim of this host overlaps. With `first_id` >= 0 the block must
  /// start there (several hosts agree on their ports only so): a live claim of another run on it
  /// is refused. A new block also skips ports some socket of this host holds on `address`, the
  /// IPv4 address the run's participants bind. Throws std::runtime_error naming the clash or the
  /// directory.
  PortClaim(int domain, const std::string& run_id, int ids, int first_id = -1,
            const std::string& directory = kDirectory, const std::string& address = kLoopback);
  ~PortClaim();
  PortClaim(const PortClaim&) = delete;
  PortClaim& operator=(const PortClaim&) = delete;

  /// The run's first participant id: its processes' ids are first_id() + their own.
  int first_id() const { return first_id_; }
  /// The claim's file: every process of the run holds it open.
  const std::string& file() const { return file_; }

  /// The metatraffic port of participant `id` in `domain` (Fast DDS's well-known mapping).
  static int PortOf(int domain, int id) { return 7410 + 250 * domain + 2 * id; }

 private:
  int fd_ = -1;  // the claim's file, flock'd shared while this process lives
  int first_id_ = 0;
  std::string file_;
};

}  // namespace dsr::dds
