#include "dsr/core/spectrum_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "dsr/core/laplacian.hpp"

namespace dsr {

namespace {

constexpr char kMagic[8] = {'D', 'S', 'R', 'S', 'P', 'E', 'C', '1'};

struct Nonzero {
  std::int32_t row, column;
  double value;
};

std::vector<Nonzero> NonzerosOf(const Eigen::MatrixXd& k) {
  std::vector<Nonzero> out;
  for (Eigen::Index j = 0; j < k.cols(); ++j)
    for (Eigen::Index i = 0; i < k.rows(); ++i)
      if (k(i, j) != 0.0) out.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), k(i, j)});
  return out;
}

// FNV-1a over the dimensions and the nonzeros: the file's name.
std::uint64_t KeyOf(Eigen::Index n, const std::vector<Nonzero>& nonzeros) {
  std::uint64_t hash = 14695981039346656037ull;
  auto add = [&](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  };
  add(&n, sizeof n);
  for (const Nonzero& z : nonzeros) {
    add(&z.row, sizeof z.row);
    add(&z.column, sizeof z.column);
    add(&z.value, sizeof z.value);
  }
  return hash;
}

std::string Bytes(const void* data, std::size_t size) { return std::string(static_cast<const char*>(data), size); }

std::string Encode(Eigen::Index n, const std::vector<Nonzero>& nonzeros,
                   const std::vector<std::complex<double>>& eigenvalues) {
  std::string out(kMagic, sizeof kMagic);
  const std::int64_t counts[3] = {static_cast<std::int64_t>(n), static_cast<std::int64_t>(nonzeros.size()),
                                  static_cast<std::int64_t>(eigenvalues.size())};
  out += Bytes(counts, sizeof counts);
  for (const Nonzero& z : nonzeros) out += Bytes(&z.row, sizeof z.row) + Bytes(&z.column, sizeof z.column) +
                                           Bytes(&z.value, sizeof z.value);
  for (const auto& lambda : eigenvalues) {
    const double parts[2] = {lambda.real(), lambda.imag()};
    out += Bytes(parts, sizeof parts);
  }
  return out;
}

// The eigenvalues the file `bytes` holds for exactly this K, or none.
bool Decode(const std::string& bytes, Eigen::Index n, const std::vector<Nonzero>& nonzeros,
            std::vector<std::complex<double>>& eigenvalues) {
  const std::string expected_head = Encode(n, nonzeros, {});
  const std::size_t count_at = sizeof kMagic + 2 * sizeof(std::int64_t);
  if (bytes.size() < expected_head.size()) return false;
  // The head holds the eigenvalue count (0 in expected_head): compare around it.
  if (bytes.compare(0, count_at, expected_head, 0, count_at) != 0) return false;
  const std::size_t after_count = count_at + sizeof(std::int64_t);
  if (bytes.compare(after_count, expected_head.size() - after_count, expected_head, after_count,
                    std::string::npos) != 0)
    return false;
  std::int64_t count = 0;
  std::memcpy(&count, bytes.data() + count_at, sizeof count);
  if (count != static_cast<std::int64_t>(n) ||
      bytes.size() != expected_head.size() + static_cast<std::size_t>(count) * 2 * sizeof(double))
    return false;
  eigenvalues.clear();
  const char* at = bytes.data() + expected_head.size();
  for (std::int64_t i = 0; i < count; ++i, at += 2 * sizeof(double)) {
    double parts[2];
    std::memcpy(parts, at, sizeof parts);
    eigenvalues.emplace_back(parts[0], parts[1]);
  }
  return true;
}

bool ReadInto(const std::string& path, std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return !in.bad();
}

// Whole or not at all: written beside, then renamed over.
void WriteWhole(const std::string& path, const std::string& bytes) {
  const std::string partial = path + ".partial." + std::to_string(getpid());
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) {
      std::remove(partial.c_str());
      return;
    }
  }
  chmod(partial.c_str(), 0644);
  if (std::rename(partial.c_str(), path.c_str()) != 0) std::remove(partial.c_str());
}

// Shared by every user of the machine, so made like /tmp: world-writable and sticky.
bool MakeDirectory(const std::string& directory) {
  if (mkdir(directory.c_str(), 01777) == 0) return chmod(directory.c_str(), 01777) == 0;
  struct stat info {};
  return errno == EEXIST && stat(directory.c_str(), &info) == 0 && S_ISDIR(info.st_mode);
}

}  // namespace

std::vector<std::complex<double>> CachedEigenvalues(const Eigen::MatrixXd& k, const std::string& directory) {
  if (k.rows() < kSpectrumCacheFrom || !MakeDirectory(directory)) return Eigenvalues(k);
  const std::vector<Nonzero> nonzeros = NonzerosOf(k);
  char name[32];
  std::snprintf(name, sizeof name, "%016llx", static_cast<unsigned long long>(KeyOf(k.rows(), nonzeros)));
  const std::string path = directory + "/" + name + ".spectrum";
  std::vector<std::complex<double>> eigenvalues;
  std::string bytes;
  if (ReadInto(path, bytes) && Decode(bytes, k.rows(), nonzeros, eigenvalues)) return eigenvalues;
  // One process computes while the others of the run wait for its file, rather than all at once.
  const std::string lock_path = directory + "/" + name + ".lock";
  const int lock = open(lock_path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC, 0644);
  if (lock >= 0)
    while (flock(lock, LOCK_EX) != 0 && errno == EINTR) {
    }
  if (lock >= 0 && ReadInto(path, bytes) && Decode(bytes, k.rows(), nonzeros, eigenvalues)) {
    close(lock);
    return eigenvalues;
  }
  eigenvalues = Eigenvalues(k);
  WriteWhole(path, Encode(k.rows(), nonzeros, eigenvalues));
  if (lock >= 0) close(lock);
  return eigenvalues;
}

}  // namespace dsr
