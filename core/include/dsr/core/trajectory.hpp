#pragma once
// A run's record: Zs[k] and Z_i[k] for k = 0..steps, the CSV contract, and the JSON metrics.
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace dsr {

struct Trajectory {
  double dt = 0.0;
  std::vector<double> zs;              ///< Zs[k], k = 0..steps
  std::vector<std::vector<double>> z;  ///< z[k][i-1] = Z_i[k]
  long long steps() const { return static_cast<long long>(z.size()) - 1; }
  int agents() const { return z.empty() ? 0 : static_cast<int>(z.front().size()); }
};

/// The header `step,t,zs,z1,...,zn`.
std::string CsvHeader(int agents);
/// One row `k,t,zs,z1,...,zn` with 17 significant digits (round-trips exactly).
std::string CsvRow(long long k, double dt, double zs, const double* z, int agents);
void WriteCsv(const Trajectory& trajectory, std::ostream& out);
/// Reads a CSV written by WriteCsv; errors are std::invalid_argument("FILE:LINE: ...").
Trajectory ReadCsv(const std::string& path);
/// ReadCsv from a stream; `file_name` names it in errors.
Trajectory ReadCsv(std::istream& in, const std::string& file_name);

/// Writes what `write` prints to `path` through a temporary file and a rename, so a failed run
/// never leaves a half-written output (the temporary, PATH.partial-PID, is the process's own, so
/// processes writing the same file at once each rename a whole copy). Throws naming the path.
void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write);

/// A trajectory CSV written row by row as a run goes, so a long run need not be kept whole:
/// through the same temporary file as WriteFileAtomically, renamed into place by Commit. Until
/// then `path` is untouched, and a file never committed is removed.
class CsvFile {
 public:
  /// `dim` 2 or 3: the vector CSV (VectorCsvHeader), rows by AppendVector.
  CsvFile(std::string path, int agents, int dim = 1);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  /// Appends row `k` (the header goes first, on the first call or at Commit). Throws naming the path.
  void Append(long long k, double dt, double zs, const std::vector<double>& z);
  /// A vector run's row `k`: `zs` D values, `z` n x D agent-major (VectorCsvRow).
  void AppendVector(long long k, double dt, const double* zs, const double* z);
  /// The header and every row appended, under `path`. Throws naming the path.
  void Commit();

 private:
  void Open();
  std::string path_;
  std::string temporary_;
  int agents_;
  int dim_;
  std::unique_ptr<std::ofstream> out_;
  bool committed_ = false;
};

}  // namespace dsr
