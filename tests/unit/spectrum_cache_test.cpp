// The spectrum a host's processes share: bit for bit what Eigenvalues computes, read back by the
// next process, and never taken for another K or from a damaged file.
#include "dsr/core/spectrum_cache.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dsr/core/graph.hpp"
#include "dsr/core/laplacian.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

Eigen::MatrixXd GridK(int rows, int cols) {
  return PinnedLaplacian(Graph::Load("grid:" + std::to_string(rows) + "x" + std::to_string(cols)));
}

// The spectrum files the cache left in `dir`, in name order.
std::vector<std::string> SpectrumFiles(const TempDir& dir) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    if (entry.path().extension() == ".spectrum") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

std::string OnlySpectrumFile(const TempDir& dir) {
  const std::vector<std::string> files = SpectrumFiles(dir);
  return files.size() == 1 ? files.front() : "";
}

void Overwrite(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

TEST(SpectrumCache, GivesExactlyTheSolversEigenvaluesAndLeavesThemForTheNextProcess) {
  TempDir dir;
  const Eigen::MatrixXd k = GridK(20, 16);  // 320 agents: above kSpectrumCacheFrom
  const auto computed = Eigenvalues(k);
  EXPECT_EQ(CachedEigenvalues(k, dir.path()), computed);
  const std::string file = OnlySpectrumFile(dir);
  ASSERT_FALSE(file.empty()) << "no spectrum file in " << dir.path();
  EXPECT_EQ(CachedEigenvalues(k, dir.path()), computed);  // read back
}

TEST(SpectrumCache, TheNextProcessReadsTheFileInsteadOfSolving) {
  TempDir dir;
  const Eigen::MatrixXd k = GridK(20, 16);
  const auto computed = Eigenvalues(k);
  CachedEigenvalues(k, dir.path());
  const std::string file = OnlySpectrumFile(dir);
  std::string bytes = ReadFile(file);
  // The last eigenvalue's real part, marked: what comes back must be the file's.
  const double marked = 12345.0;
  bytes.replace(bytes.size() - 2 * sizeof(double), sizeof(double), reinterpret_cast<const char*>(&marked),
                sizeof(double));
  Overwrite(file, bytes);
  const auto read = CachedEigenvalues(k, dir.path());
  ASSERT_EQ(read.size(), computed.size());
  EXPECT_EQ(read.back().real(), marked);
}

TEST(SpectrumCache, AFileOfAnotherMatrixIsNeverTaken) {
  TempDir dir;
  const Eigen::MatrixXd k = GridK(20, 16);
  Eigen::MatrixXd other = k;
  other(0, 0) += 1.0;  // another source weight on agent 1: another K of the same size
  CachedEigenvalues(k, dir.path());
  const std::string file = OnlySpectrumFile(dir);
  const std::string bytes = ReadFile(file);
  // The other K's file holds this K's spectrum, as a colliding name would.
  CachedEigenvalues(other, dir.path());
  std::string other_file;
  for (const std::string& f : SpectrumFiles(dir))
    if (f != file) other_file = f;
  ASSERT_FALSE(other_file.empty());
  Overwrite(other_file, bytes);
  EXPECT_EQ(CachedEigenvalues(other, dir.path()), Eigenvalues(other));
}

TEST(SpectrumCache, ADamagedFileIsSolvedAgainAndRepaired) {
  TempDir dir;
  const Eigen::MatrixXd k = GridK(20, 16);
  CachedEigenvalues(k, dir.path());
  const std::string file = OnlySpectrumFile(dir);
  const std::string whole = ReadFile(file);
  Overwrite(file, whole.substr(0, whole.size() / 2));
  EXPECT_EQ(CachedEigenvalues(k, dir.path()), Eigenvalues(k));
  EXPECT_EQ(ReadFile(file), whole);
}

TEST(SpectrumCache, SmallGraphsAndUnusableDirectoriesAreSolvedInPlace) {
  TempDir dir;
  const Eigen::MatrixXd small = GridK(5, 5);
  EXPECT_EQ(CachedEigenvalues(small, dir.path()), Eigenvalues(small));
  EXPECT_TRUE(OnlySpectrumFile(dir).empty());
  const Eigen::MatrixXd k = GridK(20, 16);
  const std::string not_a_directory = dir.Write("plain", "x");
  EXPECT_EQ(CachedEigenvalues(k, not_a_directory), Eigenvalues(k));
}

}  // namespace
}  // namespace dsr::test
