#include "dsr/core/trajectory.hpp"
#include "dsr/core/vector_scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <unistd.h>

#include "dsr/core/number_format.hpp"

namespace dsr {

std::string CsvHeader(int agents) {
  std::string header = "step,t,zs";
  for (int i = 1; i <= agents; ++i) header += ",z" + std::to_string(i);
  return header;
}

// A scalar run's row is a vector run's of one component: step, t, zs, z1..zn.
std::string CsvRow(long long k, double dt, double zs, const double* z, int agents) {
  return VectorCsvRow(k, dt, &zs, z, agents, 1);
}

void WriteCsv(const Trajectory& trajectory, std::ostream& out) {
  const int n = trajectory.agents();
  out << CsvHeader(n) << '\n';
  for (long long k = 0; k <= trajectory.steps(); ++k)
    out << CsvRow(k, trajectory.dt, trajectory.zs[static_cast<size_t>(k)],
                  trajectory.z[static_cast<size_t>(k)].data(), n)
        << '\n';
}

Trajectory ReadCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open CSV");
  return ReadCsv(file, path);
}

Trajectory ReadCsv(std::istream& file, const std::string& path) {
  Trajectory t;
  std::string line;
  if (!std::getline(file, line) || line.rfind("step,t,zs", 0) != 0)
    throw std::invalid_argument(path + ":1: expected header step,t,zs,z1,...");
  const int n = static_cast<int>(std::count(line.begin(), line.end(), ',')) - 2;
  if (line != CsvHeader(n)) throw std::invalid_argument(path + ":1: malformed header");
  long long row = 1;
  while (std::getline(file, line)) {
    ++row;
    const std::string where = path + ":" + std::to_string(row);
    std::vector<std::string> cells;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    if (static_cast<int>(cells.size()) != n + 3)
      throw std::invalid_argument(where + ": expected " + std::to_string(n + 3) + " columns");
    if (cells[0] != std::to_string(row - 2)) throw std::invalid_argument(where + ": step out of order");
    if (row == 3) t.dt = ParseDouble(cells[1], where);
    t.zs.push_back(ParseDouble(cells[2], where));
    std::vector<double> z;
    for (int i = 0; i < n; ++i) z.push_back(ParseDouble(cells[static_cast<size_t>(i) + 3], where));
    t.z.push_back(std::move(z));
  }
  return t;
}

namespace {
// Of this process alone: programs of one run given the same output (--write-graph) write at once.
std::string TemporaryOf(const std::string& path) { return path + ".partial-" + std::to_string(getpid()); }
}  // namespace

void WriteFileAtomically(const std::string& path,
                         const std::function<void(std::ostream&)>& write) {
  const std::string temporary = TemporaryOf(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    write(out);
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw std::runtime_error(path + ": cannot write");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot write");
  }
}

CsvFile::CsvFile(std::string path, int agents, int dim)
    : path_(std::move(path)), temporary_(TemporaryOf(path_)), agents_(agents), dim_(dim) {}

CsvFile::~CsvFile() {
  if (out_ && !committed_) {
    out_.reset();
    std::remove(temporary_.c_str());
  }
}

void CsvFile::Open() {
  out_ = std::make_unique<std::ofstream>(temporary_, std::ios::binary | std::ios::trunc);
  *out_ << (dim_ == 1 ? CsvHeader(agents_) : VectorCsvHeader(agents_, dim_)) << '\n';
  if (!*out_) throw std::runtime_error(path_ + ": cannot write");
}

void CsvFile::Append(long long k, double dt, double zs, const std::vector<double>& z) {
  if (!out_) Open();
  *out_ << CsvRow(k, dt, zs, z.data(), agents_) << '\n';
  if (!*out_) throw std::runtime_error(path_ + ": cannot write");
}

void CsvFile::AppendVector(long long k, double dt, const double* zs, const double* z) {
  if (!out_) Open();
  *out_ << VectorCsvRow(k, dt, zs, z, agents_, dim_) << '\n';
  if (!*out_) throw std::runtime_error(path_ + ": cannot write");
}

void CsvFile::Commit() {
  if (!out_) Open();
  out_->flush();
  const bool written = static_cast<bool>(*out_);
  out_.reset();
  if (!written || std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    std::remove(temporary_.c_str());
    throw std::runtime_error(path_ + ": cannot write");
  }
  committed_ = true;
}

}  // namespace dsr
